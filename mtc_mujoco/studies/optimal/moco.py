"""The optimal take-off speed solved by OpenSim Moco: a cross-check of `studies.optimal.solve`.

The problem is the package's goal ``takeoff_speed`` (maximise the body's vertical speed at the
moment the plate reaches the plantar-flexion limit, free final time, no toe-reaction path
constraint), posed on the package's own OpenSim model (`engines.opensim.model.build_model`,
scenario free, the DeGrooteFregly2016Muscle of `engines.opensim.muscle`) and solved by
`opensim.MocoStudy` with its `MocoCasADiSolver`:

  states     the five coordinates of the model (toe_plantarflexion, tibia_ty, ankle_slot_tx,
             junction_tx, junction_ty), their speeds, and the muscle's activation a;
  control    the muscle's excitation u in [hill_minimum_activation, 1]: the model's
             PrescribedController is removed and Moco drives the muscle;
  dynamics   OpenSim's multibody dynamics with the loop closure ``ankle_closure`` (a
             PointOnLineConstraint) enforced by Moco's ``Posa2016`` method (the constraint and
             its derivatives at the mesh points, with slack velocity corrections), and De
             Groote's activation dynamics of the muscle with the package's time constants;
  start      the package's free start (`core.geometry.free_start`, the model's default values
             and speeds): the plate's angle and rate, the junction's position and velocity and
             the activation a0 (`HillMuscle.holding_activation`) are fixed; the tibia's height
             and the pin's travel follow from the loop closure;
  end        toe_plantarflexion(t_f) = plantarflexion_limit_rad, t_f free in `FINAL_TIME_S`;
  goal       `MocoFinalOutputGoal` on the Y component of the output
             ``/bodyset/tibia|linear_velocity`` with weight -1: the body's vertical speed at
             t_f, maximised;
  transcription  Hermite-Simpson (Moco's default) on ``mesh`` uniform intervals;
  guess      the forward OpenSim run at maximal excitation (hill_activation "maximal") up to its
             take-off, resampled on the mesh (from Moco's default guess, the bounds'
             midpoints, which leaves the stiff tendon far from balance, IPOPT had not
             converged after 300 iterations on 25 intervals: measured).

The optimum turns out to be the maximal excitation itself (u = 1 up to the last interval; the
excitation there barely reaches the final speed through the activation's lag, so its last
values are left to IPOPT).

Where the problem differs from the package's (`studies.optimal.solve`):
  - the 0.05 kg junction bead between the tendon and the muscle is a body here, massless there;
  - De Groote's activation dynamics switch between the activation and deactivation time
    constants by a tanh of steepness `moco_model.ACTIVATION_SMOOTHING` in (u - a); the package's
    (`core.activation.activation_rate_of`) switches by a step at u = a: at u = 1 the tanh
    slows the last rise (by 1e-3 of activation at most), and with the default parameters this
    model takes off at 0.74615 m/s (`moco_forward.maximal_excitation_forward`) where the
    OpenSim engine's maximal run does at 0.74640 m/s (measured);
  - the coordinates are bounded only loosely (`moco_model.state_bounds`); the package keeps
    the fibre inside its active range;
  - the loop closure is OpenSim's constraint (Posa2016), the package's is eliminated
    (h = l1 sin theta), and the transcriptions differ (Hermite-Simpson here, trapezoidal there).
The toe's reaction is not constrained in either; it is measured on the solution afterwards with
the OpenSim engine's own measurement (`engines.opensim.engine.measure`).

OpenSim's bundled CasADi and the casadi package cannot share a process
(`core.isolation`): `solve_moco` runs the solve in a fresh process when casadi is loaded, and
this module never imports casadi. Moco's stop file (``delete_this_to_stop_optimization_*.txt``,
written to the working directory during a solve) goes to a temporary folder.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.interrupts import interrupts_kept
from mtc_mujoco.core.isolation import map_apart, run_apart
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.moco_model import (
    MUSCLE_PATH,
    check_activation_dynamics,
    coordinate_path,
    moco_model,
    multiplier_bound_N,
    osim_module,
    state_bounds,
)
from mtc_mujoco.studies.optimal.options import MIN_MESH, MOCO_MESH
from mtc_mujoco.studies.optimal.results import OptimalJump, body_top_m, series_field

# The coarsest mesh accepted (intervals): the package's collocation's, which resolves the 10 ms
# activation rise, so that both solve on the same meshes.
MIN_MESH_INTERVALS = MIN_MESH
TRANSCRIPTION = "hermite-simpson"
KINEMATIC_CONSTRAINT_METHOD = "Posa2016"
# Moco's default: the accelerations from OpenSim's forward dynamics ("implicit", accelerations
# as variables with the equations of motion as residuals, converged in 18 iterations against
# 37 on 25 intervals, each iteration about twice as long: the same wall time)
MULTIBODY_DYNAMICS_MODE = "explicit"
# IPOPT's convergence and constraint tolerances (Moco's settings of the same names)
TOLERANCE = 1e-6
MAX_ITERATIONS = 1000
FINAL_TIME_S = (0.02, 1.0)  # the bounds on the take-off time t_f [s]
# The body's vertical speed: the Y component of the tibia's origin's velocity in ground (the
# tibia slides along Y). The coordinate's own output (tibia_ty|speed) reads 0 in Moco 4.6's
# final-output goal (measured: the goal was -0 on the guess, whose final speed is 0.747 m/s).
SPEED_OUTPUT = "/bodyset/tibia|linear_velocity"
SPEED_INDEX = 1
# The forward run's columns of each coordinate (`engines.opensim.engine.measure`)
GUESS_COLUMNS = {"toe_plantarflexion": "foot_angle_rad", "tibia_ty": "body_height_m",
                 "ankle_slot_tx": "ankle_slot_x_m", "junction_tx": "junction_x_m",
                 "junction_ty": "junction_z_m"}

__all__ = ["MIN_MESH_INTERVALS", "MocoComparison", "MocoJump", "check_moco_problem",
           "compare_moco", "moco_params", "solve_moco"]


@dataclass(frozen=True, kw_only=True)
class MocoSolverStats:
    """One Moco solve: its NLP solver, status, iterations, wall time [s], mesh, transcription, the
    loop closure's method, the dynamics' mode, and files Moco left in its working folder."""

    nlp_solver: str = "MocoCasADiSolver/ipopt"
    status: str
    iterations: int
    wall_time_s: float
    mesh_intervals: int
    transcription: str = TRANSCRIPTION
    kinematic_constraint_method: str = KINEMATIC_CONSTRAINT_METHOD
    multibody_dynamics_mode: str
    files_left: tuple[str, ...] = ()


@dataclass(frozen=True, kw_only=True)
class MocoJump:
    """Moco's converged take-off: its time [s], speed [m/s], flight v^2 / (2 g) and rise [m],
    peak tendon force and least toe reaction [N], its objective, the solver's statistics, and
    the time series at Moco's mesh and midpoint times (time_s, excitation, activation,
    foot_angle_rad, body_height_m, body_velocity_m_per_s, tendon_force_N,
    toe_reaction_force_N)."""

    takeoff_time_s: float
    takeoff_velocity_m_per_s: float
    jump_height_m: float
    body_rise_peak_m: float
    peak_tendon_force_N: float
    least_toe_reaction_N: float
    objective: float
    solver_stats: MocoSolverStats
    timeseries: dict[str, np.ndarray] = series_field()


# The quantities the comparison holds side by side (Moco's, the package's, and Moco against
# the package, relative)
COMPARED = ("takeoff_velocity_m_per_s", "takeoff_time_s", "peak_tendon_force_N")


@dataclass(frozen=True, kw_only=True)
class MocoComparison:
    """The takeoff_speed problem solved by OpenSim Moco (on ``mesh_intervals``) and by the
    package's collocation (on ``own_mesh_intervals``): both solutions' quantities (`COMPARED`,
    and the least toe reaction [N]) and Moco's against the package's (relative)."""

    mesh_intervals: int
    own_mesh_intervals: int
    moco_transcription: str
    moco_takeoff_velocity_m_per_s: float
    own_takeoff_velocity_m_per_s: float
    takeoff_velocity_m_per_s_relative: float
    moco_takeoff_time_s: float
    own_takeoff_time_s: float
    takeoff_time_s_relative: float
    moco_peak_tendon_force_N: float
    own_peak_tendon_force_N: float
    peak_tendon_force_N_relative: float
    moco_least_toe_reaction_N: float
    own_least_toe_reaction_N: float
    moco: MocoJump


def compare_moco(params: Parameters, mesh: int, own: OptimalJump | None = None,
                 max_iterations: int = MAX_ITERATIONS,
                 own_mesh: int | None = None) -> MocoComparison:
    """Moco's solution of the takeoff_speed problem of ``params`` (at quiet standing, De
    Groote's curves) on ``mesh`` intervals against the package's ``own`` (default: solved here
    from its search, on ``own_mesh`` intervals, default ``mesh``): the one comparison of the
    two solvers."""
    if own is None:
        from mtc_mujoco.studies.optimal.found import optimal_jump
        from mtc_mujoco.studies.optimal.options import OptimalOptions

        options = OptimalOptions(goal="takeoff_speed", problem="squat",
                                 hill_curves="degroote2016",
                                 mesh_intervals=mesh if own_mesh is None else own_mesh)
        own = optimal_jump(params, options, replay=False, mesh_check=False).jump
    moco = solve_moco(params, mesh, max_iterations)
    values: dict[str, Any] = {}
    for key in COMPARED:
        values[f"moco_{key}"], values[f"own_{key}"] = getattr(moco, key), getattr(own, key)
        values[f"{key}_relative"] = getattr(moco, key) / getattr(own, key) - 1.0
    return MocoComparison(mesh_intervals=mesh, own_mesh_intervals=own.solver_stats.mesh_intervals,
                          moco_transcription=moco.solver_stats.transcription,
                          moco_least_toe_reaction_N=moco.least_toe_reaction_N,
                          own_least_toe_reaction_N=own.least_toe_reaction_N, moco=moco,
                          **values)


def moco_params(params: Parameters | None = None) -> Parameters:
    """``params`` (default `Parameters()`) with the Hill muscle and De Groote's curves, the
    muscle of the OpenSim model."""
    return replace(params or Parameters(), muscle_model="hill", hill_curves="degroote2016")


def check_moco_problem(params: Parameters, mesh: int) -> None:
    """Refuse a problem before any work (ArgumentError naming the option and the fix): a mesh
    that is not an integer of at least `MIN_MESH_INTERVALS`, a muscle the OpenSim model's Hill
    muscle is not."""
    if isinstance(mesh, bool) or int(mesh) != mesh or mesh < MIN_MESH_INTERVALS:
        raise ArgumentError(f"<mesh> must be an integer >= {MIN_MESH_INTERVALS}, got {mesh!r}")
    if params.muscle_model != "hill" or params.hill_curves != "degroote2016":
        raise ArgumentError(
            "the Moco optimum needs the OpenSim model's Hill muscle: set muscle_model hill and "
            "hill_curves degroote2016"
        )


def solve_moco(params: Parameters | None = None, mesh: int = MOCO_MESH,
               max_iterations: int = MAX_ITERATIONS,
               fresh_process: bool = False) -> MocoJump:
    """The maximal take-off speed of ``params`` (default: `moco_params()`) by OpenSim Moco on
    ``mesh`` Hermite-Simpson intervals, in at most ``max_iterations`` IPOPT iterations (module
    docstring), in a fresh process when casadi is loaded here or ``fresh_process`` is set (a
    process keeps the activation time constants of its first De Groote muscle:
    `check_activation_dynamics`).

    Returns a `MocoJump` (picklable). Raises ArgumentError for a bad problem,
    MissingDependency without opensim, RunFailure when Moco does not converge (saying how far
    it got)."""
    params = moco_params() if params is None else params
    check_moco_problem(params, mesh)
    job = (params, int(mesh), int(max_iterations))
    if fresh_process:
        return map_apart(_solve_moco_job, [job], 1)[0]
    return run_apart("opensim", _solve_moco_here, *job)


def _solve_moco_job(job: tuple[Parameters, int, int]) -> MocoJump:
    """`_solve_moco_here` of one (params, mesh, max_iterations), for `map_apart`."""
    return _solve_moco_here(*job)


def _solve_moco_here(params: Parameters, mesh: int, max_iterations: int) -> MocoJump:
    """`solve_moco` in this process (opensim loadable here)."""
    osim = osim_module()
    model = moco_model(params)
    check_activation_dynamics(model, params)
    study = osim.MocoStudy()
    study.setName("mtc_takeoff_speed")
    _pose(study.updProblem(), model, params)
    solver = study.initCasADiSolver()
    configure_solver(solver, mesh, max_iterations)
    solver.setGuess(_guess(solver, params))
    clock = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder, contextlib.chdir(folder), interrupts_kept():
        solution = study.solve()
        leftovers = os.listdir(folder)
    wall = time.perf_counter() - clock
    ok = bool(solution.success())
    solution.unseal()
    stats = MocoSolverStats(
        status=str(solution.getStatus()), iterations=int(solution.getNumIterations()),
        wall_time_s=wall, mesh_intervals=mesh,
        multibody_dynamics_mode=str(solver.get_multibody_dynamics_mode()),
        files_left=tuple(leftovers))
    if not ok:
        speed = float(np.asarray(solution.getStateMat(
            "/jointset/tibia_slide/tibia_ty/speed")).ravel()[-1])
        raise RunFailure(
            f"Moco did not converge ({stats.status}) after {stats.iterations} "
            f"iterations, last take-off speed {speed:.4g} m/s; nothing returned: try another "
            "<mesh> or more <max_iterations>"  # (no wall time: the report's text reproduces)
        )
    return _result(params, model, solution, stats)


def _pose(problem: Any, model: Any, params: Parameters) -> None:
    """Model, time, state and control bounds, and the goal (module docstring)."""
    osim = osim_module()
    from mtc_mujoco.core.geometry import free_start
    from mtc_mujoco.core.muscle_law import HillMuscle

    problem.setModelAsCopy(model)
    problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(*FINAL_TIME_S))
    start = free_start(params)
    initial = {"toe_plantarflexion/value": start.foot_angle_rad,
               "toe_plantarflexion/speed": start.foot_rate_rad_per_s,
               "junction_tx/value": start.junction_xz_m[0],
               "junction_ty/value": start.junction_xz_m[1],
               "junction_tx/speed": start.junction_velocity_xz_m_per_s[0],
               "junction_ty/speed": start.junction_velocity_xz_m_per_s[1]}
    for key, (low, high) in state_bounds(params).items():
        name, kind = key.split("/")
        path = f"{coordinate_path(name)}/{kind}"
        args = [osim.MocoBounds(low, high)]
        if key in initial:
            args.append(osim.MocoInitialBounds(initial[key]))
        if key == "toe_plantarflexion/value":
            if len(args) == 1:
                args.append(osim.MocoInitialBounds(low, high))
            args.append(osim.MocoFinalBounds(params.plantarflexion_limit_rad))
        problem.setStateInfo(path, *args)
    a_min = params.hill_minimum_activation
    problem.setStateInfo(f"{MUSCLE_PATH}/activation", osim.MocoBounds(a_min, 1.0),
                         osim.MocoInitialBounds(float(HillMuscle(params).holding_activation())))
    problem.setControlInfo(MUSCLE_PATH, osim.MocoBounds(a_min, 1.0))
    bound = multiplier_bound_N(params)
    problem.setMultiplierBounds(osim.MocoBounds(-bound, bound))
    goal = osim.MocoFinalOutputGoal("takeoff_speed", -1.0)  # weight -1: maximise
    goal.setOutputPath(SPEED_OUTPUT)
    goal.setOutputIndex(SPEED_INDEX)
    problem.addGoal(goal)


def configure_solver(solver: Any, mesh: int, max_iterations: int) -> None:
    """Moco's CasADi solver: the mesh, transcription, constraint method, tolerances, quiet."""
    solver.set_num_mesh_intervals(mesh)
    solver.set_transcription_scheme(TRANSCRIPTION)
    solver.set_kinematic_constraint_method(KINEMATIC_CONSTRAINT_METHOD)
    solver.set_multibody_dynamics_mode(MULTIBODY_DYNAMICS_MODE)
    solver.set_enforce_constraint_derivatives(True)  # Posa2016 requires it
    solver.set_optim_convergence_tolerance(TOLERANCE)
    solver.set_optim_constraint_tolerance(TOLERANCE)
    solver.set_optim_max_iterations(max_iterations)
    solver.set_parallel(0)  # one thread: the solve shares the machine
    solver.set_verbosity(0)
    solver.set_optim_ipopt_print_level(0)


