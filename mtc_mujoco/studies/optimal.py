"""The optimal jump: the excitation u(t) that maximises the free jump's height with the Hill
muscle, by direct collocation with CasADi and IPOPT.

Problem (the equations: `studies.optimal_model`): states theta, omega (plate), l_f (fibre
length), a (activation); control u in [a_min, 1]; the fibre velocity v_f an algebraic variable
at every node, held by the implicit Hill law cos(alpha) F_max (a FL FV(v_f) + FP) = T; the
activation dynamics `core.activation.activation_rate_of`, the same function the forward engines
use. Start: the package's isometric start from rest (`core.geometry.free_start`, activation at
the holding level a0). Path: the toe's reaction R >= 0 and theta <= the plantar-flexion limit.
End: take-off at the plantar-flexion limit, theta(t_f) = limit, at a free final time t_f.

Goals (`GOALS`):
  jump_height  maximal rise of the body: its rise in contact h(t_f) - h(0) plus the flight
               v(t_f)^2 / (2 g) (the summary's body_rise_peak_m);
  effort       minimal effort, the integral of u^2 dt, for a flight v(t_f)^2 / (2 g) of at
               least `target_jump_height_m` (default: half the maximal-effort forward run's).

Transcription: trapezoidal collocation on a uniform mesh of `mesh` intervals (the defects
x_{k+1} - x_k - h (f_k + f_{k+1}) / 2 = 0), every variable normalised (angles in rad, rate by
10 rad/s, lengths by l_opt, velocities by v_max, forces by F_max or W). Start guess: the
maximal-effort forward run of the bond graph (hill_activation "maximal"), resampled on the mesh.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from mtc_mujoco.core.activation import activation_rate_of
from mtc_mujoco.core.errors import ArgumentError, MissingDependency, RunFailure
from mtc_mujoco.core.muscle_law import HillMuscle
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal_model import NUMPY, JumpModel, casadi_math

GOALS = ("jump_height", "effort")
# The coarsest mesh accepted: below it the trapezoidal defects misstate the 10 ms activation
# rise and the take-off speed by more than a per cent (`tests/test_optimal.py` halves meshes).
MIN_MESH = 20
OMEGA_SCALE_RAD_PER_S = 10.0
IPOPT_TOLERANCE = 1e-8
IPOPT_MAX_ITERATIONS = 1000
# IPOPT's return statuses that mean a solution (its own words)
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass
class OptimalJump:
    """A converged optimal jump: the summary (`optimal.json`), the nodes' time series and the
    solver's statistics (SI units in the names)."""

    summary: dict[str, Any]
    timeseries: dict[str, np.ndarray]
    solver: dict[str, Any] = field(default_factory=dict)


def _casadi() -> Any:
    try:
        import casadi
    except ModuleNotFoundError:
        raise MissingDependency(
            "the optimal jump needs casadi; install the optional extra: pip install "
            "'mtc_mujoco[optimal]'"
        ) from None
    except ImportError as error:
        # OpenSim's wheels bundle their own CasADi library; once opensim is imported, the
        # casadi package's extension cannot load in the same process (and the reverse)
        raise MissingDependency(
            f"casadi cannot load in this process ({str(error)[:60]}...): opensim was imported "
            "first and bundles its own CasADi; run the optimal jump in a process without opensim"
        ) from None
    return casadi


def check_problem(params: Parameters, goal: str, mesh: int,
                  target_jump_height_m: float | None = None) -> None:
    """Refuse a problem before any work (ArgumentError naming the option and the fix)."""
    if goal not in GOALS:
        raise ArgumentError(f"<goal> must be one of {', '.join(GOALS)}, got {goal!r}")
    if int(mesh) != mesh or mesh < MIN_MESH:
        raise ArgumentError(f"<mesh> must be an integer >= {MIN_MESH}, got {mesh!r}")
    if params.muscle_model != "hill":
        raise ArgumentError("the optimal jump needs the Hill muscle: set muscle_model hill")
    if target_jump_height_m is not None and not target_jump_height_m > 0.0:
        raise ArgumentError(
            f"<target_jump_height_m> must be > 0, got {target_jump_height_m!r}"
        )
    JumpModel(params)  # refuses a tendon law it cannot express


