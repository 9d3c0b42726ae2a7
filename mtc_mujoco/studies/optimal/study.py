"""What the optimal jump shows: standing against a counter-movement, against maximal constant
excitation, and over the tendon's stiffness — optimisations run side by side on every core.

An optimisation is an `OptimalJob` (parameters, problem, whether to run the mesh check and the
replays); `job_tasks`, `chain_tasks` (the tendon sweep by continuation) and `moco_tasks` (OpenSim
Moco's cross-check) split the work into tasks of the main job's graph (`core.tasks`), each
start of a solve a task of its own; `run_job`, `sweep_chain` and `compare_moco` run the same
tasks in this process. `tendon_sweep_params` gives the sweep's tendons.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tasks import Task, run_here
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.solve import (
    OptimalJump,
    OptimalProblem,
    Start,
    best_start,
    forward_run,
    solve,
    solve_start,
)

# The sweep's quadratic tendons: the calibrated k2 times these factors (stiffness at a given
# force grows as sqrt(k2): up to 5.7 times the calibrated law's); the last point is OpenSim's
# Thelen tendon (tendon_law "thelen", strain 0.049 at F_max), 5.6 times as stiff as the
# calibrated law at 2600 N.
K2_FACTORS = (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
# The sweep's mesh: the goal moves by < 0.1 % from 50 to 100 intervals (the mesh check of the
# report's main optimisations), and the sweep solves twice per tendon
SWEEP_MESH = 50
# Rough durations of the tasks on one core [s], which order the main job's graph (the longest
# remaining path first; a wrong one changes the order, never a result): a start of the main
# optimisations, a link of the sweep's chains (the stiff tendons' take longest, 10-140 s),
# OpenSim Moco's solve (93-174 s)
START_COST_S = 20.0
LINK_COST_S = 40.0
MOCO_COST_S = 150.0


@dataclass(frozen=True)
class OptimalJob:
    """One optimisation of a study: its label, parameters, problem and whether to run the mesh
    check (`studies.optimal.checks.mesh_check`) after it."""

    label: str
    params: Parameters
    problem: OptimalProblem
    mesh_check: bool = False
    replay: bool = False


@dataclass
class JobResult:
    """An optimisation's outcome: the jump (None if IPOPT converged from no start, then
    ``failure`` says why), its mesh check and the maximal-excitation bound's summary."""

    job: OptimalJob
    jump: OptimalJump | None
    mesh_check: dict[str, Any] | None
    maximal_excitation: dict[str, Any]
    failure: str | None = None
    replays: dict[str, dict[str, Any]] | None = None
    forward_counter_movements: list[dict[str, Any]] | None = None


def tendon_label(params: Parameters) -> str:
    """A short name of ``params``' tendon: the law and its stiffness at 2600 N [kN/m]."""
    law = tendon_law(params)
    stiffness = float(law.stiffness(law.elongation(2600.0)))
    name = "Thelen (2003), OpenSim" if params.tendon_law == "thelen" else params.tendon_law
    return f"{name}, {stiffness / 1e3:.0f} kN/m at 2600 N"


def tendon_sweep_params(base: Parameters) -> list[Parameters]:
    """The sweep's tendons (`K2_FACTORS`, then the Thelen tendon) on ``base``."""
    k2 = base.tendon_quadratic_stiffness_N_per_m2
    laws = [replace(base, tendon_law="quadratic", tendon_quadratic_stiffness_N_per_m2=k2 * f)
            for f in K2_FACTORS]
    return [*laws, replace(base, tendon_law="thelen")]


def run_job(job: OptimalJob) -> JobResult:
    """Solve ``job`` (and its mesh check); a non-convergence is recorded, not raised."""
    return run_here(job_tasks(job, "job"))["job"]


def job_tasks(job: OptimalJob, key: str) -> list[Task]:
    """``job`` as tasks, the one keyed ``key`` giving its `JobResult`: the bound, each start
    of the solve, the best of them, the mesh check, the replays and the forward
    counter-movements (each after the solve it reads)."""
    from mtc_mujoco.studies.optimal import checks

    label = f"the optimal jump, {job.label.replace('_', '-')}"
    onsets = job.problem.onsets_s()
    starts = [Task(key=f"{key}.start{i}", call=solve_start, args=(job.params, job.problem, onset),
                   library="casadi", label=f"{label}: start, onset {onset:g} s",
                   cost_s=START_COST_S) for i, onset in enumerate(onsets)]
    best = Task(key=f"{key}.best", call=_best_or_failure, args=(job.problem,),
                needs=tuple(t.key for t in starts), here=True)
    tasks = [Task(key=f"{key}.bound", call=checks.maximal_excitation_summary, args=(job.params,),
                  label=f"{label}: maximal constant excitation"), *starts, best]
    parts = [f"{key}.bound", best.key]
    if job.mesh_check:
        tasks.append(Task(key=f"{key}.mesh", call=_mesh_check, args=(job,), needs=(best.key,),
                          library="casadi", label=f"{label}: mesh check", cost_s=START_COST_S / 2))
        parts.append(f"{key}.mesh")
    engines = checks.replay_engines(job.params) if job.replay else ()
    for engine in engines:
        tasks.append(Task(key=f"{key}.replay.{engine}", call=_replay, args=(job, engine),
                          needs=(best.key,), label=f"{label}: replay, {engine}", cost_s=5.0))
        parts.append(f"{key}.replay.{engine}")
    if job.problem.allow_counter_movement:
        tasks.append(Task(key=f"{key}.forward", call=counter_movement_runs,
                          args=(job.params, tuple(o for o in onsets if o > 0.0)),
                          label=f"{label}: forward counter-movements", cost_s=5.0))
        parts.append(f"{key}.forward")
    tasks.append(Task(key=key, call=_job_result, args=(job, engines), needs=tuple(parts),
                      here=True))
    return tasks


