"""The optimal jump's transcription: trapezoidal collocation in CasADi's Opti stack, solved by
IPOPT from one start guess with one take-off condition, and the solution's numbers.

The mesh has one phase, or two for a counter-movement (down, then up: the phase boundary is the
lowest point), each of uniform intervals over a free duration; the defects
x_{k+1} - x_k - h_k (f_k + f_{k+1}) / 2 = 0 for the four states; the Hill residual, the toe's
reaction and the body's speed at every node come from one CasADi function of a node mapped over
the mesh (`NodeFunction`). Every variable is normalised (angles in rad, the rate by 10 rad/s,
lengths by l_opt, velocities by v_max, the residual by F_max, the reaction by W). Take-off is
at the plantar-flexion limit (theta(t_f) = limit) or where the toe's reaction reaches zero
(R(t_f) = 0): `solve_from` solves one, the caller both.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from mtc_mujoco.core.activation import activation_rate_of
from mtc_mujoco.core.degroote_curves import DEGROOTE_FIBRE_DOMAIN
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.geometry import free_start
from mtc_mujoco.core.interrupts import interrupts_kept
from mtc_mujoco.core.muscle_law import HillMuscle
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel, casadi_math
from mtc_mujoco.studies.optimal.options import (
    ACTIVATION_SWITCH_WIDTH,
    CONVERGED,
    COUNTER_MOVEMENT_DIP_M,
    IPOPT_TOLERANCE,
    LIMIT_MARGIN_RAD,
    TAKEOFF_APPROACH_S,
    TOE_LOADED_FRACTION,
    OptimalOptions,
)
from mtc_mujoco.studies.optimal.results import Guess, OptimalJump, SolverStats, body_top_m

OMEGA_SCALE_RAD_PER_S = 10.0
TAKEOFF_CONDITIONS = ("plantarflexion_limit", "toe_reaction_zero")
# The shortest phase [s]: a counter-movement's descent and push each last at least this
SHORTEST_PHASE_S = 5e-3
# How often IPOPT's progress is logged [s of wall time]
PROGRESS_EVERY_S = 2.0
# The longest one solve may take [s of wall time]: a start IPOPT converges from takes seconds
# (at most 20 s here with both cores busy); one whose regularisation grows without bound takes
# minutes an iteration, and is recorded as not converged
SOLVE_WALL_LIMIT_S = 120.0
LOG = logging.getLogger("mtc_mujoco.optimal")


def fibre_range(muscle: HillMuscle) -> tuple[float, float]:
    """The normalised fibre lengths the collocation keeps to: De Groote's curves' domain
    (0.2, 1.8); for MuJoCo's curves the active range (hill_lmin, hill_lmax) by 0.01, since
    their FL is zero outside it and the implicit Hill law then leaves v_f undetermined."""
    if muscle.degroote:
        return DEGROOTE_FIBRE_DOMAIN
    return muscle.lmin + 0.01, muscle.lmax - 0.01


def body_rise_m(model: JumpModel, xp: Any, theta0: Any, theta: Any, omega: Any) -> Any:
    """The body's rise in contact plus its flight v^2 / (2 g) [m]."""
    v = model.body_velocity_m_per_s(xp, theta, omega)
    return (model.body_height_m(xp, theta) - model.body_height_m(xp, theta0)
            + v * v / (2.0 * model.params.gravity_m_per_s2))


class NodeFunction:
    """One node of the mesh as a CasADi function of its normalised variables (the four states,
    the fibre velocity, the excitation): the normalised state rates, the Hill residual / F_max,
    the toe's reaction / W, the body's speed [m/s] and height [m]."""

    def __init__(self, ca: Any, model: JumpModel) -> None:
        xp, m, p = casadi_math(), model.muscle, model.params
        x, z, u = ca.SX.sym("x", 4), ca.SX.sym("z"), ca.SX.sym("u")
        theta, omega = x[0], OMEGA_SCALE_RAD_PER_S * x[1]
        fibre, a, v_f = m.l_opt_m * x[2], x[3], m.v_max_m_per_s * z
        tendon = model.tendon_force_N(xp, model.tendon_elongation_m(xp, theta, fibre))
        alpha = model.plate_acceleration(xp, theta, omega, tendon)
        da = activation_rate_of(xp, u, a, p.hill_activation_time_constant_s,
                                p.hill_deactivation_time_constant_s, ACTIVATION_SWITCH_WIDTH,
                                clip=False)
        rates = ca.vertcat(omega, alpha / OMEGA_SCALE_RAD_PER_S, v_f / m.l_opt_m, da)
        residual = model.fibre_residual_N(xp, a, fibre, v_f, tendon) / m.F_max_N
        reaction = model.toe_reaction_N(xp, theta, omega, alpha) / p.body_weight_N
        self.function = ca.Function(
            "node", [x, z, u], [rates, residual, reaction,
                                model.body_velocity_m_per_s(xp, theta, omega),
                                model.body_height_m(xp, theta)])

    def mapped(self, count: int) -> Any:
        """The function over ``count`` nodes at once (columns)."""
        return self.function.map(count)


