"""MuJoCo runs in batches: the single run is a batch of one, so a sweep row is the single run.

A batch of variants of one scenario is grouped by (steps, timestep); each group

* writes its variants' numbers into a pool of copies of one compiled model
  (`mujoco_model.apply_batch`, bit-identical to a spec compile; no compile per variant);
* builds every variant's Eq. 1 controls in one numpy expression (the same elementwise operations
  as `Parameters.muscle_force_N`, so the same bits);
* rolls out with one `Rollout.rollout(..., skip_checks=True)` call per `POOL_SIZE` variants into
  preallocated arrays (the paper scenario over the whole window; the free scenario in `CHUNK_S`
  chunks, as the single run, dropping each variant at its take-off: every chunk starts from a
  zero solver warm start, so the chunking is part of the result);
* measures the paper scenario vectorised over the (variants, samples) arrays (`paper_columns`,
  whose row 0 is also the single run's time series, and `paper_summaries`); the free
  scenario's jump summary per variant (`free_summary`).

`run_variants` is the pure function a sweep calls per batch (each thread keeps its own pool, MjData
and serial `Rollout`, so several threads run batches side by side; the rollout releases the GIL);
`simulate_mujoco` is what `simulate(..., engine="mujoco")` calls.
"""

from __future__ import annotations

import copy
import functools
import threading

import mujoco
import numpy as np
from mujoco import rollout

from mtc_mujoco.core.invariants import check_plan
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import SUMMARY_KEYS, summarize
from mtc_mujoco.core.run_options import SCENARIOS, check_choice, check_steps, time_grid
from mtc_mujoco.core.takeoff import Takeoff
from mtc_mujoco.core.validation import ArgumentError
from mtc_mujoco.engines.mujoco import engine
from mtc_mujoco.engines.mujoco.model import (
    apply_batch,
    apply_parameters,
    default_timestep_s,
    model_index,
    needs_own_model,
    template,
)
from mtc_mujoco.engines.mujoco.structure import default_structure

STATE_SPEC = engine.STATE_SPEC
# Variants per rollout call (and model copies per thread): large enough that the call's own
# overhead is < 0.1 % of 32 variants' stepping, small enough that a worker process makes its
# pool (~0.3-0.5 ms a copy) in ~15 ms rather than ~0.1 s for a batch of 256.
POOL_SIZE = 32


# --------------------------------------------------------------------------------------------
# Step and grid, as `mujoco_engine.prepare_run` chooses them
# --------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=64)  # a single run asks again for the same parameters
def plan_run(params: Parameters, scenario: str, duration_s=None, timestep_s=None):
    """(step, sample times (read-only), stability limit) of a variant; refuses a step above
    the limit."""
    duration_s = duration_s or params.half_period_s
    limit = engine.stability_limit_for(params, scenario)
    if timestep_s is None:  # the scenario's default, unless these parameters need a finer one
        timestep_s = min(default_timestep_s(scenario, params), limit)
    if timestep_s > limit:
        raise ArgumentError(
            f"<timestep_s> {timestep_s:g} s is above the stability bound {limit:.3g} s for "
            "this tendon stiffness and junction mass; use a smaller <timestep_s>"
        )
    check_steps(duration_s, timestep_s)
    times = time_grid(duration_s, timestep_s)
    times.flags.writeable = False  # shared by the calls the cache answers
    return timestep_s, times, limit


def controls(params_list, times: np.ndarray) -> np.ndarray:
    """(B, n, 1) Eq. 1 tensions at `times`, elementwise as `Parameters.muscle_force_N`."""
    offset = np.array([p.force_offset_N for p in params_list])[:, None]
    amplitude = np.array([p.force_amplitude_N for p in params_list])[:, None]
    omega = np.array([p.force_frequency_rad_per_s for p in params_list])[:, None]
    return (offset + amplitude * np.sin(omega * times[None, :]))[:, :, None]