def _best_or_failure(problem: OptimalProblem, *starts: Start) -> tuple[OptimalJump | None,
                                                                        str | None]:
    try:
        return best_start(problem, list(starts)), None
    except RunFailure as failure:
        return None, str(failure)


def _mesh_check(job: OptimalJob, best: tuple[OptimalJump | None, str | None]
                ) -> tuple[dict[str, Any] | None, str | None]:
    from mtc_mujoco.studies.optimal import checks

    if best[0] is None:
        return None, None
    try:
        return checks.mesh_check(job.params, job.problem, best[0]), None
    except RunFailure as failure:
        return None, str(failure)


def _replay(job: OptimalJob, engine: str, best: tuple[OptimalJump | None, str | None]
            ) -> dict[str, Any] | None:
    from mtc_mujoco.studies.optimal import checks

    return None if best[0] is None else checks.replay(job.params, best[0], engine)


def _job_result(job: OptimalJob, engines: tuple[str, ...], bound: dict[str, Any],
                best: tuple[OptimalJump | None, str | None], *parts: Any) -> JobResult:
    """The `JobResult` from the tasks' results (a failed solve or mesh check: recorded)."""
    jump, failure = best
    parts_left = list(parts)
    check, check_failure = parts_left.pop(0) if job.mesh_check else (None, None)
    if jump is None or check_failure is not None:
        return JobResult(job, None, None, bound, failure or check_failure)
    out = JobResult(job, jump, check, bound)
    if job.replay:
        out.replays = dict(zip(engines, parts_left[:len(engines)], strict=True))
    if job.problem.allow_counter_movement:
        out.forward_counter_movements = parts_left[len(engines)]
    return out


@dataclass(frozen=True)
class MocoComparison:
    """The takeoff_speed problem of ``params`` on ``mesh`` intervals, solved by OpenSim Moco
    and by the package's collocation (a study task)."""

    params: Parameters
    mesh: int


def compare_moco(task: MocoComparison) -> dict[str, Any]:
    """Both solutions' take-off speed, time, least toe reaction and peak tendon force, and
    Moco's against the package's (relative); {"failure": why} when either does not converge."""
    return run_here(moco_tasks(task, "moco"))["moco"]


def moco_tasks(task: MocoComparison, key: str) -> list[Task]:
    """`compare_moco` as tasks: Moco's solve (opensim, in a worker that has run nothing
    else: `moco.check_activation_dynamics`), the package's (casadi), the comparison (``key``)."""
    return [Task(key=f"{key}.moco", call=_moco_solve, args=(task.params, task.mesh),
                 library="opensim", label="OpenSim Moco", cost_s=MOCO_COST_S, fresh=True),
            Task(key=f"{key}.own", call=_own_takeoff_speed, args=(task.params, task.mesh),
                 library="casadi", label="the optimal jump: Moco's problem", cost_s=10.0),
            Task(key=key, call=_moco_comparison, args=(task.mesh,),
                 needs=(f"{key}.moco", f"{key}.own"), here=True)]


def _moco_solve(params: Parameters, mesh: int) -> dict[str, Any] | str:
    from mtc_mujoco.studies.optimal.moco import solve_moco

    try:
        return solve_moco(params, mesh)
    except RunFailure as failure:
        return str(failure)


def _own_takeoff_speed(params: Parameters, mesh: int) -> dict[str, Any] | str:
    try:
        return solve(params, OptimalProblem(goal="takeoff_speed", mesh=mesh)).summary
    except RunFailure as failure:
        return str(failure)


