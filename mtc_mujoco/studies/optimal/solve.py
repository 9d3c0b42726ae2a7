"""The optimal jump: the excitation u(t) that maximises the free jump with the Hill muscle, by a
global search of forward runs and direct collocation with CasADi and IPOPT from its best.

Problem (the equations: `studies.optimal.model`; the problems and goals:
`studies.optimal.options`): states theta, omega (plate), l_f (fibre length), a (activation);
control u in [a_min, 1]; the fibre velocity v_f an algebraic variable at every node, held by
the implicit Hill law cos(alpha) F_max (a FL FV(v_f) + FP) = T; the activation dynamics
`core.activation.activation_rate_of` with MuJoCo's smoothed switch between its time constants
(`options.ACTIVATION_SWITCH_WIDTH`). Start: quiet standing (`problem.standing_params`). Path: the
toe's reaction R >= 0, the plate in [-pi/4, limit], the problem's rule on the body's speed.
End: take-off at a free time t_f within the contact bound, where the plate reaches its
plantar-flexion limit or where the toe's reaction reaches zero: both are solved from the best
start, each other start with its own forward run's (`transcription.TAKEOFF_CONDITIONS`).

Starts: the global search's best distinct forward runs (`studies.optimal.search`). The problem
is not convex, so every start is solved and the best converged solution kept; the certificate
(`studies.optimal.study.optimal_jump`) holds it against the search's best.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any

from mtc_mujoco.core.errors import MissingDependency, RunFailure
from mtc_mujoco.core.isolation import run_apart
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.model import JumpModel
from mtc_mujoco.studies.optimal.options import OptimalOptions
from mtc_mujoco.studies.optimal.results import Guess, OptimalJump, StartOutcome
from mtc_mujoco.studies.optimal.transcription import TAKEOFF_CONDITIONS

LOG = logging.getLogger("mtc_mujoco.optimal")


@dataclass(frozen=True, kw_only=True)
class Solution:
    """The best converged jump over every start, each start's outcome, the wall time [s]."""

    jump: OptimalJump
    starts: tuple[StartOutcome, ...]
    wall_time_s: float


def casadi_module() -> Any:
    """The casadi package (MissingDependency, one line, when it is not installed)."""
    try:
        import casadi
    except ModuleNotFoundError:
        raise MissingDependency(
            "the optimal jump needs casadi; install the optional extra: pip install "
            "'mtc_mujoco[optimal]'"
        ) from None
    return casadi


def conditions(options: OptimalOptions, guess: Guess, best: bool = True) -> tuple[str, ...]:
    """The take-off conditions to solve from ``guess``: the start's own (how its forward run
    took off), and, from the best start (``best``), the other too; the limit only for
    takeoff_speed, none (a fixed window) for tracking. (From the other starts the second
    condition reached the same optimum as from the best, measured: 0.165467 m from each of a
    counter-movement's four starts.)"""
    if options.goal == "takeoff_speed":
        return ("plantarflexion_limit",)
    if options.goal == "track":
        return ("fixed",)
    own = guess.takeoff_reason if guess.takeoff_reason in TAKEOFF_CONDITIONS else None
    ordered = tuple(sorted(TAKEOFF_CONDITIONS, key=lambda c: c != own))
    return ordered if best or own is None else ordered[:1]


def solve(params: Parameters, options: OptimalOptions, guesses: tuple[Guess, ...],
          track: Any = None, both: bool = True) -> Solution:
    """Solve the problem of ``params`` from every guess with its take-off conditions (module
    docstring; ``both`` False: each start's own only, as the mesh check's) and keep the best
    converged; in a fresh process when opensim is loaded in this one (`core.isolation`).
    RunFailure when IPOPT converges from no start."""
    return run_apart("casadi", _solve_here, params, options, guesses, track, both)


def _solve_here(params: Parameters, options: OptimalOptions, guesses: tuple[Guess, ...],
                track: Any, both: bool) -> Solution:
    """`solve` in this process."""
    from mtc_mujoco.studies.optimal.transcription import NodeFunction, solve_from

    ca = casadi_module()
    model = JumpModel(params)
    node = NodeFunction(ca, model)
    clock = time.perf_counter()
    best: OptimalJump | None = None
    outcomes, failures = [], []
    for n, guess in enumerate(guesses, 1):
        start_clock, mine = time.perf_counter(), None
        for condition in conditions(options, guess, best=both and n == 1):
            LOG.info("[optimal] solve %d of %d (%s, take-off %s) ...", n, len(guesses),
                     guess.label, condition)
            try:
                jump = solve_from(ca, model, options, guess, condition, node, track)
            except RunFailure as failure:
                failures.append(str(failure))
                continue
            LOG.info("[optimal]   converged: goal %.6g in %d iterations", jump.goal_value,
                     jump.solver_stats.iterations)
            if mine is None or better(options.goal, jump, mine):
                mine = jump
        outcomes.append(StartOutcome(
            start=guess.label, search_value=guess.search_value, converged=mine is not None,
            goal_value=None if mine is None else mine.goal_value,
            iterations=None if mine is None else mine.solver_stats.iterations,
            wall_time_s=time.perf_counter() - start_clock))
        if mine is not None and (best is None or better(options.goal, mine, best)):
            best = mine
    if best is None:
        raise RunFailure(failures[0] if len(failures) == 1 else
                         f"from none of {len(guesses)} starts: {failures[0]}")
    return Solution(jump=best, starts=tuple(outcomes), wall_time_s=time.perf_counter() - clock)


def better(goal: str, jump: OptimalJump, best: OptimalJump) -> bool:
    """Whether ``jump``'s goal is better than ``best``'s (effort, track: lower; else higher)."""
    if goal in ("effort", "track"):
        return jump.goal_value < best.goal_value
    return jump.goal_value > best.goal_value