class Transcription:
    """The Opti problem of one (model, options, guess's phases, take-off condition)."""

    def __init__(self, ca: Any, model: JumpModel, options: OptimalOptions, guess: Guess,
                 condition: str, node: NodeFunction,
                 track: Callable[[Any, Any, Any], Any] | None = None) -> None:
        self.ca, self.model, self.options, self.guess = ca, model, options, guess
        self.opti = opti = ca.Opti()
        self.meshes = guess.phase_meshes
        n = sum(self.meshes) + 1
        self.X, self.Z = opti.variable(4, n), opti.variable(1, n)
        self.T = opti.variable(len(self.meshes))
        # the excitation at every node, or joined linearly between coarser knots (a tracking
        # goal's `control_matrix`, nodes x knots)
        self.knots = getattr(track, "control_matrix", None)
        if self.knots is None:
            self.U = self.free_U = opti.variable(1, n)
        else:
            self.free_U = opti.variable(1, self.knots.shape[1])
            self.U = ca.mtimes(self.free_U, ca.DM(self.knots.T))
        out = node.mapped(n)(self.X, self.Z, self.U)
        self.rates, self.residual, self.reaction, self.speed, self.height = out
        steps = [ca.repmat(self.T[i] / mesh, 1, mesh) for i, mesh in enumerate(self.meshes)]
        self.h = ca.horzcat(*steps)
        self._dynamics()
        self._bounds(condition)
        self._path()
        self._goal(track)

    def _dynamics(self) -> None:
        """The defects, and the Hill residual at every node but the first: the start is
        isometric (v_f = 0, held by a0), and v_f = 0 is where MuJoCo's force-velocity curve
        changes piece (its second derivative jumps), on which IPOPT's steps zig-zag."""
        X, f, h = self.X, self.rates, self.h
        defects = X[:, 1:] - X[:, :-1] - 0.5 * self.ca.repmat(h, 4, 1) * (f[:, :-1] + f[:, 1:])
        self.opti.subject_to(self.ca.vec(defects) == 0)
        self.opti.subject_to(self.residual[1:] == 0)
        self.opti.subject_to(self.Z[0] == 0)

    def _bounds(self, condition: str) -> None:
        """The start, the take-off condition, the variables' ranges."""
        opti, p, m, X = self.opti, self.model.params, self.model.muscle, self.X
        start, last = free_start(p), sum(self.meshes)
        opti.subject_to(X[:, 0] == [start.foot_angle_rad,
                                    start.foot_rate_rad_per_s / OMEGA_SCALE_RAD_PER_S,
                                    p.hill_start_fibre_length_per_optimal,
                                    m.holding_activation()])
        if condition == "plantarflexion_limit":
            opti.subject_to(X[0, last] == p.plantarflexion_limit_rad)
        elif condition == "toe_reaction_zero":
            opti.subject_to(self.reaction[last] == 0)
        else:  # "fixed": the guess's window (a recording's)
            opti.subject_to(self.T == list(self.guess.phase_durations_s))
        opti.subject_to(opti.bounded(-MAX_INITIAL_DORSIFLEXION_RAD, X[0, :],
                                     p.plantarflexion_limit_rad))
        opti.subject_to(opti.bounded(p.hill_minimum_activation, self.free_U, 1.0))
        opti.subject_to(opti.bounded(p.hill_minimum_activation, X[3, :], 1.0))
        # MuJoCo's FV is flat beyond fvmax - 1: v_f there is left undetermined by the Hill law
        top = 1.0 if m.degroote else min(1.0, m.fvmax - 1.0)
        opti.subject_to(opti.bounded(-1.0, self.Z, top))
        low, high = fibre_range(m)
        opti.subject_to(opti.bounded(low, X[2, :], high))
        for i in range(len(self.meshes)):
            opti.subject_to(self.T[i] >= SHORTEST_PHASE_S)
        opti.subject_to(self.ca.sum1(self.T) <= self.options.max_contact_s)

    def _path(self) -> None:
        """The toe loaded, and the problem's rule on the body's speed."""
        opti, goal, problem = self.opti, self.options.goal, self.options.problem
        if goal != "takeoff_speed":
            opti.subject_to(self.reaction >= 0)
            # loaded until the take-off's approach (`options.TOE_LOADED_FRACTION`), its
            # nodes counted on the guess's last phase
            step = self.guess.phase_durations_s[-1] / self.meshes[-1]
            loaded = sum(self.meshes) + 1 - max(1, math.ceil(TAKEOFF_APPROACH_S / step))
            if goal != "track":
                opti.subject_to(self.reaction[:loaded] >= TOE_LOADED_FRACTION)
                opti.subject_to(self.X[0, :loaded] <= self.model.params.plantarflexion_limit_rad
                                - LIMIT_MARGIN_RAD)
        if goal in ("track",):
            return
        v, last = self.speed, sum(self.meshes)
        opti.subject_to(v[last] >= 0)
        if problem == "squat":
            opti.subject_to(v >= 0)
        elif problem == "counter-movement":
            # down, at rest at the boundary (one equality: the two inequalities v <= 0 and
            # v >= 0 there would be active with opposite gradients, which IPOPT's steps
            # cannot resolve), then up
            low = self.meshes[0]
            opti.subject_to(v[:low] <= 0)
            opti.subject_to(v[low] == 0)
            opti.subject_to(v[low + 1:] >= 0)
            opti.subject_to(self.height[low] - self.height[0] <= -COUNTER_MOVEMENT_DIP_M)

    def _goal(self, track: Callable[[Any, Any, Any], Any] | None) -> None:
        """The goal, minimised: the negative rise, flight or speed, the effort, or the
        tracking residual (``track``: a function of the reactions, node times and efforts)."""
        opti, p, goal, ca = self.opti, self.model.params, self.options.goal, self.ca
        last, v_end = sum(self.meshes), self.speed[sum(self.meshes)]
        g = p.gravity_m_per_s2
        u2 = self.U * self.U
        effort = ca.sum2(0.5 * self.h * (u2[:-1] + u2[1:]))
        if goal == "rise":
            objective = -(self.height[last] - self.height[0] + v_end * v_end / (2.0 * g))
        elif goal == "flight":
            objective = -v_end * v_end / (2.0 * g)
        elif goal == "takeoff_speed":
            objective = -v_end
        elif goal == "effort":
            opti.subject_to(v_end * v_end / (2.0 * g) >= self._target())
            objective = effort
        else:
            assert track is not None
            times = ca.horzcat(0, ca.cumsum(self.h, 1))
            objective = track(self.reaction, times, effort)
        self.objective = objective
        opti.minimize(objective)

    def _target(self) -> float:
        target = self.options.target_jump_height_m
        if target is None:
            raise RunFailure("the effort goal's flight is not resolved; give "
                             "<target_jump_height_m>")
        return target

    def set_guess(self) -> None:
        """The start values from the guess (normalised as the variables are)."""
        g, m, opti = self.guess.nodes, self.model.muscle, self.opti
        opti.set_initial(self.X, np.vstack([g["theta"], g["omega"] / OMEGA_SCALE_RAD_PER_S,
                                            g["fibre"] / m.l_opt_m, g["a"]]))
        opti.set_initial(self.Z, g["v_f"][None, :] / m.v_max_m_per_s)
        if self.knots is None:
            opti.set_initial(self.U, g["u"][None, :])
        else:  # the guess's excitation at the knots (each knot's node of largest weight)
            opti.set_initial(self.free_U, g["u"][np.argmax(self.knots, axis=0)][None, :])
        opti.set_initial(self.T, list(self.guess.phase_durations_s))