@functools.lru_cache(maxsize=8)
def maximal_effort_run(params: Parameters) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The bond graph's maximal-effort forward run (u = 1 from t = 0) of ``params``: its time
    series and summary, the start guess and the bound the optimum must beat."""
    from mtc_mujoco.engines.simulate import simulate

    run = simulate("free", "bondgraph", params=replace(params, hill_activation="maximal"))
    return run.timeseries, run.summary


def _guess(params: Parameters, mesh: int) -> tuple[float, dict[str, np.ndarray]]:
    """The maximal-effort run resampled on the mesh's normalised times: (t_f, columns)."""
    ts, summary = maximal_effort_run(params)
    t_f = float(summary.get("takeoff_time_s") or ts["time_s"][-1])
    tau = np.linspace(0.0, 1.0, mesh + 1) * t_f
    pick = {"theta": "foot_angle_rad", "fibre": "fibre_length_m", "a": "activation",
            "v_f": "fibre_velocity_m_per_s", "omega": "body_velocity_m_per_s"}
    out = {key: np.interp(tau, ts["time_s"], ts[col]) for key, col in pick.items()}
    out["omega"] = out["omega"] / (params.toe_to_ankle_m * np.cos(out["theta"]))
    return t_f, out


def _dynamics(model: JumpModel, xp: Any, theta, omega, fibre, a, v_f, u):
    """The state derivatives (theta', omega', l_f', a') and the tendon force at one node."""
    p = model.params
    tendon = model.tendon_force_N(xp, model.tendon_elongation_m(xp, theta, fibre))
    rates = (omega, model.plate_acceleration(xp, theta, omega, tendon), v_f,
             activation_rate_of(xp, u, a, p.hill_activation_time_constant_s,
                                p.hill_deactivation_time_constant_s))
    return rates, tendon


def _rise(model: JumpModel, xp: Any, theta0, theta, omega):
    """The body's rise in contact plus its flight v^2 / (2 g) [m]."""
    v = model.body_velocity_m_per_s(xp, theta, omega)
    return (model.body_height_m(xp, theta) - model.body_height_m(xp, theta0)
            + v * v / (2.0 * model.params.gravity_m_per_s2))


