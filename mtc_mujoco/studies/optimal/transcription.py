"""The optimal jump's transcription: trapezoidal collocation of `studies.optimal.solve`'s problem in
CasADi's Opti stack, solved by IPOPT from one start guess, and the solution's numbers.

Uniform mesh of N intervals, nodes k = 0..N at t_k = k t_f / N; the defects
x_{k+1} - x_k - h (f_k + f_{k+1}) / 2 = 0 for the four states; the Hill residual and the toe
reaction at every node. Every variable is normalised (angles in rad, rate by 10 rad/s, lengths
by l_opt, velocities by v_max, the residual by F_max, the reaction by W).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from mtc_mujoco.core.activation import activation_rate_of
from mtc_mujoco.core.degroote_curves import DEGROOTE_FIBRE_DOMAIN
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.geometry import free_start
from mtc_mujoco.core.interrupts import interrupts_kept
from mtc_mujoco.core.muscle_law import HillMuscle
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel, casadi_math
from mtc_mujoco.studies.optimal.problem import (
    ACTIVATION_SWITCH_WIDTH,
    CONVERGED,
    IPOPT_TOLERANCE,
    Guess,
    OptimalJump,
    OptimalProblem,
    maximal_effort_run,
)

OMEGA_SCALE_RAD_PER_S = 10.0


def fibre_range(muscle: HillMuscle) -> tuple[float, float]:
    """The normalised fibre lengths the collocation keeps to: De Groote's curves' domain
    (0.2, 1.8); for MuJoCo's curves the active range (hill_lmin, hill_lmax) by 0.01, since
    their FL is zero outside it and the implicit Hill law then leaves v_f undetermined."""
    if muscle.degroote:
        return DEGROOTE_FIBRE_DOMAIN
    return muscle.lmin + 0.01, muscle.lmax - 0.01


def dynamics(model: JumpModel, xp: Any, theta, omega, fibre, a, v_f, u):
    """The state derivatives (theta', omega', l_f', a') and the tendon force [N] at one node."""
    p = model.params
    tendon = model.tendon_force_N(xp, model.tendon_elongation_m(xp, theta, fibre))
    rates = (omega, model.plate_acceleration(xp, theta, omega, tendon), v_f,
             activation_rate_of(xp, u, a, p.hill_activation_time_constant_s,
                                p.hill_deactivation_time_constant_s, ACTIVATION_SWITCH_WIDTH))
    return rates, tendon


def body_rise_m(model: JumpModel, xp: Any, theta0, theta, omega):
    """The body's rise in contact plus its flight v^2 / (2 g) [m]."""
    v = model.body_velocity_m_per_s(xp, theta, omega)
    return (model.body_height_m(xp, theta) - model.body_height_m(xp, theta0)
            + v * v / (2.0 * model.params.gravity_m_per_s2))


class _Variables:
    """The Opti variables of one transcription, in SI units where they are read."""

    def __init__(self, opti: Any, mesh: int, muscle: HillMuscle) -> None:
        n = mesh + 1
        self.theta, self.omega_s = opti.variable(n), opti.variable(n)
        self.fibre_s, self.a = opti.variable(n), opti.variable(n)
        self.v_s, self.u, self.t_f = opti.variable(n), opti.variable(n), opti.variable()
        self.omega = OMEGA_SCALE_RAD_PER_S * self.omega_s
        self.fibre = muscle.l_opt_m * self.fibre_s
        self.v_f = muscle.v_max_m_per_s * self.v_s

    def set_guess(self, opti: Any, guess: Guess, muscle: HillMuscle) -> None:
        """The start values from ``guess`` (normalised as the variables are)."""
        g = guess.nodes
        for var, value in ((self.theta, g["theta"]),
                           (self.omega_s, g["omega"] / OMEGA_SCALE_RAD_PER_S),
                           (self.fibre_s, g["fibre"] / muscle.l_opt_m), (self.a, g["a"]),
                           (self.v_s, g["v_f"] / muscle.v_max_m_per_s), (self.u, g["u"])):
            opti.set_initial(var, value)
        opti.set_initial(self.t_f, guess.takeoff_time_s)