def solve_from(ca: Any, model: JumpModel, options: OptimalOptions, guess: Guess,
               condition: str, node: NodeFunction,
               track: Callable[[Any, Any, Any], Any] | None = None) -> OptimalJump:
    """Transcribe the problem with take-off ``condition`` (`TAKEOFF_CONDITIONS`, or "free"
    for a fixed window) and solve it with IPOPT from ``guess``: the converged `OptimalJump`;
    RunFailure when IPOPT does not converge (its status, iterations, constraint violation and
    goal in one line)."""
    problem = Transcription(ca, model, options, guess, condition, node, track)
    problem.set_guess()
    opti = problem.opti
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "tol": IPOPT_TOLERANCE,
                 "max_iter": int(options.max_iterations), "max_wall_time": SOLVE_WALL_LIMIT_S,
                 "sb": "yes"})
    clock = time.perf_counter()
    opti.callback(_progress(opti, problem, guess.label, clock))
    try:
        with interrupts_kept():  # CasADi turns Ctrl-C into a failed solve; it stops the command
            values = opti.solve().value
    except RuntimeError:
        values = opti.debug.value
    stats = opti.stats()
    solver = _stats(stats, time.perf_counter() - clock, sum(problem.meshes), guess.label,
                    condition)
    if stats.get("return_status") not in CONVERGED:
        raise RunFailure(
            f"IPOPT did not converge ({solver.status}) after {solver.iterations} iterations "
            f"from the start '{guess.label}' ({condition}), constraint violation "
            f"{solver.constraint_violation:.3g}, goal {float(values(problem.objective)):.6g}; "
            "nothing written: try another <mesh> or bounds")
    X = np.asarray(values(problem.X), dtype=float)
    m = model.muscle
    nodes = {"foot_angle_rad": X[0], "foot_rate_rad_per_s": OMEGA_SCALE_RAD_PER_S * X[1],
             "fibre_length_m": m.l_opt_m * X[2], "activation": X[3],
             "fibre_velocity_m_per_s": m.v_max_m_per_s * np.asarray(values(problem.Z)).ravel(),
             "excitation": np.asarray(values(problem.U), dtype=float).ravel()}
    steps = np.asarray(values(problem.h), dtype=float).ravel()
    times = np.concatenate([[0.0], np.cumsum(steps)])
    return result(model, options, nodes, times, float(values(problem.objective)), solver)