def solve(params: Parameters, goal: str = "jump_height", mesh: int = 100,
          target_jump_height_m: float | None = None,
          max_iterations: int = IPOPT_MAX_ITERATIONS,
          allow_counter_movement: bool = False) -> OptimalJump:
    """Solve the optimal jump of ``params`` (module docstring) on ``mesh`` intervals, in at
    most ``max_iterations`` IPOPT iterations. ``allow_counter_movement``: the plate may turn
    below its start angle, down to the dorsiflexion bound of the package's starts (-pi/4);
    without it theta stays at or above the start.

    Returns an `OptimalJump`; raises ArgumentError for a bad problem and RunFailure when IPOPT
    does not converge (the message says how far it got)."""
    check_problem(params, goal, mesh, target_jump_height_m)
    ca = _casadi()
    xp, model, muscle = casadi_math(), JumpModel(params), JumpModel(params).muscle
    from mtc_mujoco.core.geometry import free_start

    start = free_start(params)
    t_guess, guess = _guess(params, mesh)
    opti = ca.Opti()
    n = mesh + 1
    theta, omega_s = opti.variable(n), opti.variable(n)
    fibre_s, a, v_s, u = opti.variable(n), opti.variable(n), opti.variable(n), opti.variable(n)
    t_f = opti.variable()
    omega, fibre = OMEGA_SCALE_RAD_PER_S * omega_s, muscle.l_opt_m * fibre_s
    v_f = muscle.v_max_m_per_s * v_s
    h = t_f / mesh
    rates, tendons = [], []
    for k in range(n):
        r, tendon = _dynamics(model, xp, theta[k], omega[k], fibre[k], a[k], v_f[k], u[k])
        rates.append(r)
        tendons.append(tendon)
        alpha = r[1]
        opti.subject_to(model.fibre_residual_N(xp, a[k], fibre[k], v_f[k], tendon)
                        / muscle.F_max_N == 0)
        opti.subject_to(model.toe_reaction_N(xp, theta[k], omega[k], alpha)
                        / params.body_weight_N >= 0)
    states = (theta, omega, fibre, a)
    scales = (1.0, OMEGA_SCALE_RAD_PER_S, muscle.l_opt_m, 1.0)
    for k in range(mesh):
        for i, (x, s) in enumerate(zip(states, scales, strict=True)):
            opti.subject_to((x[k + 1] - x[k] - 0.5 * h * (rates[k][i] + rates[k + 1][i])) / s
                            == 0)
    a0 = muscle.holding_activation()
    opti.subject_to(theta[0] == start.foot_angle_rad)
    opti.subject_to(omega_s[0] == start.foot_rate_rad_per_s / OMEGA_SCALE_RAD_PER_S)
    opti.subject_to(fibre_s[0] == params.hill_start_fibre_length_per_optimal)
    opti.subject_to(a[0] == a0)
    opti.subject_to(theta[mesh] == params.plantarflexion_limit_rad)
    lowest = -MAX_INITIAL_DORSIFLEXION_RAD if allow_counter_movement else start.foot_angle_rad
    opti.subject_to(opti.bounded(lowest, theta, params.plantarflexion_limit_rad))
    opti.subject_to(opti.bounded(params.hill_minimum_activation, u, 1.0))
    opti.subject_to(opti.bounded(params.hill_minimum_activation, a, 1.0))
    opti.subject_to(opti.bounded(-1.0, v_s, 1.0))
    opti.subject_to(opti.bounded(*fibre_range(muscle), fibre_s))
    opti.subject_to(opti.bounded(0.01, t_f, 2.0))
    rise = _rise(model, xp, theta[0], theta[mesh], omega[mesh])
    if goal == "jump_height":
        opti.minimize(-rise)
    else:
        target = target_jump_height_m
        if target is None:
            target = 0.5 * float(maximal_effort_run(params)[1]["jump_height_m"])
        v_end = model.body_velocity_m_per_s(xp, theta[mesh], omega[mesh])
        opti.subject_to(v_end >= 0)
        opti.subject_to(v_end * v_end / (2.0 * params.gravity_m_per_s2) >= target)
        opti.minimize(sum(0.5 * h * (u[k] ** 2 + u[k + 1] ** 2) for k in range(mesh)))
    for var, value in ((theta, guess["theta"]), (omega_s, guess["omega"] / OMEGA_SCALE_RAD_PER_S),
                       (fibre_s, guess["fibre"] / muscle.l_opt_m), (a, guess["a"]),
                       (v_s, guess["v_f"] / muscle.v_max_m_per_s), (u, np.ones(n))):
        opti.set_initial(var, value)
    opti.set_initial(t_f, t_guess)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "tol": IPOPT_TOLERANCE, "max_iter": int(max_iterations),
                 "sb": "yes"})
    clock = time.perf_counter()
    try:
        solution = opti.solve()
        values = solution.value
    except RuntimeError:
        values = opti.debug.value
    wall = time.perf_counter() - clock
    stats = opti.stats()
    solver = _solver_stats(stats, wall, mesh)
    if stats.get("return_status") not in CONVERGED:
        raise RunFailure(
            f"IPOPT did not converge ({solver['status']}) after {solver['iterations']} "
            f"iterations, constraint violation {solver['constraint_violation']:.3g}, goal "
            f"{float(values(opti.f)):.6g}; nothing written: try another <mesh> or bounds"
        )
    nodes = {name: np.asarray(values(var), dtype=float).ravel() for name, var in (
        ("foot_angle_rad", theta), ("foot_rate_rad_per_s", omega), ("fibre_length_m", fibre),
        ("activation", a), ("fibre_velocity_m_per_s", v_f), ("excitation", u))}
    t_final = float(values(t_f))
    return _result(model, goal, nodes, t_final, float(values(opti.f)), solver)


