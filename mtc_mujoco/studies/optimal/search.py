"""The global search before IPOPT: a batch of piecewise-constant excitations
(`studies.optimal.schedules`) run forward at once, filtered by the problem's rule, the best
distinct ones made IPOPT's starts.

The search's engine (`OptimalOptions.search_engine`): "model", the collocation's equations run
forward as one numpy batch (`studies.optimal.forward`: both curve sets, milliseconds a run), or
"mujoco", MuJoCo's batch (`engines.mujoco.batch.run_plans`: MuJoCo's curves, an engine with its
own junction bead and integrator). A run counts when it takes off within the contact bound and
its path keeps the problem's rule (`problem.path_holds`); its value is the goal's (rise,
flight, take-off speed, or the negative effort of a run that reaches the effort goal's flight).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.progress import tqdm
from mtc_mujoco.studies.optimal import forward
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel
from mtc_mujoco.studies.optimal.options import SPEED_TOLERANCE_M_PER_S, OptimalOptions
from mtc_mujoco.studies.optimal.problem import contact_held, path_holds
from mtc_mujoco.studies.optimal.results import Guess
from mtc_mujoco.studies.optimal.schedules import Schedules, search_schedules

LOG = logging.getLogger("mtc_mujoco.optimal")
# Two starts are distinct when their excitations differ by at least this on average over the
# contact (the mean of |u_i - u_j| on a 1 ms grid)
DISTINCT_EXCITATION = 0.05
# The latest switch [s]: a switch later than this fraction of the contact bound leaves no time
# to push
LATEST_SWITCH_FRACTION = 0.75
# MuJoCo's search rolls out this many runs per call (a bar step)
MUJOCO_CHUNK = 128


@dataclass(frozen=True, kw_only=True)
class Search:
    """A search's outcome: its engine, the schedules, each run's goal value (NaN: no take-off
    in the window or its path breaks the rule), take-off time [s] and reason, and its wall
    time [s]."""

    engine: str
    schedules: Schedules
    values: np.ndarray
    takeoff_time_s: np.ndarray
    takeoff_reason: np.ndarray
    wall_time_s: float

    @property
    def feasible(self) -> np.ndarray:
        """Which runs count (a finite value)."""
        return np.isfinite(self.values)

    def best(self, family: str | None = None) -> int | None:
        """The index of the best run (of one family), or None if none counts."""
        mask = self.feasible & (self.schedules.family == family if family else True)
        if not np.any(mask):
            return None
        return int(np.flatnonzero(mask)[np.argmax(self.values[mask])])

    def best_value(self, family: str | None = None) -> float | None:
        """The best value (of one family), or None."""
        index = self.best(family)
        return None if index is None else float(self.values[index])

    def label(self, index: int) -> str:
        """Run ``index`` as a start's label: its family and its schedule."""
        return f"{self.schedules.family[index]} run {index}: {self.schedules.describe(index)}"


def search_engine_of(options: OptimalOptions) -> str:
    """The engine the search runs on (`OptimalOptions.search_engine`)."""
    return options.search_engine


def run_search(params: Parameters, options: OptimalOptions) -> Search:
    """The search of ``params``' problem (module docstring), with a bar on a terminal."""
    clock = time.perf_counter()
    a_min = params.hill_minimum_activation
    schedules = search_schedules(a_min, LATEST_SWITCH_FRACTION * options.max_contact_s,
                                 options.search_runs)
    LOG.info("[optimal] search: %d forward runs on %s (%s)", len(schedules),
             options.search_engine, options.problem)
    if options.search_engine == "mujoco":
        outcome = _mujoco_runs(params, schedules, options)
    else:
        outcome = _model_runs(params, schedules, options)
    heights, speeds, angles, reactions, grid, times, reasons, values = outcome
    ok = np.isfinite(times) & (times <= options.max_contact_s)
    ok &= path_holds(options.problem, heights, speeds, angles,
                     SPEED_TOLERANCE_M_PER_S[options.search_engine])
    ok &= contact_held(reactions, angles, grid, times, params)
    search = Search(engine=options.search_engine, schedules=schedules,
                    values=np.where(ok, values, np.nan), takeoff_time_s=times,
                    takeoff_reason=reasons, wall_time_s=time.perf_counter() - clock)
    if not np.any(np.isfinite(times) & (times <= options.max_contact_s)):
        quickest = np.nanmin(times) if np.any(np.isfinite(times)) else float("nan")
        raise ArgumentError(
            f"no excitation takes off within <max_contact_s> {options.max_contact_s:g} s (the "
            f"quickest of {len(schedules)} forward runs takes "
            + (f"{quickest:.3f} s" if np.isfinite(quickest) else "longer than that")
            + "); give a longer <max_contact_s>")
    LOG.info("[optimal] search: %d of %d runs keep the rule; best %.6g (%.1f s)",
             int(search.feasible.sum()), len(schedules),
             search.best_value() or float("nan"), search.wall_time_s)
    return search