def _path_and_defects(opti: Any, model: JumpModel, v: _Variables, mesh: int,
                      contact: bool) -> None:
    """The Hill residual (and, with ``contact``, R >= 0) at every node; the defects."""
    xp, muscle, p = casadi_math(), model.muscle, model.params
    h = v.t_f / mesh
    rates = []
    for k in range(mesh + 1):
        r, tendon = dynamics(model, xp, v.theta[k], v.omega[k], v.fibre[k], v.a[k], v.v_f[k],
                             v.u[k])
        rates.append(r)
        opti.subject_to(model.fibre_residual_N(xp, v.a[k], v.fibre[k], v.v_f[k], tendon)
                        / muscle.F_max_N == 0)
        if contact:
            opti.subject_to(model.toe_reaction_N(xp, v.theta[k], v.omega[k], r[1])
                            / p.body_weight_N >= 0)
    states = (v.theta, v.omega, v.fibre, v.a)
    scales = (1.0, OMEGA_SCALE_RAD_PER_S, muscle.l_opt_m, 1.0)
    for k in range(mesh):
        for i, (x, s) in enumerate(zip(states, scales, strict=True)):
            opti.subject_to((x[k + 1] - x[k] - 0.5 * h * (rates[k][i] + rates[k + 1][i])) / s
                            == 0)


def _bounds(opti: Any, model: JumpModel, v: _Variables, problem: OptimalProblem,
            at_limit: bool) -> None:
    """The start, the end (at the limit where ``at_limit``), and the variables' ranges."""
    p, muscle, mesh = model.params, model.muscle, problem.mesh
    start = free_start(p)
    opti.subject_to(v.theta[0] == start.foot_angle_rad)
    opti.subject_to(v.omega_s[0] == start.foot_rate_rad_per_s / OMEGA_SCALE_RAD_PER_S)
    opti.subject_to(v.fibre_s[0] == p.hill_start_fibre_length_per_optimal)
    opti.subject_to(v.a[0] == muscle.holding_activation())
    if at_limit:
        opti.subject_to(v.theta[mesh] == p.plantarflexion_limit_rad)
    lowest = (-MAX_INITIAL_DORSIFLEXION_RAD if problem.allow_counter_movement
              else start.foot_angle_rad)
    opti.subject_to(opti.bounded(lowest, v.theta, p.plantarflexion_limit_rad))
    opti.subject_to(opti.bounded(p.hill_minimum_activation, v.u, 1.0))
    opti.subject_to(opti.bounded(p.hill_minimum_activation, v.a, 1.0))
    opti.subject_to(opti.bounded(-1.0, v.v_s, 1.0))
    fibre_low, fibre_high = fibre_range(muscle)
    opti.subject_to(opti.bounded(fibre_low, v.fibre_s, fibre_high))
    opti.subject_to(opti.bounded(0.01, v.t_f, problem.max_takeoff_time_s))


def _objective(opti: Any, model: JumpModel, v: _Variables, problem: OptimalProblem) -> None:
    """The goal (minimised: the negative rise or speed, or the effort)."""
    xp, p, mesh = casadi_math(), model.params, problem.mesh
    v_end = model.body_velocity_m_per_s(xp, v.theta[mesh], v.omega[mesh])
    if problem.goal == "jump_height":
        opti.minimize(-body_rise_m(model, xp, v.theta[0], v.theta[mesh], v.omega[mesh]))
    elif problem.goal == "takeoff_speed":
        opti.minimize(-v_end)
    else:
        target = problem.target_jump_height_m
        if target is None:
            target = 0.5 * float(maximal_effort_run(p)[1]["jump_height_m"])
        opti.subject_to(v_end >= 0)
        opti.subject_to(v_end * v_end / (2.0 * p.gravity_m_per_s2) >= target)
        h = v.t_f / mesh
        opti.minimize(sum(0.5 * h * (v.u[k] ** 2 + v.u[k + 1] ** 2) for k in range(mesh)))


