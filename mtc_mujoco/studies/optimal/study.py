"""What the optimal jump shows: the three problems from quiet standing against their searches'
baselines, OpenSim Moco's cross-check, and the sweep over the tendon's stiffness per problem,
every optimum found by its own global search; the optimisations run side by side on every core.

`OptimalJob` is one optimisation (parameters, options, whether to run the mesh check and the
replays); `job_task` and `moco_task` make a job and the Moco comparison tasks of the main job's
graph (`core.tasks`), each returning a picklable result (`JobResult`, `MocoComparison`, or the
failure's message); `run_jobs` runs such tasks on spawned workers; `tendon_sweep_params` gives
the sweep's tendons.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mtc_mujoco.core.errors import MtcError, RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tasks import Task, run_tasks
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.found import Found, optimal_jump, problem_params
from mtc_mujoco.studies.optimal.options import K2_FACTORS, OptimalOptions

# The force at which the sweep states a tendon's stiffness [N]: the paper's peak tendon force
STIFFNESS_AT_N = 2600.0
# Rough durations of the tasks on one core [s], which order the main job's graph (the longest
# remaining path first; a wrong one changes the order, never a result): an optimisation with
# its search (measured 10-140 s, the stiff tendons' longest; the main ones with the mesh check
# and the replays about twice that), OpenSim Moco's comparison (about 40 s: Moco on 20
# intervals, 23 s, and the package's solve of the same problem)
JOB_COST_S = 40.0
MOCO_COST_S = 40.0


@dataclass(frozen=True, kw_only=True)
class OptimalJob:
    """One optimisation of a study: its label, parameters (before quiet standing), options,
    whether to run the mesh check and the replays, and whether the best start is solved with
    both take-off conditions (`solve.conditions`; else each start with its own only)."""

    label: str
    params: Parameters
    options: OptimalOptions
    mesh_check: bool = False
    replay: bool = False
    both_conditions: bool = True


@dataclass(frozen=True, kw_only=True)
class JobResult:
    """An optimisation's outcome: the job, what it found (None when it failed, then
    ``failure`` says why), and the tendon's stiffness at `STIFFNESS_AT_N` [kN/m]."""

    job: OptimalJob
    found: Found | None
    failure: str | None = None
    stiffness_kN_per_m: float = field(default=float("nan"))


@dataclass(frozen=True, kw_only=True)
class MocoTask:
    """The Moco comparison of a study: the parameters (De Groote's curves) and the mesh."""

    params: Parameters
    mesh: int


def stiffness_kN_per_m(params: Parameters) -> float:
    """The tendon's stiffness at `STIFFNESS_AT_N` [kN/m]."""
    law = tendon_law(params)
    return float(law.stiffness(law.elongation(STIFFNESS_AT_N))) / 1e3


def tendon_label(params: Parameters) -> str:
    """A short name of ``params``' tendon: the law and its stiffness at 2600 N [kN/m]."""
    name = "Thelen (2003), OpenSim" if params.tendon_law == "thelen" else params.tendon_law
    return f"{name}, {stiffness_kN_per_m(params):.0f} kN/m at 2600 N"


def tendon_sweep_params(base: Parameters) -> list[Parameters]:
    """The sweep's tendons (`options.K2_FACTORS`, then the Thelen tendon) on ``base``."""
    k2 = base.tendon_quadratic_stiffness_N_per_m2
    laws = [base.replace(tendon_law="quadratic", tendon_quadratic_stiffness_N_per_m2=k2 * f)
            for f in K2_FACTORS]
    return [*laws, base.replace(tendon_law="thelen")]


def run_job(job: OptimalJob) -> JobResult:
    """``job``'s search, solves and checks; a failure is recorded, not raised."""
    params = problem_params(job.params, job.options)
    stiffness = stiffness_kN_per_m(params)
    try:
        found = optimal_jump(params, job.options, replay=job.replay, mesh_check=job.mesh_check,
                             both_conditions=job.both_conditions)
    except MtcError as failure:
        return JobResult(job=job, found=None, failure=str(failure),
                         stiffness_kN_per_m=stiffness)
    return JobResult(job=job, found=found, stiffness_kN_per_m=stiffness)