def fibre_range(muscle: HillMuscle) -> tuple[float, float]:
    """The normalised fibre lengths the collocation keeps to: inside the active range
    (hill_lmin, hill_lmax) by 0.01, for either curve set (MuJoCo's FL is zero outside it; with
    De Groote's curves a wider range did not converge from the start guess)."""
    return muscle.lmin + 0.01, muscle.lmax - 0.01


def _solver_stats(stats: dict, wall_s: float, mesh: int) -> dict[str, Any]:
    """IPOPT's iterations, status, wall time [s] and last primal infeasibility."""
    iterations = stats.get("iterations", {})
    violation = iterations.get("inf_pr", [float("nan")])
    return {
        "solver": "ipopt",
        "transcription": "trapezoidal",
        "mesh_intervals": mesh,
        "status": str(stats.get("return_status")),
        "iterations": int(stats.get("iter_count", -1)),
        "wall_time_s": wall_s,
        "constraint_violation": float(violation[-1]) if violation else float("nan"),
    }


def _result(model: JumpModel, goal: str, nodes: dict[str, np.ndarray], t_final: float,
            objective: float, solver: dict[str, Any]) -> OptimalJump:
    """The summary and time series of a converged solution (numpy evaluation of the model)."""
    p, xp = model.params, NUMPY
    t = np.linspace(0.0, t_final, len(nodes["activation"]))
    theta, omega = nodes["foot_angle_rad"], nodes["foot_rate_rad_per_s"]
    x = model.tendon_elongation_m(xp, theta, nodes["fibre_length_m"])
    tendon = model.tendon_force_N(xp, x)
    alpha = model.plate_acceleration(xp, theta, omega, tendon)
    m = model.muscle
    L = nodes["fibre_length_m"] / m.l_opt_m
    ce = m.F_max_N * nodes["activation"] * model.fl(xp, L) * model.fv(
        xp, nodes["fibre_velocity_m_per_s"] / m.v_max_m_per_s)
    energy = tendon_law(p).energy(x)
    steps = np.diff(energy)
    ts = dict(nodes, time_s=t, body_height_m=model.body_height_m(xp, theta),
              body_velocity_m_per_s=model.body_velocity_m_per_s(xp, theta, omega),
              tendon_elongation_m=x, tendon_force_N=tendon, contractile_force_N=ce,
              toe_reaction_force_N=model.toe_reaction_N(xp, theta, omega, alpha))
    v = float(ts["body_velocity_m_per_s"][-1])
    power = -ce * nodes["fibre_velocity_m_per_s"]
    summary = {
        "goal": goal,
        "goal_value": -objective if goal == "jump_height" else objective,
        "takeoff_time_s": t_final,
        "takeoff_velocity_m_per_s": v,
        "jump_height_m": max(v, 0.0) ** 2 / (2.0 * p.gravity_m_per_s2),
        "body_rise_peak_m": float(_rise(model, xp, theta[0], theta[-1], omega[-1])),
        "takeoff_body_height_m": float(ts["body_height_m"][-1]),
        "peak_tendon_force_N": float(np.max(tendon)),
        "tendon_energy_stored_J": float(np.sum(np.maximum(steps, 0.0))),
        "tendon_energy_returned_J": float(np.sum(np.maximum(-steps, 0.0))),
        "fibre_work_J": float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t))),
        "effort_u2_s": float(np.sum(0.5 * (nodes["excitation"][1:] ** 2
                                           + nodes["excitation"][:-1] ** 2) * np.diff(t))),
        "hill_curves": p.hill_curves,
        "solver": solver,
    }
    return OptimalJump(summary, ts, solver)