def solve_from(ca: Any, params: Parameters, problem: OptimalProblem,
               guess: Guess) -> OptimalJump:
    """Transcribe ``problem`` for ``params`` and solve it from ``guess`` with IPOPT: first
    with the take-off at the plantar-flexion limit, then, where IPOPT finds that infeasible or
    does not converge (a stiff tendon that cannot carry the plate to the limit), with the
    take-off anywhere up to it.

    Returns the converged `OptimalJump`; raises RunFailure when IPOPT does not converge (its
    status, iterations, constraint violation and goal in one line)."""
    try:
        return _solve_once(ca, params, problem, guess, at_limit=True)
    except RunFailure:
        if problem.goal == "takeoff_speed":
            raise
        return _solve_once(ca, params, problem, guess, at_limit=False)


def _solve_once(ca: Any, params: Parameters, problem: OptimalProblem, guess: Guess,
                at_limit: bool) -> OptimalJump:
    """One IPOPT solve (`solve_from`); ``at_limit``: theta(t_f) = the limit."""
    model = JumpModel(params)
    opti = ca.Opti()
    v = _Variables(opti, problem.mesh, model.muscle)
    _path_and_defects(opti, model, v, problem.mesh, contact=problem.goal != "takeoff_speed")
    _bounds(opti, model, v, problem, at_limit)
    _objective(opti, model, v, problem)
    v.set_guess(opti, guess, model.muscle)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "tol": IPOPT_TOLERANCE,
                 "max_iter": int(problem.max_iterations), "sb": "yes"})
    clock = time.perf_counter()
    try:
        with interrupts_kept():  # CasADi turns Ctrl-C into a failed solve; it stops the command
            values = opti.solve().value
    except RuntimeError:
        values = opti.debug.value
    stats = opti.stats()
    solver = solver_stats(stats, time.perf_counter() - clock, problem.mesh, guess.label)
    if stats.get("return_status") not in CONVERGED:
        raise RunFailure(
            f"IPOPT did not converge ({solver['status']}) after {solver['iterations']} "
            f"iterations from the start '{guess.label}', constraint violation "
            f"{solver['constraint_violation']:.3g}, goal {float(values(opti.f)):.6g}; "
            "nothing written: try another <mesh> or bounds"
        )
    nodes = {name: np.asarray(values(var), dtype=float).ravel() for name, var in (
        ("foot_angle_rad", v.theta), ("foot_rate_rad_per_s", v.omega),
        ("fibre_length_m", v.fibre), ("activation", v.a), ("fibre_velocity_m_per_s", v.v_f),
        ("excitation", v.u))}
    return result(model, problem, nodes, float(values(v.t_f)), float(values(opti.f)), solver)


def solver_stats(stats: dict, wall_s: float, mesh: int, start: str) -> dict[str, Any]:
    """IPOPT's status, iterations, wall time [s] and last primal infeasibility."""
    iterations = stats.get("iterations", {})
    violation = iterations.get("inf_pr", [float("nan")])
    return {
        "solver": "ipopt",
        "transcription": "trapezoidal",
        "mesh_intervals": mesh,
        "start": start,
        "status": str(stats.get("return_status")),
        "iterations": int(stats.get("iter_count", -1)),
        "wall_time_s": wall_s,
        "constraint_violation": float(violation[-1]) if violation else float("nan"),
    }