def _goal_values(options: OptimalOptions, schedules: Schedules, rise: np.ndarray,
                 velocity: np.ndarray, times: np.ndarray, reasons: np.ndarray,
                 gravity: float) -> np.ndarray:
    """Each run's goal value (NaN where the goal has none: takeoff_speed needs the limit, the
    effort goal its flight)."""
    flight = np.maximum(velocity, 0.0) ** 2 / (2.0 * gravity)
    if options.goal == "rise":
        return rise
    if options.goal == "flight":
        return flight
    if options.goal == "takeoff_speed":
        return np.where(reasons == "plantarflexion_limit", velocity, np.nan)
    target = options.target_jump_height_m or 0.0
    effort = schedules.effort_u2_s(np.nan_to_num(times, nan=np.inf))
    return np.where(flight >= target, -effort, np.nan)


def _model_runs(params: Parameters, schedules: Schedules,
                options: OptimalOptions) -> tuple[np.ndarray, ...]:
    """The batch on the collocation's equations run forward (`forward.run_batch`)."""
    model = JumpModel(params)
    total_ms = round(options.max_contact_s * 1e3)
    with tqdm(total=total_ms, desc=f"search ({len(schedules)} runs)", unit="ms",
              disable=_no_bar()) as bar:
        runs = forward.run_batch(model, schedules, options.max_contact_s,
                                 advance=lambda s: bar.update(round(s * 1e3)))
        bar.update(max(total_ms - bar.n, 0))
    reasons = np.array(["toe_reaction_zero", "plantarflexion_limit", "none"])[runs.reason]
    values = _goal_values(options, schedules, runs.rise_m, runs.takeoff_velocity_m_per_s,
                          runs.takeoff_time_s, reasons, params.gravity_m_per_s2)
    return (runs.height_m, runs.velocity_m_per_s, runs.foot_angle_rad, runs.toe_reaction_N,
            runs.time_s, runs.takeoff_time_s, reasons, values)


def _no_bar() -> bool | None:
    """tqdm's ``disable``: None (a bar on a terminal only) unless log lines are silenced."""
    return None if LOG.isEnabledFor(logging.INFO) else True


def mujoco_plans(params: Parameters, schedules: Schedules, duration_s: float) -> list:
    """One MuJoCo plan per schedule (free scenario, the schedule's held excitation table), on
    the step of the strongest excitation (u = 1), so that one roll-out takes them all."""
    from dataclasses import replace

    from mtc_mujoco.engines.registry import make_plan

    run = params.replace(hill_activation="excitation")
    strongest = int(np.argmax(schedules.levels.max(axis=1)))
    base = make_plan("free", "mujoco", params=run, duration_s=duration_s,
                     drive=schedules.table(strongest, duration_s + 0.01), check_reads=False)
    return [replace(base, drive=schedules.table(i, duration_s + 0.01))
            for i in range(len(schedules))]


def _mujoco_runs(params: Parameters, schedules: Schedules,
                 options: OptimalOptions) -> tuple[np.ndarray, ...]:
    """The batch on MuJoCo (`engines.mujoco.batch.run_plans`, with the time series the rule
    reads), `MUJOCO_CHUNK` runs per bar step."""
    from mtc_mujoco.engines.mujoco.batch import run_plans

    plans = mujoco_plans(params, schedules, options.max_contact_s)
    n = plans[0].samples
    heights, speeds, angles, reactions = (np.full((len(plans), n), np.nan) for _ in range(4))
    times, speed_to, rise = (np.full(len(plans), np.nan) for _ in range(3))
    reasons = np.full(len(plans), "none", dtype=object)
    with tqdm(total=len(plans), desc="search", unit="run", disable=_no_bar()) as bar:
        for start in range(0, len(plans), MUJOCO_CHUNK):
            rows = run_plans(plans[start:start + MUJOCO_CHUNK], want_series=True)
            for i, row in enumerate(rows, start):
                if row.ok and row.summary and row.summary.get("takeoff_reason") != "none":
                    ts, s = row.timeseries or {}, row.summary
                    m = len(ts["time_s"]) - 1  # the last sample is past take-off
                    heights[i, :m] = ts["body_height_m"][:m]
                    speeds[i, :m] = ts["body_velocity_m_per_s"][:m]
                    angles[i, :m] = ts["foot_angle_rad"][:m]
                    reactions[i, :m] = ts["toe_reaction_force_N"][:m]
                    times[i] = s["takeoff_event_time_s"]
                    speed_to[i], rise[i] = s["takeoff_velocity_m_per_s"], s["body_rise_peak_m"]
                    reasons[i] = s["takeoff_reason"]
            bar.update(len(rows))
    values = _goal_values(options, schedules, rise, speed_to, times, reasons.astype(str),
                          params.gravity_m_per_s2)
    return (heights, speeds, angles, reactions, plans[0].times, times, reasons.astype(str),
            values)


