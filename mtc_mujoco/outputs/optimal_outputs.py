"""The optimal jump's files: `optimize` solves the problem (`studies.optimal`, or OpenSim Moco
with `solver="moco"`), checks it and writes one output set.

Files (`optimal_files`): optimal.json (the summary, the solver's statistics, the mesh check, the
maximal-excitation bound and the replays), optimal_timeseries.csv (the collocation nodes),
optimal.png (excitation and activation, tendon and fibre forces, tendon elongation and fibre
length, body height and speed), and optimal.mp4, MuJoCo's replay of the optimal activation
(MuJoCo's curves only: its muscle has no others). Nothing is written unless every solve
converged.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.outputs.defaults import SOLVERS  # the command line's choices
from mtc_mujoco.outputs.optimal_figures import draw_jump
from mtc_mujoco.studies import optimal, optimal_checks

CSV_COLUMNS = ("time_s", "excitation", "activation", "foot_angle_rad", "foot_rate_rad_per_s",
               "body_height_m", "body_velocity_m_per_s", "fibre_length_m",
               "fibre_velocity_m_per_s", "contractile_force_N", "tendon_elongation_m",
               "tendon_force_N", "toe_reaction_force_N")
CLIP_NAME = "optimal.mp4"


def optimal_files(clip: bool) -> list[str]:
    """The files `optimize` writes (the clip when ``clip``)."""
    return ["optimal.json", "optimal_timeseries.csv", "optimal.png", *([CLIP_NAME] * clip)]


def optimize(out: str | Path | None = None, goal: str = "jump_height", curves: str = "mujoco",
             mesh: int = 100, force: bool = False, replay: bool = True,
             params: Parameters | None = None, target_jump_height_m: float | None = None,
             max_iterations: int = optimal.IPOPT_MAX_ITERATIONS,
             allow_counter_movement: bool = False, solver: str = "own",
             clip: bool | None = None) -> dict[str, Any]:
    """Solve the optimal free jump with the Hill muscle and write its files to ``out``.

    goal: `studies.optimal.GOALS`; curves: the Hill curve set (mujoco, degroote2016); mesh:
    intervals (>= `studies.optimal.MIN_MESH`; the mesh check solves mesh // 2 too); replay: the
    optimal activation through the bond graph and, for MuJoCo's curves, MuJoCo; params: the
    model (default the package's, muscle hill); target_jump_height_m: goal effort's flight [m];
    max_iterations: IPOPT's limit per solve; allow_counter_movement: the plate may turn below
    its start angle (down to -pi/4) before it pushes; solver: "own" (CasADi + IPOPT) or "moco"
    (OpenSim Moco on the exported model, goal takeoff_speed and De Groote's curves only,
    `studies.optimal_moco`, compared with the own solver's solution of the same problem);
    clip: write optimal.mp4 (default: with MuJoCo's curves and the own solver). Returns the
    summary optimal.json holds. Raises ArgumentError for a bad problem
    (before any work), RunFailure when a solve does not converge (then nothing is written)."""
    params = replace(params or Parameters(muscle_model="hill"), muscle_model="hill",
                     hill_curves=curves)
    problem = optimal.OptimalProblem(goal, mesh, target_jump_height_m, max_iterations,
                                     allow_counter_movement)
    clip = _check(params, problem, solver, clip)
    outputs = OutputSet(Path(out), optimal_files(clip), force, owner="optimize") if out else None
    if clip:
        from mtc_mujoco.outputs.gl import choose_gl_backend

        choose_gl_backend()  # an unusable MUJOCO_GL is refused here, before the solve
    if solver == "moco":
        summary, jump = _moco(params, problem)
    else:
        summary, jump = _own(params, problem, replay)
    if outputs is not None:
        with outputs as staging:
            (staging / "optimal.json").write_text(json.dumps(_clean(summary), indent=2) + "\n")
            _write_csv(staging / "optimal_timeseries.csv", jump.timeseries)
            draw_jump(jump, staging / "optimal.png")
            if clip:
                _write_clip(params, jump, staging / CLIP_NAME)
    return summary


def _check(params: Parameters, problem: optimal.OptimalProblem, solver: str,
           clip: bool | None) -> bool:
    """Refuse a bad choice of solver or clip; returns whether to write the clip."""
    problem.check(params)
    if solver not in SOLVERS:
        raise ArgumentError(f"<solver> must be one of {', '.join(SOLVERS)}, got {solver!r}")
    if solver == "moco" and (problem.goal != "takeoff_speed" or params.hill_curves
                             != "degroote2016" or problem.allow_counter_movement):
        raise ArgumentError(
            "solver moco solves the problem Moco can state: goal takeoff_speed with curves "
            "degroote2016 from standing; set <goal> takeoff_speed and <curves> degroote2016 "
            "and drop <allow_counter_movement>")
    mujoco_curves = params.hill_curves == "mujoco"
    if clip and not (mujoco_curves and solver == "own"):
        raise ArgumentError(
            "the clip is MuJoCo's replay, which has MuJoCo's curves only: drop <clip> or use "
            "curves mujoco with solver own")
    return bool(mujoco_curves and solver == "own") if clip is None else bool(clip)


def _own(params: Parameters, problem: optimal.OptimalProblem, replay: bool):
    """The package's collocation: (summary with the checks, jump)."""
    jump = optimal.solve(params, problem)
    summary = dict(jump.summary)
    summary["mesh_check"] = optimal_checks.mesh_check(params, problem, jump)
    summary["maximal_excitation"] = optimal_checks.maximal_excitation_summary(params)
    if replay:
        summary["replay"] = {engine: optimal_checks.replay(params, jump, engine)
                             for engine in optimal_checks.replay_engines(params)}
    return summary, jump


def _moco(params: Parameters, problem: optimal.OptimalProblem):
    """OpenSim Moco's solution of the takeoff_speed problem: (summary, jump)."""
    from mtc_mujoco.studies.optimal_moco import solve_moco

    moco = solve_moco(params, problem.mesh, problem.max_iterations)
    timeseries = moco.pop("timeseries")
    summary = {"goal": problem.goal, "goal_value": moco["takeoff_velocity_m_per_s"],
               "hill_curves": params.hill_curves, "tendon_law": params.tendon_law,
               "least_toe_reaction_N": moco.pop("min_toe_reaction_N"), **moco}
    own = optimal.solve(params, problem)
    summary["own_solver"] = {key: own.summary[key] for key in (
        "takeoff_time_s", "takeoff_velocity_m_per_s", "jump_height_m", "least_toe_reaction_N")}
    summary["own_solver"]["relative_difference"] = (
        moco["takeoff_velocity_m_per_s"] / own.summary["takeoff_velocity_m_per_s"] - 1.0)
    return summary, optimal.OptimalJump(summary, timeseries, moco["solver"])


def _write_clip(params: Parameters, jump: optimal.OptimalJump, path: Path) -> None:
    """MuJoCo's replay of the optimal activation as a clip (the free scenario's camera)."""
    from mtc_mujoco.outputs.rendering import render_clip

    result = optimal_checks.replay_run(params, jump, "mujoco")
    render_clip(result=result, out=path, progress=False, scenario="free")


def _clean(value: Any) -> Any:
    """JSON values: floats that are not finite become null (never NaN written as valid)."""
    if isinstance(value, dict):
        return {key: _clean(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _write_csv(path: Path, ts: dict) -> None:
    """The nodes' columns (`CSV_COLUMNS`, those the solution has) at ten significant digits."""
    columns = [name for name in CSV_COLUMNS if name in ts]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for k in range(len(ts["time_s"])):
            writer.writerow([f"{float(ts[name][k]):.10g}" for name in columns])