def _energies(model: JumpModel, ts: dict[str, np.ndarray]) -> dict[str, float]:
    """Tendon energy stored and returned [J] (the sums of its rises and falls) and the fibre
    work [J] (the trapezoidal integral of -F_CE v_f)."""
    steps = np.diff(tendon_law(model.params).energy(ts["tendon_elongation_m"]))
    power = -ts["contractile_force_N"] * ts["fibre_velocity_m_per_s"]
    t = ts["time_s"]
    return {
        "tendon_energy_stored_J": float(np.sum(np.maximum(steps, 0.0))),
        "tendon_energy_returned_J": float(np.sum(np.maximum(-steps, 0.0))),
        "fibre_work_J": float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t))),
        "effort_u2_s": float(np.sum(0.5 * (ts["excitation"][1:] ** 2
                                           + ts["excitation"][:-1] ** 2) * np.diff(t))),
    }


# How close to the plantar-flexion limit [rad] the last node counts as reaching it (IPOPT's
# bound, held to its 1e-8 tolerance)
AT_LIMIT_RAD = 1e-6


def _takeoff_reason(params: Parameters, theta_end: float) -> str:
    """plantarflexion_limit where the last node is at the limit; else toe_reaction_zero (the
    contact ends because the optimiser lets the toe's load reach zero there)."""
    if theta_end >= params.plantarflexion_limit_rad - AT_LIMIT_RAD:
        return "plantarflexion_limit"
    return "toe_reaction_zero"


def result(model: JumpModel, problem: OptimalProblem, nodes: dict[str, np.ndarray],
           t_final: float, objective: float, solver: dict[str, Any]) -> OptimalJump:
    """The summary and time series of a converged solution (numpy evaluation of the model)."""
    p, xp, m = model.params, NUMPY, model.muscle
    theta, omega = nodes["foot_angle_rad"], nodes["foot_rate_rad_per_s"]
    x = model.tendon_elongation_m(xp, theta, nodes["fibre_length_m"])
    tendon = model.tendon_force_N(xp, x)
    alpha = model.plate_acceleration(xp, theta, omega, tendon)
    ce = m.F_max_N * nodes["activation"] * model.fl(xp, nodes["fibre_length_m"] / m.l_opt_m) \
        * model.fv(xp, nodes["fibre_velocity_m_per_s"] / m.v_max_m_per_s)
    ts = dict(nodes, time_s=np.linspace(0.0, t_final, len(theta)),
              body_height_m=model.body_height_m(xp, theta),
              body_velocity_m_per_s=model.body_velocity_m_per_s(xp, theta, omega),
              tendon_elongation_m=x, tendon_force_N=tendon, contractile_force_N=ce,
              toe_reaction_force_N=model.toe_reaction_N(xp, theta, omega, alpha))
    v = float(ts["body_velocity_m_per_s"][-1])
    summary = {
        "goal": problem.goal,
        "goal_value": objective if problem.goal == "effort" else -objective,
        "allow_counter_movement": problem.allow_counter_movement,
        "takeoff_time_s": t_final,
        "takeoff_reason": _takeoff_reason(p, float(theta[-1])),
        "takeoff_foot_angle_rad": float(theta[-1]),
        "takeoff_velocity_m_per_s": v,
        "jump_height_m": max(v, 0.0) ** 2 / (2.0 * p.gravity_m_per_s2),
        "body_rise_peak_m": float(body_rise_m(model, xp, theta[0], theta[-1], omega[-1])),
        "takeoff_body_height_m": float(ts["body_height_m"][-1]),
        "lowest_body_height_m": float(np.min(ts["body_height_m"])),
        "lowest_foot_angle_rad": float(np.min(theta)),
        "least_toe_reaction_N": float(np.min(ts["toe_reaction_force_N"])),
        "peak_tendon_force_N": float(np.max(tendon)),
        **_energies(model, ts),
        "hill_curves": p.hill_curves,
        "tendon_law": p.tendon_law,
        "activation_switch_width": ACTIVATION_SWITCH_WIDTH,
        "solver": solver,
    }
    return OptimalJump(summary, ts, solver)