def run_moco(task: MocoTask) -> Any:
    """The Moco comparison (`moco.compare_moco`) at quiet standing, Moco on the task's mesh
    and the package on its own default, or the failure's message."""
    from mtc_mujoco.studies.optimal.moco import compare_moco

    options = OptimalOptions(goal="takeoff_speed", problem="squat", hill_curves="degroote2016")
    try:
        return compare_moco(problem_params(task.params, options), task.mesh,
                            own_mesh=options.mesh_intervals)
    except RunFailure as failure:
        return str(failure)


def job_task(job: OptimalJob, key: str) -> Task:
    """``job`` (`run_job`) as a task of the main job's graph, keyed ``key``."""
    cost = JOB_COST_S * (2.0 if job.mesh_check or job.replay else 1.0)
    return Task(key=key, call=run_job, args=(job,), library="casadi",
                label=f"the optimal jump, {job.label.replace('|', ', ')}", cost_s=cost)


def moco_task(task: MocoTask, key: str) -> Task:
    """The Moco comparison (`run_moco`) as a task: OpenSim in a worker that has run nothing
    else (`moco_model.check_activation_dynamics`); the package's solve of the same problem runs
    apart from it (`core.isolation`)."""
    return Task(key=key, call=run_moco, args=(task,), library="opensim", label="OpenSim Moco",
                cost_s=MOCO_COST_S, fresh=True)


def run_jobs(items: list[OptimalJob | MocoTask], workers: int | None = None) -> list[Any]:
    """Every job and Moco comparison of ``items`` on ``workers`` spawned processes (default
    every core; `core.tasks.run_tasks`), their results in the items' order."""
    tasks = [job_task(item, f"item{i}") if isinstance(item, OptimalJob)
             else moco_task(item, f"item{i}") for i, item in enumerate(items)]
    results = run_tasks(tasks, workers, desc="optimal")
    return [results[f"item{i}"] for i in range(len(items))]


def bench_lines(quick: bool = False) -> list[str]:
    """The optimal jump's speed here: each problem's global search and IPOPT solves (no mesh
    check, no replays but the search's own), for both curve sets (``quick``: the
    counter-movement on MuJoCo's curves), and the search's engines side by side; or why not
    (no casadi)."""
    import importlib.util
    import time

    if importlib.util.find_spec("casadi") is None:
        return ["(g) optimal jump: skipped, casadi is not installed (the extra 'optimal')"]
    options = OptimalOptions()
    cases = ([("mujoco", "counter-movement")] if quick else
             [(c, p) for c in ("mujoco", "degroote2016")
              for p in ("squat", "counter-movement", "any-path")])
    lines = [f"(g) optimal jump from quiet standing: the search ({options.search_runs} forward "
             f"runs on the model) and IPOPT from its best {options.starts} starts, "
             f"{options.mesh_intervals} intervals (wall time; the search's share)"]
    for curves, problem in cases:
        job = options.replace(hill_curves=curves, problem=problem)
        clock = time.perf_counter()
        found = optimal_jump(problem_params(Parameters(), job), job, replay=False,
                             mesh_check=False)
        wall = time.perf_counter() - clock
        c = found.certificate
        lines.append(f"    {curves:>13}, {problem:>16}: rise {found.jump.goal_value * 1e3:.2f} "
                     f"mm (search {c.best_search_value * 1e3:.2f} mm), {c.starts_converged}/"
                     f"{c.starts_tried} starts converged, {wall:.1f} s (search "
                     f"{c.search_wall_time_s:.1f} s)")
    return [*lines, *_search_engine_lines(128 if quick else 512)]


def _search_engine_lines(runs: int) -> list[str]:
    """The search's engines on the same ``runs`` schedules (MuJoCo's curves, counter-movement):
    the time per run of each and their ratio, and their best rises."""
    import time

    from mtc_mujoco.studies.optimal.search import run_search

    values = {}
    for engine in ("model", "mujoco"):
        job = OptimalOptions(search_engine=engine, search_runs=runs)
        clock = time.perf_counter()
        found = run_search(problem_params(Parameters(), job), job)
        values[engine] = (time.perf_counter() - clock, found.best_value() or float("nan"))
    (model_s, model_best), (mujoco_s, mujoco_best) = values["model"], values["mujoco"]
    return [f"    search engines, {runs} runs: model {model_s / runs * 1e3:.1f} ms a run "
            f"(best {model_best * 1e3:.2f} mm), MuJoCo's batch {mujoco_s / runs * 1e3:.1f} ms "
            f"a run (best {mujoco_best * 1e3:.2f} mm): MuJoCo {mujoco_s / model_s:.1f} x the "
            "model's time"]
