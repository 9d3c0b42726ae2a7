"""The optimal jump's files: `optimize` finds the optimum (`studies.optimal.found`, or OpenSim
Moco with solver "moco", or tracks a recording), checks it and writes one output set.

Files (`optimal_files`): optimal.json (the problem stated, the jump, its certificate, the
options and the parameters; every key in the schema's group "optimal"), optimal_timeseries.csv
(the collocation nodes), optimal.png (excitation and activation, tendon and fibre forces, tendon
elongation and fibre length, body height and speed), and optimal.mp4, MuJoCo's replay of the
optimal activation (MuJoCo's curves only: its muscle has no others). Nothing is written unless
every solve converged and the optimum holds against its search.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.studies.optimal.figures import draw_jump
from mtc_mujoco.studies.optimal.options import OptimalOptions
from mtc_mujoco.studies.optimal.problem import check_fixed, check_target, standing_params
from mtc_mujoco.studies.optimal.results import OptimalJump, OptimalResult, to_json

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


def optimize(out: str | Path | None = None, options: OptimalOptions | None = None, *,
             params: Parameters | None = None, fixed: Mapping[str, Any] | None = None,
             force: bool = False, clip_writer: ClipWriter | None = None,
             **fields: Any) -> OptimalResult:
    """Find the optimal free jump with the Hill muscle and write its files to ``out``.

    options: an `OptimalOptions` (the problem, goal, curves, mesh, contact bound, search,
    solver, replays, clip, tracking), or its fields as keywords; params: the model (default
    the package's; the problem puts it at quiet standing with the options' curves); fixed:
    `Parameters` fields to set (the command line's --set), each one the optimal jump reads
    (`problem.check_fixed`); force: overwrite an earlier optimize's files; clip_writer: what
    draws optimal.mp4 (`mtc_mujoco.optimize` hands down MuJoCo's renderer). Returns the
    `OptimalResult` optimal.json holds. Raises ArgumentError for a bad problem (before any
    work), RunFailure when no solve converges or the optimum falls below its search (then
    nothing is written)."""
    options = OptimalOptions.make(options, **fields)
    params = _params(params, fixed, options)
    clip = _check(params, options, clip_writer is not None)
    outputs = OutputSet(Path(out), optimal_files(clip), force, owner="optimize") if out else None
    if clip and clip_writer is not None:
        clip_writer.check()  # an unusable MUJOCO_GL is refused here, before the solve
    result = _solved(params, options)
    if outputs is not None:
        with outputs as staging:
            (staging / "optimal.json").write_text(json_text(to_json(result)))
            shown = result.jump if result.moco is None else result.moco.moco  # Moco's own
            _write_csv(staging / "optimal_timeseries.csv", shown.timeseries)
            draw_jump(shown, staging / "optimal.png")
            if clip and clip_writer is not None:
                from mtc_mujoco.studies.optimal.checks import replay_run
                from mtc_mujoco.studies.optimal.found import problem_params

                run = replay_run(problem_params(params, options), result.jump, "mujoco")
                clip_writer.write(run, staging / CLIP_NAME)
    return result


def _params(params: Parameters | None, fixed: Mapping[str, Any] | None,
            options: OptimalOptions) -> Parameters:
    """The model: ``params`` (default the package's) with ``fixed`` set, every field set (or
    changed from the defaults) one the optimal jump reads (the Hill muscle and the options'
    curves are the problem's own)."""
    if params is not None and not isinstance(params, Parameters):
        raise ArgumentError(f"<params> must be a Parameters, got {type(params).__name__}")
    base = params or Parameters()
    own = {"muscle_model": "hill", "hill_curves": options.hill_curves}
    changed = [k for k, v in base.changed_fields().items() if own.get(k) != v]
    check_fixed([*changed, *(fixed or {})], base.replace(muscle_model="hill"))
    return base.replace(**dict(fixed)) if fixed else base


def _check(params: Parameters, options: OptimalOptions, can_draw: bool) -> bool:
    """Refuse a bad choice of solver, clip or tracking; returns whether to write the clip."""
    from mtc_mujoco.studies.optimal.model import JumpModel

    JumpModel(params.replace(muscle_model="hill"))  # refuses a tendon law it cannot express
    check_target(standing_params(params), options)
    if options.solver == "moco" and (options.goal != "takeoff_speed" or options.hill_curves
                                     != "degroote2016" or options.problem != "squat"):
        raise ArgumentError(
            "solver moco solves the problem Moco can state: goal takeoff_speed with curves "
            "degroote2016 and problem squat; set <goal> takeoff_speed, <curves> degroote2016 "
            "and <problem> squat")
    if options.track is not None and options.solver == "moco":
        raise ArgumentError("<track> is solved by the package's collocation; drop <solver> "
                            "moco")
    own = options.solver == "own" and options.track is None
    mujoco_curves = options.hill_curves == "mujoco"
    if options.clip and not can_draw:
        raise ArgumentError("<clip> needs a renderer; call mtc_mujoco.optimize, which draws "
                            "MuJoCo's replay, or drop <clip>")
    if options.clip and not (mujoco_curves and own):
        raise ArgumentError(
            "the clip is MuJoCo's replay, which has MuJoCo's curves only: drop <clip> or use "
            "curves mujoco with solver own")
    if options.clip is None:
        return bool(mujoco_curves and own and can_draw)
    return bool(options.clip)


def _solved(params: Parameters, options: OptimalOptions) -> OptimalResult:
    """The result of the options' solver: the package's search and collocation, OpenSim
    Moco's (with the package's solution of the same problem beside it), or the tracking."""
    from mtc_mujoco.studies.optimal import found

    run = found.problem_params(params, options)
    if options.track is not None:
        from mtc_mujoco.studies.optimal.track import track_recording

        return track_recording(run, options)
    solution = found.optimal_jump(run, options, replay=options.replay)
    out = found.result(run, options, solution)
    if options.solver == "moco":
        from dataclasses import replace

        from mtc_mujoco.studies.optimal.moco import compare_moco

        out = replace(out, moco=compare_moco(run, options.moco_mesh_intervals, solution.jump,
                                             options.max_iterations))
    return out


def _write_csv(path: Path, ts: Mapping[str, Any]) -> None:
    """The nodes' columns (`CSV_COLUMNS`, those the solution has) at ten significant digits."""
    columns = [name for name in CSV_COLUMNS if name in ts]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for k in range(len(ts["time_s"])):
            writer.writerow([f"{float(ts[name][k]):.10g}" for name in columns])


__all__ = ["CLIP_NAME", "CSV_COLUMNS", "ClipWriter", "OptimalJump", "optimal_files",
           "optimize"]