def _guess(solver: Any, params: Parameters) -> Any:
    """The forward OpenSim run at maximal excitation, to its take-off, on the guess's times:
    coordinates, their speeds (the samples' gradient), the activation; u = 1."""
    from mtc_mujoco.engines.simulate import simulate

    run = simulate("free", "opensim", params=replace(params, hill_activation="maximal"),
                   hill_curves=params.hill_curves)
    ts, t_f = run.timeseries, run.summary.get("takeoff_event_time_s")
    if t_f is None or not np.isfinite(t_f):
        raise RunFailure("the maximal-excitation forward run, the Moco guess, does not take "
                         "off; bring the parameters you set nearer the defaults")
    guess = solver.createGuess()
    t = np.linspace(0.0, float(t_f), guess.getNumTimes())
    guess.setTime(t)
    for name, column in GUESS_COLUMNS.items():
        rate = np.gradient(ts[column], ts["time_s"])
        guess.setState(f"{coordinate_path(name)}/value", np.interp(t, ts["time_s"], ts[column]))
        guess.setState(f"{coordinate_path(name)}/speed", np.interp(t, ts["time_s"], rate))
    guess.setState(f"{MUSCLE_PATH}/activation", np.interp(t, ts["time_s"], ts["activation"]))
    guess.setControl(MUSCLE_PATH, np.ones_like(t))
    return guess