def _progress(opti: Any, problem: Transcription, label: str, clock: float
              ) -> Callable[[int], None]:
    """IPOPT's iteration callback: a log line every `PROGRESS_EVERY_S` of wall time."""
    last = [clock]

    def report(iteration: int) -> None:
        now = time.perf_counter()
        if now - last[0] >= PROGRESS_EVERY_S:
            last[0] = now
            goal = float(opti.debug.value(problem.objective))
            LOG.info("  IPOPT iteration %d from %s: goal %.6g (%.0f s)", iteration, label,
                     goal, now - clock)

    return report


def _stats(stats: dict[str, Any], wall_s: float, mesh: int, start: str,
           condition: str) -> SolverStats:
    """IPOPT's status, iterations, wall time [s] and last primal infeasibility."""
    iterations = stats.get("iterations", {})
    violation = iterations.get("inf_pr", [float("nan")])
    return SolverStats(mesh_intervals=mesh, start=start, takeoff_condition=condition,
                       status=str(stats.get("return_status")),
                       iterations=int(stats.get("iter_count", -1)), wall_time_s=wall_s,
                       constraint_violation=float(violation[-1]) if violation else float("nan"))


def _energies(model: JumpModel, ts: dict[str, np.ndarray]) -> dict[str, float]:
    """Tendon energy stored and returned [J] (the sums of its rises and falls), the fibre
    work [J] (the trapezoidal integral of -F_CE v_f) and the effort (integral of u^2) [s]."""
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


def result(model: JumpModel, options: OptimalOptions, nodes: dict[str, np.ndarray],
           times: np.ndarray, objective: float, solver: SolverStats) -> OptimalJump:
    """The `OptimalJump` of a converged solution (numpy evaluation of the model)."""
    p, xp, m = model.params, NUMPY, model.muscle
    theta, omega = nodes["foot_angle_rad"], nodes["foot_rate_rad_per_s"]
    x = model.tendon_elongation_m(xp, theta, nodes["fibre_length_m"])
    tendon = model.tendon_force_N(xp, x)
    alpha = model.plate_acceleration(xp, theta, omega, tendon)
    ce = m.F_max_N * nodes["activation"] * model.fl(xp, nodes["fibre_length_m"] / m.l_opt_m) \
        * model.fv(xp, nodes["fibre_velocity_m_per_s"] / m.v_max_m_per_s)
    ts = dict(nodes, time_s=times, body_height_m=model.body_height_m(xp, theta),
              body_velocity_m_per_s=model.body_velocity_m_per_s(xp, theta, omega),
              tendon_elongation_m=x, tendon_force_N=tendon, contractile_force_N=ce,
              toe_reaction_force_N=model.toe_reaction_N(xp, theta, omega, alpha))
    v = float(ts["body_velocity_m_per_s"][-1])
    at_limit = float(theta[-1]) >= p.plantarflexion_limit_rad - AT_LIMIT_RAD
    flight = max(v, 0.0) ** 2 / (2.0 * p.gravity_m_per_s2)
    return OptimalJump(
        goal=options.goal, problem=options.problem,
        goal_value=objective if options.goal in ("effort", "track") else -objective,
        takeoff_time_s=float(times[-1]),
        takeoff_reason="plantarflexion_limit" if at_limit else "toe_reaction_zero",
        takeoff_foot_angle_rad=float(theta[-1]), takeoff_velocity_m_per_s=v,
        jump_height_m=flight,
        body_rise_peak_m=body_top_m(ts["body_height_m"], flight),
        takeoff_body_height_m=float(ts["body_height_m"][-1]),
        lowest_body_height_m=float(np.min(ts["body_height_m"])),
        lowest_foot_angle_rad=float(np.min(theta)),
        least_toe_reaction_N=float(np.min(ts["toe_reaction_force_N"])),
        peak_tendon_force_N=float(np.max(tendon)), **_energies(model, ts),
        hill_curves=p.hill_curves, tendon_law=p.tendon_law,
        activation_switch_width=ACTIVATION_SWITCH_WIDTH, solver_stats=solver,
        timeseries=ts)
