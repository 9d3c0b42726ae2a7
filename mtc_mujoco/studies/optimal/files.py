"""The optimal jump's files: `optimize` solves the problem (`studies.optimal.solve`, or OpenSim Moco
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
from pathlib import Path
from typing import Any, Protocol

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.studies.optimal import checks as optimal_checks
from mtc_mujoco.studies.optimal import solve as optimal
from mtc_mujoco.studies.optimal.choices import SOLVERS  # the command line's choices
from mtc_mujoco.studies.optimal.figures import draw_jump
from mtc_mujoco.studies.optimal.problem import check_fields_read

CSV_COLUMNS = ("time_s", "excitation", "activation", "foot_angle_rad", "foot_rate_rad_per_s",
               "body_height_m", "body_velocity_m_per_s", "fibre_length_m",
               "fibre_velocity_m_per_s", "contractile_force_N", "tendon_elongation_m",
               "tendon_force_N", "toe_reaction_force_N")
CLIP_NAME = "optimal.mp4"


class ClipWriter(Protocol):
    """What draws the replay clip (the outputs layer's renderer, handed down by its caller)."""

    def check(self) -> None:
        """Refuse an unusable GL backend, before any work."""

    def write(self, result: Result, path: Path) -> None:
        """Draw ``result`` (a MuJoCo run) into the clip ``path``."""


def optimal_files(clip: bool) -> list[str]:
    """The files `optimize` writes (the clip when ``clip``)."""
    return ["optimal.json", "optimal_timeseries.csv", "optimal.png", *([CLIP_NAME] * clip)]


def optimize(out: str | Path | None = None, goal: str = "jump_height", curves: str = "mujoco",
             mesh: int = 100, force: bool = False, replay: bool = True,
             params: Parameters | None = None, target_jump_height_m: float | None = None,
             max_iterations: int = optimal.IPOPT_MAX_ITERATIONS,
             allow_counter_movement: bool = False, solver: str = "own",
             clip: bool | None = None,
             clip_writer: ClipWriter | None = None, **overrides: Any) -> dict[str, Any]:
    """Solve the optimal free jump with the Hill muscle and write its files to ``out``.

    goal: `studies.optimal.problem.GOALS`; curves: the Hill curve set (mujoco, degroote2016);
    mesh: intervals (>= `studies.optimal.problem.MIN_MESH`; the mesh check solves mesh // 2 too);
    replay: the
    optimal activation through the bond graph and, for MuJoCo's curves, MuJoCo; params: the
    model (default the package's, muscle hill); target_jump_height_m: goal effort's flight [m];
    max_iterations: IPOPT's limit per solve; allow_counter_movement: the plate may turn below
    its start angle (down to -pi/4) before it pushes; solver: "own" (CasADi + IPOPT) or "moco"
    (OpenSim Moco on the exported model, goal takeoff_speed and De Groote's curves only,
    `studies.optimal.moco`, compared with the own solver's solution of the same problem);
    clip: write optimal.mp4 (default: with MuJoCo's curves and the own solver, when a
    ``clip_writer`` draws it: `mtc_mujoco.optimize` hands down MuJoCo's renderer). Returns the
    summary optimal.json holds (the model's parameters under "parameters"). ``overrides``
    change fields of ``params`` (``body_mass_kg=60``); one the optimal jump does not read is
    refused (`problem.check_fields_read`: Eq. 1's amplitude, the junction's bead, ...). Raises
    ArgumentError for a bad problem (before any work), RunFailure when a solve does not
    converge (then nothing is written)."""
    params = optimal_parameters(params, curves, overrides)
    problem = optimal.OptimalProblem(goal, mesh, target_jump_height_m, max_iterations,
                                     allow_counter_movement)
    clip = _check(params, problem, solver, clip, clip_writer is not None)
    outputs = OutputSet(Path(out), optimal_files(clip), force, owner="optimize") if out else None
    if clip and clip_writer is not None:
        clip_writer.check()  # an unusable MUJOCO_GL is refused here, before the solve
    if solver == "moco":
        summary, jump = _moco(params, problem)
    else:
        summary, jump = _own(params, problem, replay)
    summary["parameters"] = params.as_dict()
    if outputs is not None:
        with outputs as staging:
            (staging / "optimal.json").write_text(json_text(summary))
            _write_csv(staging / "optimal_timeseries.csv", jump.timeseries)
            draw_jump(jump, staging / "optimal.png")
            if clip and clip_writer is not None:
                result = optimal_checks.replay_run(params, jump, "mujoco")
                clip_writer.write(result, staging / CLIP_NAME)
    return summary


def optimal_parameters(params: Parameters | None, curves: str, overrides: dict) -> Parameters:
    """The model of the optimal jump: ``params`` (default the package's) with the Hill muscle,
    ``curves`` and ``overrides``; a field given that the problem does not read, or a muscle
    model or curve set given against it, is refused."""
    if overrides.get("muscle_model", "hill") != "hill":
        raise ArgumentError(
            f"the optimal jump is the Hill muscle's; drop muscle_model={overrides['muscle_model']}")
    if overrides.get("hill_curves", curves) != curves:
        raise ArgumentError(
            f"hill_curves={overrides['hill_curves']} and <curves> {curves} disagree; give the "
            "curves with <curves>")
    params = (params or Parameters()).replace(**{**overrides, "muscle_model": "hill",
                                                 "hill_curves": curves})
    check_fields_read(params, set(overrides) - {"muscle_model", "hill_curves"})
    return params


def _check(params: Parameters, problem: optimal.OptimalProblem, solver: str,
           clip: bool | None, can_draw: bool) -> bool:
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
    if clip and not can_draw:
        raise ArgumentError("<clip> needs a renderer; call mtc_mujoco.optimize, which draws "
                            "MuJoCo's replay, or drop <clip>")
    if clip and not (mujoco_curves and solver == "own"):
        raise ArgumentError(
            "the clip is MuJoCo's replay, which has MuJoCo's curves only: drop <clip> or use "
            "curves mujoco with solver own")
    if clip is None:
        return bool(mujoco_curves and solver == "own" and can_draw)
    return bool(clip)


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
    from mtc_mujoco.studies.optimal.moco import solve_moco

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



def _write_csv(path: Path, ts: dict) -> None:
    """The nodes' columns (`CSV_COLUMNS`, those the solution has) at ten significant digits."""
    columns = [name for name in CSV_COLUMNS if name in ts]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for k in range(len(ts["time_s"])):
            writer.writerow([f"{float(ts[name][k]):.10g}" for name in columns])