def _result(params: Parameters, model: Any, solution: Any,
            stats: MocoSolverStats) -> MocoJump:
    """The summary and time series of a converged solution, measured on the model through the
    OpenSim engine's `measure` (tendon force, toe reaction) at every time of the solution."""
    from mtc_mujoco.engines.opensim.engine import Handles, measure

    handles = Handles.of(model, params, "free")
    states = solution.exportToStatesTrajectory(model)
    rows = []
    for k in range(states.getSize()):
        state = states.get(k)
        model.realizeAcceleration(state)
        rows.append(measure(handles, state))
    ts = {key: np.array([row[key] for row in rows]) for key in (
        "time_s", "activation", "foot_angle_rad", "body_height_m", "body_velocity_m_per_s",
        "tendon_force_N", "toe_reaction_force_N")}
    ts["excitation"] = np.asarray(solution.getControlMat(MUSCLE_PATH), dtype=float).ravel()
    v, g = float(ts["body_velocity_m_per_s"][-1]), params.gravity_m_per_s2
    flight = max(v, 0.0) ** 2 / (2.0 * g)
    return MocoJump(
        takeoff_time_s=float(solution.getFinalTime()), takeoff_velocity_m_per_s=v,
        jump_height_m=flight,
        body_rise_peak_m=body_top_m(ts["body_height_m"], flight),
        peak_tendon_force_N=float(np.max(ts["tendon_force_N"])),
        least_toe_reaction_N=float(np.min(ts["toe_reaction_force_N"])),
        objective=float(solution.getObjective()), solver_stats=stats, timeseries=ts)