def distinct_best(search: Search, count: int) -> list[int]:
    """Up to ``count`` runs, best first, each differing from those before it by at least
    `DISTINCT_EXCITATION` (module docstring)."""
    order = np.flatnonzero(search.feasible)
    order = order[np.argsort(-search.values[order])]
    grid = np.arange(0.0, float(np.nanmax(search.takeoff_time_s[order], initial=0.0)) + 1e-3,
                     1e-3)
    every = np.stack([search.schedules.at(t) for t in grid], axis=1)
    chosen: list[int] = []
    traces: list[np.ndarray] = []
    for index in order:
        trace = every[index]
        if all(np.mean(np.abs(trace - other)) >= DISTINCT_EXCITATION for other in traces):
            chosen.append(int(index))
            traces.append(trace)
            if len(chosen) == count:
                break
    return chosen


def guesses(params: Parameters, options: OptimalOptions, search: Search,
            indices: list[int]) -> list[Guess]:
    """IPOPT's starts from the runs ``indices``: each run again on the collocation's
    equations with every state kept, resampled on the mesh (two phases for a
    counter-movement: to the lowest point and from it)."""
    model = JumpModel(params)
    chosen = search.schedules.take(np.array(indices))
    runs = forward.run_batch(model, chosen, options.max_contact_s, states=True)
    out = []
    for j, index in enumerate(indices):
        t_f = float(runs.takeoff_time_s[j])
        if not np.isfinite(t_f):
            continue
        out.append(_guess(model, options, runs, chosen, j, t_f, search.label(index),
                          float(search.values[index]), str(search.takeoff_reason[index])))
    return out


def _guess(model: JumpModel, options: OptimalOptions, runs: forward.ForwardRuns,
           chosen: Schedules, j: int, t_f: float, label: str, value: float,
           reason: str) -> Guess:
    """Run ``j`` of ``runs`` on the mesh of its phases."""
    mesh = options.mesh_intervals
    inside = runs.time_s <= t_f
    t = runs.time_s[inside]
    phases: tuple[float, ...]
    meshes: tuple[int, ...]
    if options.problem == "counter-movement":
        low = float(t[int(np.nanargmin(runs.height_m[j, inside]))])
        first = int(np.clip(round(mesh * low / t_f), 2, mesh - 2))
        phases = (low, t_f - low)
        meshes = (first, mesh - first)
        tau = np.concatenate([np.linspace(0.0, low, first + 1),
                              np.linspace(low, t_f, mesh - first + 1)[1:]])
    else:
        phases, meshes = (t_f,), (mesh,)
        tau = np.linspace(0.0, t_f, mesh + 1)
    assert runs.fibre_length_m is not None and runs.activation is not None
    assert runs.foot_rate_rad_per_s is not None
    columns = {"theta": runs.foot_angle_rad, "omega": runs.foot_rate_rad_per_s,
               "fibre": runs.fibre_length_m, "a": runs.activation}
    nodes = {key: np.interp(tau, t, column[j, inside]) for key, column in columns.items()}
    tendon = model.tendon_force_N(NUMPY, model.tendon_elongation_m(NUMPY, nodes["theta"],
                                                                   nodes["fibre"]))
    nodes["v_f"] = forward.fibre_velocity_m_per_s(model, nodes["a"], nodes["fibre"], tendon)
    nodes["u"] = np.array([chosen.at(time_s)[j] for time_s in tau])
    return Guess(label=label, phase_durations_s=phases, phase_meshes=meshes, nodes=nodes,
                 search_value=value, takeoff_reason=reason)