def _moco_comparison(mesh: int, moco: dict[str, Any] | str, own: dict[str, Any] | str
                     ) -> dict[str, Any]:
    for failed in (moco, own):
        if isinstance(failed, str):
            return {"failure": failed}
    assert isinstance(moco, dict) and isinstance(own, dict)
    keys = ("takeoff_velocity_m_per_s", "takeoff_time_s", "peak_tendon_force_N")
    out: dict[str, Any] = {"mesh_intervals": mesh, "moco_transcription":
                           moco["solver"]["transcription"]}
    for key in keys:
        out[f"moco_{key}"], out[f"own_{key}"] = moco[key], own[key]
        out[f"{key}_relative"] = moco[key] / own[key] - 1.0
    out["moco_least_toe_reaction_N"] = moco["min_toe_reaction_N"]
    out["own_least_toe_reaction_N"] = own["least_toe_reaction_N"]
    return out


def sweep_chain(chain: tuple[list[Parameters], OptimalProblem]) -> list[dict[str, Any]]:
    """Optimisations of one problem over a list of parameters, each started from the previous
    solution (continuation: the bond graph's forward runs, the first one's guesses, cannot run
    the stiffest tendons to take-off). One row per
    parameters: the label, the summary (None when IPOPT converged from no start) and the
    failure's message."""
    return run_here(chain_tasks(chain, "chain"))["chain"]


def chain_tasks(chain: tuple[list[Parameters], OptimalProblem], key: str,
                label: str = "the tendon sweep") -> list[Task]:
    """`sweep_chain` as tasks, one solve each after the one before; ``key`` gives the rows."""
    params_list, problem = chain
    links = []
    for i, params in enumerate(params_list):
        links.append(Task(key=f"{key}.{i}", call=sweep_link, args=(params, problem),
                          needs=(f"{key}.{i - 1}",) if i else (), library="casadi",
                          label=f"{label}: {tendon_label(params)}", cost_s=LINK_COST_S))
    return [*links, Task(key=key, call=_rows, needs=tuple(t.key for t in links), here=True)]


def sweep_link(params: Parameters, problem: OptimalProblem,
               before: dict[str, Any] | None = None) -> dict[str, Any]:
    """One optimisation of a chain, started from ``before``'s last converged solution (the
    forward runs for the first): its row and the solution the next link starts from."""
    from mtc_mujoco.studies.optimal.solve import guess_from_jump

    previous = before["previous"] if before else None
    jump, failure = None, None
    guesses = (guess_from_jump(previous, problem.mesh),) if previous else None
    try:
        jump = solve(params, problem, guesses)
    except RunFailure as error:
        failure = str(error)
    row = {"tendon": tendon_label(params), "summary": jump and jump.summary,
           "failure": None if jump else failure}
    return {"row": row, "previous": jump or previous}


def _rows(*links: dict[str, Any]) -> list[dict[str, Any]]:
    return [link["row"] for link in links]


def maximal_rise_mujoco_m(params: Parameters) -> float:
    """MuJoCo's rise under maximal constant excitation [m] (it runs every tendon of the sweep
    to take-off; the bond graph's massless junction cannot follow the stiffest)."""
    from mtc_mujoco.engines.simulate import simulate

    run = simulate("free", "mujoco", params=replace(params, hill_activation="maximal"))
    return float(run.summary["body_rise_peak_m"])


def counter_movement_runs(params: Parameters, onsets_s: tuple[float, ...]
                          ) -> list[dict[str, Any]]:
    """Forward runs (bond graph) with the excitation held at a_min until each onset: the rise
    and take-off of each, the hand-made counter-movements the optimum must beat."""
    rows = []
    for onset in onsets_s:
        ts, summary = forward_run(params, onset)
        rows.append({"onset_s": onset, "body_rise_peak_m": summary["body_rise_peak_m"],
                     "takeoff_time_s": summary.get("takeoff_time_s"),
                     "takeoff_reason": summary.get("takeoff_reason"),
                     "lowest_foot_angle_rad": float(ts["foot_angle_rad"].min())})
    return rows


def bench_lines(mesh: int = 100) -> list[str]:
    """The optimal jump's speed on this machine: one solve of ``mesh`` intervals from the
    maximal-effort start (the guess's forward run made first, outside the timing), for both
    curve sets; or why not (casadi missing)."""
    import importlib.util
    import time

    if importlib.util.find_spec("casadi") is None:
        return ["(g) optimal jump: skipped, casadi is not installed (the extra 'optimal')"]
    lines = [f"(g) optimal jump, {mesh} intervals, one start (IPOPT's own time; wall with the "
             "transcription)"]
    for curves in ("mujoco", "degroote2016"):
        params = Parameters(muscle_model="hill", hill_curves=curves)
        forward_run(params, 0.0)
        clock = time.perf_counter()
        jump = solve(params, OptimalProblem(mesh=mesh))
        wall = time.perf_counter() - clock
        lines.append(f"    {curves:>13}: {jump.solver['iterations']} iterations, IPOPT "
                     f"{jump.solver['wall_time_s']:.2f} s, wall {wall:.2f} s")
    return lines