# --------------------------------------------------------------------------------------------
# One thread's machinery
# --------------------------------------------------------------------------------------------
class BatchRunner:
    """A pool of model copies per scenario, one MjData and a serial Rollout, for one thread."""

    def __init__(self):
        self.pools: dict[str, list[mujoco.MjModel]] = {}
        self.datas: dict[str, mujoco.MjData] = {}
        self.runner = rollout.Rollout(nthread=0)

    def data(self, scenario: str) -> mujoco.MjData:
        """This thread's MjData for ``scenario`` (made once)."""
        if scenario not in self.datas:
            self.datas[scenario] = mujoco.MjData(template(default_structure(scenario)))
        return self.datas[scenario]

    def models(self, scenario: str, count: int) -> list[mujoco.MjModel]:
        """``count`` model copies of ``scenario``'s template, grown on demand and reused."""
        pool = self.pools.setdefault(scenario, [])
        while len(pool) < count:  # 0.2-0.5 ms a copy, once per thread
            pool.append(copy.copy(template(default_structure(scenario))))
        return pool[:count]

    def initial_states(self, models, params_list, scenario, step) -> np.ndarray:
        """Write each variant into its model; (B, nstate) FULLPHYSICS states at the keyframe."""
        data = self.data(scenario)
        key = model_index(default_structure(scenario)).key
        out = np.empty((len(models), mujoco.mj_stateSize(models[0], STATE_SPEC)))
        apply_batch(models, data, params_list, scenario, step)
        for i, model in enumerate(models):
            mujoco.mj_resetDataKeyframe(model, data, key)
            mujoco.mj_getState(model, data, out[i], STATE_SPEC)
        return out

    def roll(self, models, initial, ctrl, scenario, want_states=False):
        """One rollout of len(ctrl[0]) steps: (sensordata (B, n, ns), states or None)."""
        count, nstep = ctrl.shape[:2]
        sensordata = np.empty((count, nstep, models[0].nsensordata))
        states = np.empty((count, nstep, initial.shape[1])) if want_states else None
        self.runner.rollout(
            models, [self.data(scenario)], initial, ctrl, skip_checks=True, nstep=nstep,
            state=states, sensordata=sensordata,
        )
        return sensordata, states


_local = threading.local()


def thread_runner() -> BatchRunner:
    """This thread's BatchRunner (made on first use)."""
    runner = getattr(_local, "runner", None)
    if runner is None:
        runner = _local.runner = BatchRunner()
    return runner


