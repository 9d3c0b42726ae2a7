"""The optimal jump found, not only converged: the global search, IPOPT from its best distinct
runs, the mesh check, the replays, and the certificate that holds the optimum against the
search (`Certificate`).

The optimum is the best converged IPOPT solution over every start; it must reach the search's
best forward run: its replay on the search's engine may fall below that run by at most
`options.SEARCH_MARGIN` (relative), else `optimal_jump` says so and raises RunFailure rather
than report a start it could have reached as an optimum.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal import checks, search
from mtc_mujoco.studies.optimal.options import SAME_OPTIMUM, SEARCH_MARGIN, OptimalOptions
from mtc_mujoco.studies.optimal.problem import describe, standing_params
from mtc_mujoco.studies.optimal.results import (
    Certificate,
    MeshCheck,
    OptimalJump,
    OptimalResult,
    Replay,
)
from mtc_mujoco.studies.optimal.solve import Solution, solve

LOG = logging.getLogger("mtc_mujoco.optimal")
# How long the quickest take-off's run may last [s] (`check_contact_bound`)
QUICKEST_WINDOW_S = 1.0


@dataclass(frozen=True, kw_only=True)
class Found:
    """An optimum with what certifies it (`optimal_jump`)."""

    jump: OptimalJump
    certificate: Certificate


def problem_params(params: Parameters, options: OptimalOptions) -> Parameters:
    """The parameters a problem runs with: quiet standing with the options' curves."""
    return standing_params(params.replace(muscle_model="hill", hill_curves=options.hill_curves))


def resolve_goal(params: Parameters, options: OptimalOptions) -> OptimalOptions:
    """``options`` with the effort goal's flight resolved (default: half the maximal-effort
    forward run's, u = 1 from quiet standing, on the collocation's equations)."""
    if options.goal != "effort" or options.target_jump_height_m is not None:
        return options
    import numpy as np

    from mtc_mujoco.studies.optimal import forward
    from mtc_mujoco.studies.optimal.model import JumpModel
    from mtc_mujoco.studies.optimal.schedules import constant_schedules

    every = constant_schedules(params.hill_minimum_activation)
    maximal = forward.run_batch(JumpModel(params), every.take(np.array([len(every) - 1])),
                                options.max_contact_s)
    v = float(maximal.takeoff_velocity_m_per_s[0])
    return options.replace(target_jump_height_m=0.25 * v * v / params.gravity_m_per_s2)


def check_contact_bound(params: Parameters, options: OptimalOptions) -> None:
    """Refuse a contact bound shorter than the quickest take-off, u = 1 from the start (one
    forward run of up to `QUICKEST_WINDOW_S`, before the search; a body it does not lift is
    left to the search)."""
    import numpy as np

    from mtc_mujoco.studies.optimal import forward
    from mtc_mujoco.studies.optimal.model import JumpModel
    from mtc_mujoco.studies.optimal.schedules import constant_schedules

    every = constant_schedules(params.hill_minimum_activation)
    window = max(QUICKEST_WINDOW_S, options.max_contact_s)
    maximal = forward.run_batch(JumpModel(params), every.take(np.array([len(every) - 1])),
                                window)
    quickest = float(maximal.takeoff_time_s[0])
    if np.isfinite(quickest) and quickest > options.max_contact_s:
        raise ArgumentError(
            f"no excitation takes off within <max_contact_s> {options.max_contact_s:g} s: the "
            f"quickest, u = 1 from quiet standing, takes {quickest:.3f} s; give a longer "
            "<max_contact_s>")


