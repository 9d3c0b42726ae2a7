"""What the optimal jump shows: standing against a counter-movement, against maximal constant
excitation, and over the tendon's stiffness — optimisations run side by side on every core.

`jobs` lists the optimisations (`OptimalJob`: parameters, problem, whether to run the mesh
check); `run_jobs` solves them in spawned worker processes (`core.isolation.map_apart`),
each returning a picklable `JobResult`; `tendon_sweep_params` gives the sweep's tendons.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from typing import Any

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.isolation import map_apart
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.solve import OptimalJump, OptimalProblem, forward_run, solve

# The sweep's quadratic tendons: the calibrated k2 times these factors (stiffness at a given
# force grows as sqrt(k2): up to 5.7 times the calibrated law's); the last point is OpenSim's
# Thelen tendon (tendon_law "thelen", strain 0.049 at F_max), 5.6 times as stiff as the
# calibrated law at 2600 N.
K2_FACTORS = (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
# The sweep's mesh: the goal moves by < 0.1 % from 50 to 100 intervals (the mesh check of the
# report's main optimisations), and the sweep solves twice per tendon
SWEEP_MESH = 50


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
    from mtc_mujoco.studies.optimal import checks

    bound = checks.maximal_excitation_summary(job.params)
    try:
        jump = solve(job.params, job.problem)
        check = checks.mesh_check(job.params, job.problem, jump) if job.mesh_check else None
    except RunFailure as failure:
        return JobResult(job, None, None, bound, str(failure))
    out = JobResult(job, jump, check, bound)
    if job.replay:
        out.replays = {engine: checks.replay(job.params, jump, engine)
                       for engine in checks.replay_engines(job.params)}
    if job.problem.allow_counter_movement:
        onsets = tuple(o for o in job.problem.onsets_s() if o > 0.0)
        out.forward_counter_movements = counter_movement_runs(job.params, onsets)
    return out


def run_jobs(jobs: list[OptimalJob], workers: int | None = None) -> list[JobResult]:
    """`run_job` of every job on ``workers`` spawned processes (default every core)."""
    return map_apart(run_job, jobs, workers or os.cpu_count() or 1)


@dataclass(frozen=True)
class MocoComparison:
    """The takeoff_speed problem of ``params`` on ``mesh`` intervals, solved by OpenSim Moco
    and by the package's collocation (a study task)."""

    params: Parameters
    mesh: int


def compare_moco(task: MocoComparison) -> dict[str, Any]:
    """Both solutions' take-off speed, time, least toe reaction and peak tendon force, and
    Moco's against the package's (relative); {"failure": why} when either does not converge."""
    from mtc_mujoco.studies.optimal.moco import solve_moco

    try:
        moco = solve_moco(task.params, task.mesh)
        own = solve(task.params, OptimalProblem(goal="takeoff_speed", mesh=task.mesh)).summary
    except RunFailure as failure:
        return {"failure": str(failure)}
    keys = ("takeoff_velocity_m_per_s", "takeoff_time_s", "peak_tendon_force_N")
    out: dict[str, Any] = {"mesh_intervals": task.mesh, "moco_transcription":
                           moco["solver"]["transcription"]}
    for key in keys:
        out[f"moco_{key}"], out[f"own_{key}"] = moco[key], own[key]
        out[f"{key}_relative"] = moco[key] / own[key] - 1.0
    out["moco_least_toe_reaction_N"] = moco["min_toe_reaction_N"]
    out["own_least_toe_reaction_N"] = own["least_toe_reaction_N"]
    return out


def study_task(task: Any) -> Any:
    """One task of a study, for `map_apart`: an `OptimalJob` (`run_job`), a
    `MocoComparison` (`compare_moco`) or a sweep chain (`sweep_chain`)."""
    if isinstance(task, OptimalJob):
        return run_job(task)
    if isinstance(task, MocoComparison):
        return compare_moco(task)
    return sweep_chain(task)


def sweep_chain(chain: tuple[list[Parameters], OptimalProblem]) -> list[dict[str, Any]]:
    """Optimisations of one problem over a list of parameters, each started from the previous
    solution (continuation: the bond graph's forward runs, the first one's guesses, cannot run
    the stiffest tendons to take-off). One row per
    parameters: the label, the summary (None when IPOPT converged from no start) and the
    failure's message."""
    from mtc_mujoco.studies.optimal.solve import guess_from_jump

    params_list, problem = chain
    rows: list[dict[str, Any]] = []
    previous: OptimalJump | None = None
    for params in params_list:
        jump, failure = None, None
        guesses = (guess_from_jump(previous, problem.mesh),) if previous else None
        try:
            jump = solve(params, problem, guesses)
        except RunFailure as error:
            failure = str(error)
        previous = jump or previous
        rows.append({"tendon": tendon_label(params), "summary": jump and jump.summary,
                     "failure": None if jump else failure})
    return rows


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