def mesh_check(params: Parameters, goal: str, mesh: int, jump: OptimalJump,
               **options: Any) -> dict[str, Any]:
    """The goal on half the mesh (mesh // 2 intervals, at least `MIN_MESH`) against ``jump``'s,
    solved with the same ``options`` (`solve`'s keywords): the relative change
    (|coarse - fine| / |fine|) and both values."""
    coarse_mesh = max(mesh // 2, MIN_MESH)
    coarse = solve(params, goal, coarse_mesh, **options)
    fine_value, coarse_value = jump.summary["goal_value"], coarse.summary["goal_value"]
    return {
        "mesh_intervals": mesh,
        "coarse_mesh_intervals": coarse_mesh,
        "goal_value": fine_value,
        "coarse_goal_value": coarse_value,
        "relative_change": abs(coarse_value - fine_value) / abs(fine_value),
        "coarse_takeoff_time_s": coarse.summary["takeoff_time_s"],
    }


def maximal_excitation_summary(params: Parameters) -> dict[str, Any]:
    """The maximal-effort forward run's take-off, flight and rise (the bound to beat)."""
    summary = maximal_effort_run(params)[1]
    return {key: summary.get(key) for key in (
        "takeoff_time_s", "takeoff_event_time_s", "takeoff_reason", "takeoff_velocity_m_per_s",
        "jump_height_m", "body_rise_peak_m")}


# Samples of the replay's table per mesh interval: the drive's natural cubic spline through
# the collocation's piecewise-linear activation then keeps within [0, 1] where a bends at 1.
TABLE_SAMPLES_PER_INTERVAL = 8


def activation_table(jump: OptimalJump) -> Any:
    """The optimal activation a(t) as a drive table (kind activation_1): the nodes' values
    joined linearly (the trapezoidal rule's reading), `TABLE_SAMPLES_PER_INTERVAL` samples per
    interval, held at the take-off value for a fifth of the contact after it, so a forward
    run reaches its own take-off."""
    from mtc_mujoco.core.drive import TableDrive

    t, a = jump.timeseries["time_s"], jump.timeseries["activation"]
    step = float(t[1] - t[0]) / TABLE_SAMPLES_PER_INTERVAL
    extra = max((len(t) - 1) * TABLE_SAMPLES_PER_INTERVAL // 5, 2)
    inside = np.linspace(0.0, float(t[-1]), (len(t) - 1) * TABLE_SAMPLES_PER_INTERVAL + 1)
    times = np.concatenate([inside, t[-1] + step * np.arange(1, extra + 1)])
    values = np.concatenate([np.interp(inside, t, a), np.full(extra, a[-1])])
    return TableDrive(time_s=times, values=np.clip(values, 0.0, 1.0), kind="activation_1",
                      source="optimal activation")


def replay_engines(params: Parameters) -> tuple[str, ...]:
    """The forward engines that replay an optimum of ``params``: the bond graph, and MuJoCo
    where the curves are its own (MuJoCo's muscle has only its piecewise quadratics)."""
    return ("bondgraph", "mujoco") if params.hill_curves == "mujoco" else ("bondgraph",)


def replay(params: Parameters, jump: OptimalJump, engine: str) -> dict[str, Any]:
    """The optimal activation replayed by a forward engine (hill_activation "derived": the
    table is the activation itself, so the replay tests the mechanics and the muscle, not a
    second integration of the activation dynamics): its take-off and jump against the
    prediction, with relative differences ((replay - predicted) / predicted)."""
    from mtc_mujoco.engines.simulate import simulate

    # hill_curves given, so an engine without the optimum's curves refuses rather than runs
    # its own
    run = simulate("free", engine, params=replace(params, hill_activation="derived"),
                   drive=activation_table(jump), hill_curves=params.hill_curves)
    s, predicted = run.summary, jump.summary
    out: dict[str, Any] = {"engine": engine, "takeoff_reason": s.get("takeoff_reason")}
    for key, replay_key in (("takeoff_time_s", "takeoff_event_time_s"),
                            ("jump_height_m", "jump_height_m"),
                            ("body_rise_peak_m", "body_rise_peak_m"),
                            ("takeoff_velocity_m_per_s", "takeoff_velocity_m_per_s")):
        value = s.get(replay_key)
        out[key] = value
        out[f"{key}_relative"] = (None if value is None
                                  else (float(value) - predicted[key]) / predicted[key])
    return out