# --------------------------------------------------------------------------------------------
# Measurements
# --------------------------------------------------------------------------------------------
def _peak_times(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """`results.peak_time` row by row: a parabola through the samples around each maximum
    (the same operations in the same order, so the same bits). ``t`` and ``y`` are (B, n)
    and C-contiguous (the three samples are gathered by flat index)."""
    count, n = y.shape
    i = np.argmax(y, axis=1)
    # flat indices of k-1, k, k+1 in each row, held inside the row at its ends
    around = np.minimum(np.maximum(i[:, None] + _NEIGHBOURS, 0), n - 1)
    around += (np.arange(count) * n)[:, None]
    ys, ts = y.reshape(-1)[around], t.reshape(-1)[around]
    y0, y1, y2 = ys[:, 0], ys[:, 1], ys[:, 2]
    denom = y0 - 2.0 * y1 + y2
    # Where the sample is an end or the parabola opens upwards the peak stays on the sample;
    # there the refinement is not used, so its divisor is replaced rather than warned about.
    use = (i > 0) & (i < n - 1) & (denom < 0.0)
    safe = np.where(use, denom, -1.0)
    refined = ts[:, 1] + 0.5 * (y0 - y2) / safe * (ts[:, 2] - ts[:, 0]) / 2.0
    return np.where(use, refined, ts[:, 1])


_NEIGHBOURS = np.array([-1, 0, 1])


def paper_columns(models, sensordata: np.ndarray) -> dict[str, np.ndarray]:
    """The paper scenario's time-series columns, each (B, n), from (B, n, ns) sensor data: the
    operations of `mujoco_engine.measurements` (same bits), over the batch. The sensor data is
    transposed once so that every column is contiguous (the reductions run along it)."""
    ix = model_index(default_structure("paper"))
    by_sensor = np.ascontiguousarray(sensordata.transpose(2, 0, 1))  # (ns, B, n)
    tendon = ix.t_achilles
    slack = np.array([m.tendon_lengthspring[tendon, 1] for m in models])[:, None]
    a = np.array([m.tendon_stiffness[tendon] for m in models])[:, None]
    bc = np.array([m.tendon_stiffnesspoly[tendon] for m in models])
    b, c = bc[:, :1], bc[:, 1:]
    length = by_sensor[ix.sensor["achilles_length"]]
    velocity = by_sensor[ix.sensor["achilles_velocity"]]
    elongation = length - slack
    x = np.maximum(elongation, 0.0)
    force = a * x + b * x**2 + c * x**3
    tib, foot = ix.sensor["ankle_tibia_pos"], ix.sensor["ankle_foot_pos"]
    gap = by_sensor[tib : tib + 3] - by_sensor[foot : foot + 3]  # (3, B, n)
    return {
        "time_s": by_sensor[ix.sensor["clock"]],
        "muscle_force_N": by_sensor[ix.sensor["contractile_force"]],
        "tendon_force_N": force,
        "tendon_elongation_m": elongation,
        "tendon_velocity_m_per_s": velocity,
        "tendon_power_W": force * velocity,
        "toe_reaction_force_N": by_sensor[ix.sensor["toe_force"] + 2],
        "toe_moment_Nm": -by_sensor[ix.sensor["toe_torque"] + 1],
        "body_height_m": by_sensor[ix.sensor["body_height"]],
        "foot_angle_rad": by_sensor[ix.sensor["foot_angle"]],
        "body_velocity_m_per_s": by_sensor[ix.sensor["body_velocity"]],
        # np.linalg.norm's own sum of squares (in the same order), without its checks
        "constraint_violation_m": np.sqrt((gap * gap).sum(axis=0)),
    }


# The maxima and minima a paper summary reports: (key, column, np.maximum or np.minimum),
# reduced as ufuncs (np.max's and np.min's own reductions, without their wrappers: a sweep
# calls this per batch and a single run per run, where the wrappers are most of the cost).
_PAPER_EXTREMA = (
    ("tendon_force_peak_N", "tendon_force_N", np.maximum),
    ("tendon_elongation_peak_mm", "tendon_elongation_m", np.maximum),
    ("tendon_velocity_max_m_per_s", "tendon_velocity_m_per_s", np.maximum),
    ("tendon_velocity_min_m_per_s", "tendon_velocity_m_per_s", np.minimum),
    ("tendon_power_max_W", "tendon_power_W", np.maximum),
    ("tendon_power_min_W", "tendon_power_W", np.minimum),
    ("toe_reaction_force_peak_N", "toe_reaction_force_N", np.maximum),
    ("toe_moment_peak_Nm", "toe_moment_Nm", np.maximum),
    ("constraint_violation_max_mm", "constraint_violation_m", np.maximum),
)


def paper_summaries(models, sensordata: np.ndarray, times: np.ndarray, limits,
                    columns: dict | None = None) -> list:
    """Each paper variant's summary (the keys of `results.summarize` + the MuJoCo entries), or
    the error text of a diverged run, from (B, n, ns) sensor data and its `paper_columns`
    (computed here unless given). The operations are those of `results.summarize`, over the
    batch."""
    if columns is None:
        columns = paper_columns(models, sensordata)
    t, force, power = columns["time_s"], columns["tendon_force_N"], columns["tendon_power_W"]
    out = {key: extreme.reduce(columns[name], axis=1) for key, name, extreme in _PAPER_EXTREMA}
    positive = np.maximum(power, 0.0)
    out["tendon_elongation_peak_mm"] = out["tendon_elongation_peak_mm"] * 1e3
    out["constraint_violation_max_mm"] = out["constraint_violation_max_mm"] * 1e3
    out["timestep_s"] = t[:, 1] - t[:, 0]
    out["duration_s"] = t[:, -1] - t[:, 0]
    out["tendon_force_peak_time_s"] = _peak_times(t, force)
    out["tendon_energy_stored_J"] = (
        (t[:, 1:] - t[:, :-1]) * (positive[:, 1:] + positive[:, :-1]) / 2.0
    ).sum(axis=1)
    # A run is good if every sensor value is finite (a sum of finite values is finite, barring
    # overflow) and its clock is on the grid (MuJoCo resets a diverged state, so its clock
    # jumps back).
    good = np.isfinite(sensordata.sum(axis=(1, 2)))
    good &= np.abs(t - times[None, :]).max(axis=1) <= 1e-9
    values = {k: v.tolist() for k, v in out.items()}
    results = []
    for r, model in enumerate(models):
        if not good[r]:
            results.append(_diverged_text(model, times, t[r]))
            continue
        violation = values["constraint_violation_max_mm"][r]
        if violation > engine.MAX_CONSTRAINT_VIOLATION_M * 1e3:
            results.append(engine.loop_closure_text(violation))
            continue
        row = {"scenario": "paper", "engine": "mujoco", "pivot": "toe"}
        row["tendon_law"] = None  # filled below, in the single run's key order
        for key in ("timestep_s", *SUMMARY_KEYS):
            row[key] = values[key][r]
        row["integrator"] = engine.integrator_name(model)
        row["constraint_violation_max_mm"] = violation
        row["stability_limit_timestep_s"] = float(limits[r])
        results.append(row)
    return results


def _diverged_text(model, times, clock) -> str:
    """The diverged run's message: MuJoCo resets a diverged state, so its clock jumps back
    there (the first sample off the grid); a run that went non-finite on the grid is dated at
    its end."""
    off = ~(np.abs(clock - times) <= 1e-9)
    when = float(times[np.argmax(off)]) if np.any(off) else float(times[-1])
    return engine.diverged_text(when, model.opt.timestep)


def free_summary(setup: engine.RunSetup, sensordata, qpos, takeoff: Takeoff, data=None):
    """(timeseries, summary, arrays) of a finished free run: what `simulate` reports for it."""
    ts, extras, arrays = engine.finish_run(setup, sensordata, qpos, takeoff, data)
    return ts, mujoco_summary(setup.params, "free", ts, extras), arrays


def mujoco_summary(params: Parameters, scenario: str, ts: dict, extras: dict) -> dict:
    """A MuJoCo run's summary from its time series and engine entries: the header, the
    schema's keys (`summarize`), then the engine's (what `simulate` reports but the
    parameters)."""
    header = {
        "scenario": scenario,
        "engine": "mujoco",
        "pivot": "toe",
        "tendon_law": params.tendon_law,
        "timestep_s": float(ts["time_s"][1] - ts["time_s"][0]),
    }
    summary = summarize(ts, **header)
    summary.update(extras)
    return summary


# --------------------------------------------------------------------------------------------
# Rolling out a group (one step and sample count)
# --------------------------------------------------------------------------------------------
def _paper_group(runner, params_list, step, times, limits, want_states=False):
    models = runner.models("paper", len(params_list))
    initial = runner.initial_states(models, params_list, "paper", step)
    sensordata, states = runner.roll(models, initial, controls(params_list, times), "paper",
                                     want_states)
    results = paper_summaries(models, sensordata, times, limits)
    for params, result in zip(params_list, results, strict=True):
        if isinstance(result, dict):
            result["tendon_law"] = params.tendon_law
    return results, models, initial, sensordata, states


def _free_group(runner, params_list, step, times, limits, want_states=False):
    """Chunked rollouts as the single free run; each variant dropped at its take-off."""
    count = len(params_list)
    models = runner.models("free", count)
    state = runner.initial_states(models, params_list, "free", step)
    ctrl = controls(params_list, times)
    ix = model_index(default_structure("free"))
    toe_z, angle = ix.sensor["toe_force"] + 2, ix.sensor["foot_angle"]
    flex_limit = np.array([p.plantarflexion_limit_rad for p in params_list])[:, None]
    # Every variant's sensor rows in one array (a chunk is one assignment), cut at its end.
    recorded = np.empty((count, len(times), models[0].nsensordata))
    ends = np.full(count, len(times))
    qpos: list[list] = [[] for _ in range(count)]
    takeoffs: list = [Takeoff(float("nan"), "none")] * count
    results: list = [None] * count
    live = np.arange(count)
    chunk = max(1, int(round(engine.CHUNK_S / step)))
    for start in range(0, len(times), chunk):
        if not live.size:
            break
        span = times[start : start + chunk]
        sub = [models[i] for i in live]
        sd, st = runner.roll(sub, state[live], ctrl[live, start : start + len(span)], "free",
                             True)
        clock = sd[:, :, ix.sensor["clock"]]
        good = np.isfinite(sd.sum(axis=(1, 2))) & np.all(np.abs(clock - span) <= 1e-9, axis=1)
        hit = np.any((sd[:, :, toe_z] <= 0.0) | (flex_limit[live] - sd[:, :, angle] <= 0.0),
                     axis=1)
        if want_states:
            for j, i in enumerate(live):  # positions at t_k: the state before each step
                full = np.concatenate([state[i][None], st[j, :-1]])
                qpos[i].append(full[:, 1 : 1 + models[i].nq])
        state[live] = st[:, -1]
        recorded[live, start : start + len(span)] = sd
        for j in np.flatnonzero(~good):
            results[live[j]] = _diverged_text(models[live[j]], span, clock[j])
        for j in np.flatnonzero(good & hit):  # cut at take-off
            i = live[j]
            index, reason = engine.takeoff_index(params_list[i], models[i], sd[j])
            takeoffs[i] = Takeoff(float(span[index]), reason, start + index)
            ends[i] = start + index + 1
            if want_states:
                qpos[i][-1] = qpos[i][-1][: index + 1]
        live = live[np.flatnonzero(good & ~hit)]
    data = runner.data("free")
    series = []
    for i, params in enumerate(params_list):
        if results[i] is not None:
            series.append(None)
            continue
        setup = engine.RunSetup(params, "free", models[i], data, None, times, float(limits[i]))
        positions = np.concatenate(qpos[i]) if want_states else None
        try:
            ts, summary, arrays = free_summary(
                setup, recorded[i, : ends[i]], positions, takeoffs[i], data
            )
        except (engine.SimulationDiverged, FloatingPointError) as error:
            results[i] = str(error)
            series.append(None)
            continue
        results[i] = summary
        series.append((ts, arrays))
    return results, series


def _own_model_run(params: Parameters, scenario: str, duration_s, timestep_s):
    """(time series, summary as the batch path gives it, arrays) of a run on its own model."""
    ts, extras, arrays = engine.simulate_compiled(params, scenario, duration_s, timestep_s)
    return ts, mujoco_summary(params, scenario, ts, extras), arrays


def run_variants(
    params_list: list[Parameters],
    scenario: str = "paper",
    duration_s: float | None = None,
    timestep_s: float | None = None,
) -> list:
    """The summary of each variant, as `simulate(scenario, "mujoco", params=...)` gives it (the
    "parameters" entry left out), or its error text when it diverged or `check_plan` refused it.

    A pure function of its arguments (picklable in and out), run on this thread's BatchRunner;
    a refused step (above a variant's stability bound) raises ValueError. Batch rows pass the
    same checks before the run and the divergence and loop-closure checks after it; the paper
    batch keeps no time series, so `check_result`'s held-plate balance is checked on single runs
    only (`simulate`).
    """
    check_choice("scenario", scenario, SCENARIOS)
    runner = thread_runner()
    results: list = [None] * len(params_list)
    groups: dict[tuple, list[int]] = {}
    plans: dict[int, tuple] = {}
    for i, params in enumerate(params_list):
        try:  # the same refusals before the run as `simulate` (a row's error, not the sweep's)
            check_plan("mujoco", scenario, params)
        except ValueError as error:
            results[i] = str(error)
            continue
        if needs_own_model(params):
            try:
                results[i] = _own_model_run(params, scenario, duration_s, timestep_s)[1]
            except engine.SimulationDiverged as error:
                results[i] = str(error)
            continue
        step, times, limit = plan_run(params, scenario, duration_s, timestep_s)
        plans[i] = (times, limit)
        groups.setdefault((len(times), step), []).append(i)
    for (_, step), group_members in groups.items():
        times = plans[group_members[0]][0]
        # Rolled out POOL_SIZE at a time: each variant is independent of the others in its
        # rollout, so the rows do not depend on it; a small pool is quick to make per process.
        for start in range(0, len(group_members), POOL_SIZE):
            members = group_members[start : start + POOL_SIZE]
            group = [params_list[i] for i in members]
            limits = [plans[i][1] for i in members]
            if scenario == "paper":
                out = _paper_group(runner, group, step, times, limits)[0]
            else:
                out = _free_group(runner, group, step, times, limits)[0]
            for i, result in zip(members, out, strict=True):
                results[i] = result
    return results


# --------------------------------------------------------------------------------------------
# The single run: a batch of one, through the same functions
# --------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=32)
def _prepared_paper(params: Parameters, step: float, nsample: int):
    """A paper run's own model (not a pool's), start state and controls, kept for reruns of the
    same parameters (as the compiled model used to be): what `BatchRunner.initial_states` and
    `controls` give for a batch of one."""
    model = copy.copy(template(default_structure("paper")))
    data = mujoco.MjData(model)
    key = model_index(default_structure("paper")).key
    apply_parameters(model, data, params, "paper", step)
    mujoco.mj_resetDataKeyframe(model, data, key)
    initial = np.empty((1, mujoco.mj_stateSize(model, STATE_SPEC)))
    mujoco.mj_getState(model, data, initial[0], STATE_SPEC)
    ctrl = controls([params], np.arange(nsample) * step)
    for array in (initial, ctrl):
        array.flags.writeable = False  # shared between calls
    return model, initial, ctrl

def simulate_mujoco(
    params: Parameters,
    scenario: str = "paper",
    duration_s: float | None = None,
    timestep_s: float | None = None,
) -> tuple[dict[str, np.ndarray], dict, dict]:
    """Time series, the summary (every key `simulate` reports but the parameters) and the
    arrays for rendering (qpos at t_k); SimulationDiverged when the run went unstable."""
    check_choice("scenario", scenario, SCENARIOS)
    if needs_own_model(params):
        return _own_model_run(params, scenario, duration_s, timestep_s)
    step, times, limit = plan_run(params, scenario, duration_s, timestep_s)
    runner = thread_runner()
    if scenario == "free":
        results, series = _free_group(runner, [params], step, times, [limit], True)
        if isinstance(results[0], str):
            raise engine.SimulationDiverged(results[0])
        ts, arrays = series[0]
        return ts, results[0], arrays
    prepared = _prepared_paper(params, step, len(times))
    model, initial, ctrl = prepared
    sensordata, states = runner.roll([model], initial, ctrl, "paper", True)
    columns = paper_columns([model], sensordata)
    results = paper_summaries([model], sensordata, times, [limit], columns)
    if isinstance(results[0], str):
        raise engine.SimulationDiverged(results[0])
    results[0]["tendon_law"] = params.tendon_law
    # Every sensor value was finite (paper_summaries checked), so is every column here; the
    # columns are `mujoco_engine.measurements`' (the same operations), row 0 of the batch.
    ts = {name: column[0] for name, column in columns.items()}
    qpos = np.concatenate([initial[:1], states[0, :-1]])[:, 1 : 1 + model.nq]
    return ts, results[0], {"qpos": qpos}