def optimal_jump(params: Parameters, options: OptimalOptions, replay: bool = True,
                 mesh_check: bool = True, both_conditions: bool = True) -> Found:
    """Search, solve, check and certify the problem of ``params`` (the parameters of
    `problem_params`); ``both_conditions`` False solves each start with its own take-off
    condition only (`solve.conditions`). Raises ArgumentError for a contact bound no run takes
    off within, RunFailure when IPOPT converges from no start or its optimum falls below the
    search."""
    options = resolve_goal(params, options)
    check_contact_bound(params, options)
    found = search.run_search(params, options)
    indices = search.distinct_best(found, options.starts)
    if not indices:
        raise ArgumentError(
            f"no forward run of the search keeps the {options.problem} rule and takes off "
            f"within <max_contact_s> {options.max_contact_s:g} s; give a longer "
            "<max_contact_s> or another <problem>")
    starts = tuple(search.guesses(params, options, found, indices))
    solution = solve(params, options, starts, both=both_conditions)
    jump = solution.jump
    check = checks.mesh_check(params, options, jump) if mesh_check else None
    engines = checks.replay_engines(params, found.engine) if replay else (found.engine,)
    replays = []
    for engine in engines:
        LOG.info("[optimal] replay on %s ...", engine)
        replays.append(checks.replay(params, options, jump, engine))
    certificate = _certificate(found, solution, check, tuple(replays), options)
    _hold_against_search(certificate, jump, options)
    if options.goal == "takeoff_speed" and jump.least_toe_reaction_N < 0.0:
        LOG.warning("[optimal] the toe's reaction falls to %.1f N: the foot would leave the "
                    "plate before its limit (the goal takeoff_speed does not hold the toe's "
                    "load; the goals rise and flight do)", jump.least_toe_reaction_N)
    return Found(jump=jump, certificate=certificate)


def _certificate(found: search.Search, solution: Solution, check: MeshCheck | None,
                 replays: tuple[Replay, ...], options: OptimalOptions) -> Certificate:
    """The certificate of ``solution`` (`Certificate`)."""
    best = found.best()
    assert best is not None
    best_value = float(found.values[best])
    own = next(r for r in replays if r.replay_engine == found.engine)
    against = (None if own.goal_value is None or options.goal == "effort"
               else own.goal_value / best_value - 1.0)
    goal = solution.jump.goal_value
    at_best = sum(1 for s in solution.starts if s.converged and s.goal_value is not None
                  and abs(s.goal_value - goal) <= SAME_OPTIMUM * abs(goal))
    return Certificate(
        search_engine=found.engine, search_runs=len(found.schedules),
        search_feasible_runs=int(found.feasible.sum()), best_search_value=best_value,
        best_search_start=found.label(best),
        best_counter_movement_family_value=found.best_value("counter-movement"),
        best_constant_excitation_value=found.best_value("constant"),
        starts_tried=len(solution.starts),
        starts_converged=sum(s.converged for s in solution.starts), starts_at_best=at_best,
        start_outcomes=solution.starts, mesh_check=check, replays=replays,
        replay_against_search_relative=against, search_wall_time_s=found.wall_time_s,
        solve_wall_time_s=solution.wall_time_s)


def _hold_against_search(certificate: Certificate, jump: OptimalJump,
                         options: OptimalOptions) -> None:
    """RunFailure when the optimum, or its replay on the search's engine, falls below the
    search's best by more than `SEARCH_MARGIN` (the module docstring)."""
    best = certificate.best_search_value
    if options.goal == "effort":  # the search's values are the negative efforts
        if jump.goal_value > -best * (1.0 + SEARCH_MARGIN):
            raise RunFailure(
                f"no converged solution beats the search: its effort {jump.goal_value:.6g} s "
                f"is above the best forward run's {-best:.6g} s; nothing written")
        return
    against = certificate.replay_against_search_relative
    low = jump.goal_value < best * (1.0 - SEARCH_MARGIN)
    if low or (against is not None and against < -SEARCH_MARGIN):
        raise RunFailure(
            f"no converged solution beats the search: the best of "
            f"{certificate.starts_converged} converged starts reaches {jump.goal_value:.6g}"
            + (f" (its replay on {certificate.search_engine} {against * 100:+.3f} %)"
               if against is not None else "")
            + f" where the search's best forward run ({certificate.best_search_start}) "
            f"reaches {best:.6g}; nothing written")


def result(params: Parameters, options: OptimalOptions, found: Found) -> OptimalResult:
    """What optimal.json holds (`OptimalResult`)."""
    return OptimalResult(statement=describe(options), jump=found.jump,
                         certificate=found.certificate, options=_options_json(options),
                         parameters=params.as_dict())


def _options_json(options: OptimalOptions) -> dict[str, object]:
    return {name: (str(value) if name == "track" and value is not None else value)
            for name, value in options.as_dict().items()}
