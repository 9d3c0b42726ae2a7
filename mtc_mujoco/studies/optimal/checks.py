"""The checks of an optimal jump (`studies.optimal.solve`): the mesh check, the bound of maximal
constant excitation, and the replays of the optimal activation through the forward engines."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.solve import (
    MIN_MESH,
    OptimalJump,
    OptimalProblem,
    guess_from_jump,
    maximal_effort_run,
    solve,
)

# Samples of the replay's table per mesh interval: the drive's PCHIP through the collocation's
# piecewise-linear activation then keeps close to its straight pieces.
TABLE_SAMPLES_PER_INTERVAL = 8


def mesh_check(params: Parameters, problem: OptimalProblem, jump: OptimalJump
               ) -> dict[str, Any]:
    """The goal on half the mesh (mesh // 2 intervals, at least `MIN_MESH`), started from
    ``jump`` resampled (so it measures the discretisation, not another local optimum): the
    relative change |coarse - fine| / |fine| and both values."""
    coarse_mesh = max(problem.mesh // 2, MIN_MESH)
    coarse = solve(params, replace(problem, mesh=coarse_mesh),
                   (guess_from_jump(jump, coarse_mesh),))
    fine_value, coarse_value = jump.summary["goal_value"], coarse.summary["goal_value"]
    return {
        "mesh_intervals": problem.mesh,
        "coarse_mesh_intervals": coarse_mesh,
        "goal_value": fine_value,
        "coarse_goal_value": coarse_value,
        "relative_change": abs(coarse_value - fine_value) / abs(fine_value),
        "coarse_takeoff_time_s": coarse.summary["takeoff_time_s"],
    }


def maximal_excitation_summary(params: Parameters) -> dict[str, Any]:
    """The maximal-effort forward run's take-off, flight and rise (the bound to beat)."""
    summary = maximal_effort_run(params)[1]
    return {key: summary.get(key) for key in (
        "takeoff_time_s", "takeoff_event_time_s", "takeoff_reason", "takeoff_velocity_m_per_s",
        "jump_height_m", "body_rise_peak_m")}


def activation_table(jump: OptimalJump) -> Any:
    """The optimal activation a(t) as a drive table (kind activation_1): the nodes' values
    joined linearly (the trapezoidal rule's reading), `TABLE_SAMPLES_PER_INTERVAL` samples per
    interval, held at the take-off value for a fifth of the contact after it, so a forward
    run reaches its own take-off."""
    from mtc_mujoco.core.drive import TableDrive

    t, a = jump.timeseries["time_s"], jump.timeseries["activation"]
    step = float(t[1] - t[0]) / TABLE_SAMPLES_PER_INTERVAL
    extra = max((len(t) - 1) * TABLE_SAMPLES_PER_INTERVAL // 5, 2)
    inside = np.linspace(0.0, float(t[-1]), (len(t) - 1) * TABLE_SAMPLES_PER_INTERVAL + 1)
    times = np.concatenate([inside, t[-1] + step * np.arange(1, extra + 1)])
    values = np.concatenate([np.interp(inside, t, a), np.full(extra, a[-1])])
    return TableDrive(time_s=times, values=np.clip(values, 0.0, 1.0), kind="activation_1",
                      source="optimal activation")


def replay_engines(params: Parameters) -> tuple[str, ...]:
    """The forward engines that replay an optimum of ``params``: the bond graph, and MuJoCo
    where the curves are its own (MuJoCo's muscle has only its piecewise quadratics)."""
    return ("bondgraph", "mujoco") if params.hill_curves == "mujoco" else ("bondgraph",)


def replay_run(params: Parameters, jump: OptimalJump, engine: str) -> Any:
    """The forward run of ``engine`` under the optimal activation (`activation_table`,
    hill_activation "derived"), long enough to take off: the `Result`."""
    from mtc_mujoco.engines.simulate import simulate

    table = activation_table(jump)
    # hill_curves given, so an engine without the optimum's curves refuses rather than runs
    # its own
    return simulate("free", engine, params=replace(params, hill_activation="derived"),
                    drive=table, hill_curves=params.hill_curves,
                    duration_s=float(table.time_s[-2]))


def replay(params: Parameters, jump: OptimalJump, engine: str) -> dict[str, Any]:
    """The optimal activation replayed by a forward engine (`replay_run`: the table is the
    activation itself, so the replay tests the mechanics and the muscle, not a second
    integration of the activation dynamics): its take-off and jump against the prediction,
    with relative differences ((replay - predicted) / predicted)."""
    s, predicted = replay_run(params, jump, engine).summary, jump.summary
    out: dict[str, Any] = {"engine": engine, "takeoff_reason": s.get("takeoff_reason")}
    for key, replay_key in (("takeoff_time_s", "takeoff_event_time_s"),
                            ("jump_height_m", "jump_height_m"),
                            ("body_rise_peak_m", "body_rise_peak_m"),
                            ("takeoff_velocity_m_per_s", "takeoff_velocity_m_per_s")):
        value = s.get(replay_key)
        out[key] = value
        out[f"{key}_relative"] = (None if value is None
                                  else (float(value) - predicted[key]) / predicted[key])
    return out
