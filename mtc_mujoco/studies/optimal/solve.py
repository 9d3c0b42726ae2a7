"""The optimal jump: the excitation u(t) that maximises the free jump with the Hill muscle, by
direct collocation with CasADi and IPOPT.

Problem (the equations: `studies.optimal.model`): states theta, omega (plate), l_f (fibre
length), a (activation); control u in [a_min, 1]; the fibre velocity v_f an algebraic variable
at every node, held by the implicit Hill law cos(alpha) F_max (a FL FV(v_f) + FP) = T; the
activation dynamics `core.activation.activation_rate_of`, the function the forward engines use,
with MuJoCo's smoothed switch between its time constants (`ACTIVATION_SWITCH_WIDTH`). Start: the
package's isometric start from rest (`core.geometry.free_start`, activation at the holding
level a0). Path: the toe's reaction R >= 0 and theta <= the plantar-flexion limit; theta >= its
start, or >= -pi/4 with a counter-movement allowed. End: take-off at a free final time t_f, at
or before the limit: the body's peak h + v^2/(2 g) grows at v R / (m g) in contact, never falls
while the toe is loaded and moving up, so the optimum keeps contact to the limit, or to where
the load reaches zero when a stiff tendon cannot carry the plate that far (the summary's
takeoff_reason). IPOPT solves with theta(t_f) = limit first and, where that fails, with the
take-off free up to it; goal takeoff_speed ends at the limit.

Goals (`GOALS`):
  jump_height    maximal rise of the body: its rise in contact h(t_f) - h(0) plus the flight
                 v(t_f)^2 / (2 g) (the forward runs' body_rise_peak_m);
  takeoff_speed  maximal body speed v(t_f) at the limit, without the toe-reaction constraint
                 (its least value is reported afterwards): the problem OpenSim Moco can state
                 too (`studies.optimal.moco`);
  effort         minimal effort, the integral of u^2 dt, for a flight v(t_f)^2 / (2 g) of at
                 least `target_jump_height_m` (default: half the maximal-effort forward run's).

Transcription: trapezoidal collocation on a uniform mesh (`studies.optimal.transcription`).
Start guesses: forward runs of the bond graph (`forward_run`): maximal excitation from t = 0 and,
with a counter-movement allowed, also the excitation held at a_min until an onset
(`COUNTER_MOVEMENT_ONSETS_S`), then maximal; the problem is not convex, so every start is solved
and the best converged solution kept (all are listed in the solver's statistics).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import MissingDependency, RunFailure
from mtc_mujoco.core.isolation import run_apart
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.problem import (
    ACTIVATION_SWITCH_WIDTH,
    CONVERGED,
    COUNTER_MOVEMENT_ONSETS_S,
    GOALS,
    GUESS_RUN_S,
    IPOPT_MAX_ITERATIONS,
    IPOPT_TOLERANCE,
    MAX_MESH,
    MIN_MESH,
    Guess,
    OptimalJump,
    OptimalProblem,
    forward_run,
    maximal_effort_run,
)

__all__ = ["ACTIVATION_SWITCH_WIDTH", "CONVERGED", "COUNTER_MOVEMENT_ONSETS_S", "GOALS",
           "GUESS_RUN_S", "IPOPT_MAX_ITERATIONS", "IPOPT_TOLERANCE", "MAX_MESH", "MIN_MESH",
           "Guess", "OptimalJump", "OptimalProblem", "casadi_module", "forward_run",
           "guess_from_jump", "guess_from_run", "maximal_effort_run", "solve", "best_start",
           "solve_start"]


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


def guess_from_run(params: Parameters, mesh: int, onset_s: float) -> Guess:
    """`forward_run` of ``onset_s`` resampled on ``mesh`` intervals up to its take-off."""
    ts, summary = forward_run(params, onset_s)
    t_f = float(summary.get("takeoff_time_s") or ts["time_s"][-1])
    tau = np.linspace(0.0, t_f, mesh + 1)
    pick = {"theta": "foot_angle_rad", "fibre": "fibre_length_m", "a": "activation",
            "v_f": "fibre_velocity_m_per_s", "omega": "body_velocity_m_per_s"}
    nodes = {key: np.interp(tau, ts["time_s"], ts[col]) for key, col in pick.items()}
    nodes["omega"] = nodes["omega"] / (params.toe_to_ankle_m * np.cos(nodes["theta"]))
    nodes["u"] = np.where(tau < onset_s, params.hill_minimum_activation, 1.0)
    return Guess(t_f, nodes, f"forward run, onset {onset_s:g} s")


def guess_from_jump(jump: OptimalJump, mesh: int) -> Guess:
    """A converged solution resampled on ``mesh`` intervals (the mesh check's start)."""
    ts = jump.timeseries
    t_f = float(ts["time_s"][-1])
    tau = np.linspace(0.0, t_f, mesh + 1)
    pick = {"theta": "foot_angle_rad", "omega": "foot_rate_rad_per_s", "fibre": "fibre_length_m",
            "a": "activation", "v_f": "fibre_velocity_m_per_s", "u": "excitation"}
    nodes = {key: np.interp(tau, ts["time_s"], ts[col]) for key, col in pick.items()}
    return Guess(t_f, nodes, f"the {len(ts['time_s']) - 1}-interval solution")


def solve(params: Parameters, problem: OptimalProblem | None = None,
          guesses: tuple[Guess, ...] | None = None) -> OptimalJump:
    """Solve the optimal jump of ``params`` (module docstring): every start guess (default the
    forward runs of `OptimalProblem.onsets_s`), the best converged solution kept. Runs in a
    fresh process when opensim is loaded in this one (`core.isolation`).

    Returns an `OptimalJump`; raises ArgumentError for a bad problem and RunFailure when IPOPT
    converges from no start (the message says how far it got)."""
    problem = problem or OptimalProblem()
    problem.check(params)
    return run_apart("casadi", _solve_here, params, problem, guesses)


def _solve_here(params: Parameters, problem: OptimalProblem,
                guesses: tuple[Guess, ...] | None) -> OptimalJump:
    """`solve` in this process."""
    if guesses is None:
        guesses = tuple(guess_from_run(params, problem.mesh, onset)
                        for onset in problem.onsets_s())
    return best_start(problem, [_start_here(params, problem, guess) for guess in guesses])


def solve_start(params: Parameters, problem: OptimalProblem, onset_s: float) -> Start:
    """One start of `solve`: the forward run of ``onset_s`` [s] as the guess (a task of its
    own in the main job; `best_start` picks among them). Runs apart from opensim."""
    problem.check(params)
    return run_apart("casadi", _start_from_onset, params, problem, onset_s)


def _start_from_onset(params: Parameters, problem: OptimalProblem, onset_s: float) -> Start:
    return _start_here(params, problem, guess_from_run(params, problem.mesh, onset_s))


Start = tuple[OptimalJump | None, dict[str, Any], str | None]  # jump, statistics, failure


def _start_here(params: Parameters, problem: OptimalProblem, guess: Guess) -> Start:
    """IPOPT from ``guess``: (the jump or None, the start's statistics, the failure or None)."""
    from mtc_mujoco.studies.optimal.transcription import solve_from

    clock = time.perf_counter()
    try:
        jump = solve_from(casadi_module(), params, problem, guess)
    except RunFailure as failure:
        return None, {"start": guess.label, "converged": False,
                      "wall_time_s": time.perf_counter() - clock}, str(failure)
    return jump, {"start": guess.label, "converged": True,
                  "goal_value": jump.summary["goal_value"],
                  "iterations": jump.solver["iterations"],
                  "wall_time_s": time.perf_counter() - clock}, None


def best_start(problem: OptimalProblem, starts: list[Start]) -> OptimalJump:
    """The best converged jump of ``starts`` (in their order: the first of equals), with every
    start's statistics; RunFailure when none converged."""
    best: OptimalJump | None = None
    for jump, _, _ in starts:
        if jump is not None and (best is None or _better(problem.goal, jump, best)):
            best = jump
    if best is None:
        failures = [failure for _, _, failure in starts if failure is not None]
        raise RunFailure(failures[0] if len(failures) == 1 else
                         f"from none of {len(failures)} starts: {failures[0]}")
    best.solver["starts"] = [stats for _, stats, _ in starts]
    best.solver["total_wall_time_s"] = sum(s.get("wall_time_s", 0.0)
                                           for _, s, _ in starts)
    return best


def _better(goal: str, jump: OptimalJump, best: OptimalJump) -> bool:
    """Whether ``jump``'s goal is better than ``best``'s (effort: lower; else higher)."""
    if goal == "effort":
        return jump.summary["goal_value"] < best.summary["goal_value"]
    return jump.summary["goal_value"] > best.summary["goal_value"]
