"""The checks of an optimal jump: the mesh check, and the replays of the optimal activation
through the forward engines (the search's, the bond graph, MuJoCo), each with the problem's
rule checked on its path."""

from __future__ import annotations

from typing import Any

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import Result
from mtc_mujoco.studies.optimal import forward
from mtc_mujoco.studies.optimal.model import JumpModel
from mtc_mujoco.studies.optimal.options import (
    MIN_MESH,
    REPLAY_SPEED_TOLERANCE_M_PER_S,
    OptimalOptions,
)
from mtc_mujoco.studies.optimal.problem import path_holds
from mtc_mujoco.studies.optimal.results import Guess, MeshCheck, OptimalJump, Replay
from mtc_mujoco.studies.optimal.solve import solve

# Samples of the replay's table per mesh interval: the drive's PCHIP through the collocation's
# piecewise-linear activation then keeps close to its straight pieces.
TABLE_SAMPLES_PER_INTERVAL = 8
# How far past the optimum's take-off a replay runs (a fraction of the contact), so that a
# forward run reaches its own take-off
REPLAY_MARGIN = 0.2
# The replays' steps [s]: MuJoCo's of the search's excitations (its default step for an
# activation table, 0.8 ms, diverged where a pumping optimum slackens the tendon); the bond
# graph's output grid, its default
REPLAY_STEP_S = {"mujoco": 1e-4, "bondgraph": 1e-4}
# The replays' quantities: (the optimum's key, the engine summary's key)
REPLAYED = (("takeoff_time_s", "takeoff_event_time_s"), ("jump_height_m", "jump_height_m"),
            ("body_rise_peak_m", "body_rise_peak_m"),
            ("takeoff_velocity_m_per_s", "takeoff_velocity_m_per_s"))


def guess_from_jump(jump: OptimalJump, mesh: int) -> Guess:
    """A converged solution resampled on ``mesh`` intervals, one phase (the mesh check's
    start, and a sweep's continuation)."""
    ts = jump.timeseries
    t_f = float(ts["time_s"][-1])
    tau = np.linspace(0.0, t_f, mesh + 1)
    pick = {"theta": "foot_angle_rad", "omega": "foot_rate_rad_per_s", "fibre": "fibre_length_m",
            "a": "activation", "v_f": "fibre_velocity_m_per_s", "u": "excitation"}
    nodes = {key: np.interp(tau, ts["time_s"], ts[col]) for key, col in pick.items()}
    return Guess(label=f"the {len(ts['time_s']) - 1}-interval solution",
                 phase_durations_s=(t_f,), phase_meshes=(mesh,), nodes=nodes,
                 search_value=jump.goal_value, takeoff_reason=jump.takeoff_reason)


def phased_guess(jump: OptimalJump, options: OptimalOptions, mesh: int) -> Guess:
    """`guess_from_jump` on the problem's phases (a counter-movement's split at its lowest
    node, in the same share of the mesh)."""
    if options.problem != "counter-movement":
        return guess_from_jump(jump, mesh)
    ts = jump.timeseries
    t, low_k = ts["time_s"], int(np.argmin(ts["body_height_m"]))
    low, t_f = float(t[low_k]), float(t[-1])
    first = int(np.clip(round(mesh * low_k / (len(t) - 1)), 2, mesh - 2))
    tau = np.concatenate([np.linspace(0.0, low, first + 1),
                          np.linspace(low, t_f, mesh - first + 1)[1:]])
    one = guess_from_jump(jump, mesh)
    pick = {"theta": "foot_angle_rad", "omega": "foot_rate_rad_per_s", "fibre": "fibre_length_m",
            "a": "activation", "v_f": "fibre_velocity_m_per_s", "u": "excitation"}
    nodes = {key: np.interp(tau, t, ts[col]) for key, col in pick.items()}
    return Guess(label=one.label, phase_durations_s=(low, t_f - low),
                 phase_meshes=(first, mesh - first), nodes=nodes,
                 search_value=jump.goal_value, takeoff_reason=jump.takeoff_reason)


def mesh_check(params: Parameters, options: OptimalOptions, jump: OptimalJump) -> MeshCheck:
    """The goal on half the mesh (at least `MIN_MESH`), started from ``jump`` resampled with
    its take-off condition (so it measures the discretisation, not another local optimum)."""
    coarse_mesh = max(options.mesh_intervals // 2, MIN_MESH)
    coarse = solve(params, options.replace(mesh_intervals=coarse_mesh),
                   (phased_guess(jump, options, coarse_mesh),), both=False).jump
    fine = jump.goal_value
    return MeshCheck(mesh_intervals=options.mesh_intervals, coarse_mesh_intervals=coarse_mesh,
                     goal_value=fine, coarse_goal_value=coarse.goal_value,
                     relative_change=abs(coarse.goal_value - fine) / abs(fine),
                     coarse_takeoff_time_s=coarse.takeoff_time_s)


def activation_table(jump: OptimalJump) -> Any:
    """The optimal activation a(t) as a drive table (kind activation_1): the nodes' values
    joined linearly (the trapezoidal rule's reading), `TABLE_SAMPLES_PER_INTERVAL` samples per
    interval, held at the take-off value for `REPLAY_MARGIN` of the contact after it."""
    return activation_table_of(jump.timeseries["time_s"], jump.timeseries["activation"])


def activation_table_of(t: np.ndarray, a: np.ndarray) -> Any:
    """`activation_table` of the nodes' times ``t`` [s] and activations ``a``."""
    from mtc_mujoco.core.drive import TableDrive

    count = (len(t) - 1) * TABLE_SAMPLES_PER_INTERVAL
    step = float(t[-1]) / count
    extra = max(int(count * REPLAY_MARGIN), 2)
    inside = np.linspace(0.0, float(t[-1]), count + 1)
    times = np.concatenate([inside, t[-1] + step * np.arange(1, extra + 1)])
    values = np.concatenate([np.interp(inside, t, a), np.full(extra, a[-1])])
    return TableDrive(time_s=times, values=np.clip(values, 0.0, 1.0), kind="activation_1",
                      source="optimal activation")


def replay_duration_s(table: Any, engine: str) -> float:
    """How long ``engine`` replays ``table``: a table step and the engine's own fixed step
    (`REPLAY_STEP_S`) short of its end, since an engine with a fixed step rounds the run's last
    sample up by up to one step, and on a fine mesh the table's step is the shorter."""
    end, before = float(table.time_s[-1]), float(table.time_s[-2])
    return end - (end - before) - REPLAY_STEP_S[engine]


def replay_engines(params: Parameters, search_engine: str) -> tuple[str, ...]:
    """The engines that replay an optimum: the search's, the bond graph, and MuJoCo where the
    curves are its own (MuJoCo's muscle has only its piecewise quadratics)."""
    engines = [search_engine, "bondgraph"]
    if params.hill_curves == "mujoco":
        engines.append("mujoco")
    return tuple(dict.fromkeys(engines))


def replay_run(params: Parameters, jump: OptimalJump, engine: str) -> Result:
    """The forward run of ``engine`` (bondgraph, mujoco) under the optimal activation
    (`activation_table`, hill_activation "derived"), long enough to take off: the `Result`."""
    from mtc_mujoco.engines.registry import make_plan
    from mtc_mujoco.engines.simulate import run_plan

    table = activation_table(jump)
    # hill_curves given, so an engine without the optimum's curves refuses rather than runs
    # its own; the reads are the optimal jump's (`problem.check_fixed`)
    plan = make_plan("free", engine, params=params.replace(hill_activation="derived"),
                     drive=table, hill_curves=params.hill_curves,
                     duration_s=replay_duration_s(table, engine), check_reads=False,
                     timestep_s=REPLAY_STEP_S[engine])
    return run_plan(plan)


def _model_replay(params: Parameters, jump: OptimalJump) -> tuple[dict[str, Any], dict]:
    """The collocation's equations run forward under the optimal activation: (summary keys,
    path columns)."""
    ts = jump.timeseries
    runs = forward.run_activation(JumpModel(params), ts["time_s"], ts["activation"],
                                  float(ts["time_s"][-1]) * (1.0 + REPLAY_MARGIN))
    v = float(runs.takeoff_velocity_m_per_s[0])
    found = bool(np.isfinite(runs.takeoff_time_s[0]))
    summary = {"takeoff_reason": ("toe_reaction_zero", "plantarflexion_limit", "none")[
                   int(runs.reason[0])],
               "takeoff_event_time_s": float(runs.takeoff_time_s[0]) if found else None,
               "takeoff_velocity_m_per_s": v if found else None,
               "jump_height_m": max(v, 0.0) ** 2 / (2.0 * params.gravity_m_per_s2)
               if found else None,
               "body_rise_peak_m": float(runs.rise_m[0]) if found else None}
    inside = np.isfinite(runs.height_m[0])
    path = {"body_height_m": runs.height_m[0, inside],
            "body_velocity_m_per_s": runs.velocity_m_per_s[0, inside],
            "foot_angle_rad": runs.foot_angle_rad[0, inside]}
    return summary, path


_REPLAY_VALUES = ("takeoff_reason", "goal_value",
                  *(key for pair in REPLAYED for key in (pair[0], f"{pair[0]}_relative")))


def replay(params: Parameters, options: OptimalOptions, jump: OptimalJump,
           engine: str) -> Replay:
    """The optimal activation replayed by ``engine`` ("model": the collocation's equations
    forward; bondgraph; mujoco): the table is the activation itself, so the replay tests the
    mechanics and the muscle, not a second integration of the activation dynamics. Its
    take-off and jump against the prediction, its goal value, its path's rule; an engine's
    refusal of the run is recorded in the `Replay`."""
    if engine == "model":
        summary, path = _model_replay(params, jump)
    else:
        try:
            run = replay_run(params, jump, engine)
        except RunFailure as failure:  # recorded: a finding about the optimum, not a crash
            return Replay(replay_engine=engine, path_rule_holds=False, failure=str(failure),
                          **{name: None for name in _REPLAY_VALUES})
        summary, path = run.summary, run.timeseries
    values: dict[str, Any] = {}
    for key, engine_key in REPLAYED:
        value = summary.get(engine_key)
        predicted = getattr(jump, key)
        values[key] = None if value is None else float(value)
        values[f"{key}_relative"] = (None if value is None
                                     else (float(value) - predicted) / predicted)
    holds = bool(path_holds(options.problem, path["body_height_m"][:-1],
                            path["body_velocity_m_per_s"][:-1], path["foot_angle_rad"][:-1],
                            REPLAY_SPEED_TOLERANCE_M_PER_S)[0])
    goal = {"rise": values["body_rise_peak_m"], "flight": values["jump_height_m"],
            "takeoff_speed": values["takeoff_velocity_m_per_s"]}.get(options.goal)
    return Replay(replay_engine=engine, takeoff_reason=summary.get("takeoff_reason"),
                  goal_value=goal, path_rule_holds=holds, **values)
