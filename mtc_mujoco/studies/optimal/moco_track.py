"""Tracking a recording with OpenSim Moco: the cross-check of `studies.optimal.track`.

The same problem on the package's OpenSim model (`moco_model.moco_model`, De Groote's curves): from
quiet standing at the recorded weight over the recording's fixed window, a
`MocoOutputTrackingGoal` on the vertical force of the toe hinge's reaction on the plate
(``reaction_on_child``, a SpatialVec: index 4, the force's y), divided by the window and
weighted by 1 / W^2, so that it is the mean squared residual in body weights, plus a
`MocoControlGoal` (the integral of u^2) of `options.TRACK_EFFORT_WEIGHT`: the package's goal.
The guess is the package's own tracking solution, its coordinates from the plate's angle (the
loop closure) and the junction on the heel-knee line. This module never imports casadi
(`core.isolation` runs the solve apart from it).
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.interrupts import interrupts_kept
from mtc_mujoco.core.isolation import run_apart
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.moco import configure_solver
from mtc_mujoco.studies.optimal.moco_model import (
    MUSCLE_PATH,
    check_activation_dynamics,
    coordinate_path,
    moco_model,
    multiplier_bound_N,
    osim_module,
    state_bounds,
)
from mtc_mujoco.studies.optimal.options import TRACK_EFFORT_WEIGHT

TOE_REACTION_OUTPUT = "/jointset/toe_hinge|reaction_on_child"
TOE_REACTION_INDEX = 4  # SpatialVec (moment, force): the force's y


@dataclass(frozen=True, kw_only=True)
class MocoTrack:
    """Moco's tracking solution: its status, iterations, wall time [s], the excitation and
    the toe's reaction [N] at its times [s]."""

    status: str
    iterations: int
    wall_time_s: float
    time_s: np.ndarray
    excitation: np.ndarray
    toe_reaction_N: np.ndarray


def track_moco(params: Parameters, time_s: np.ndarray, force_N: np.ndarray, weight_N: float,
               guess: dict[str, np.ndarray], mesh: int) -> MocoTrack:
    """Moco's solution of the tracking problem (module docstring) of the trace (``time_s``
    from the window's start, ``force_N``) on ``mesh`` Hermite-Simpson intervals, from the
    package's ``guess`` (its time series); RunFailure when Moco does not converge."""
    return run_apart("opensim", _track_here, params, time_s, force_N, weight_N, guess, mesh)


def _track_here(params: Parameters, time_s: np.ndarray, force_N: np.ndarray, weight_N: float,
                guess: dict[str, np.ndarray], mesh: int) -> MocoTrack:
    osim = osim_module()
    model = moco_model(params)
    check_activation_dynamics(model, params)
    study = osim.MocoStudy()
    study.setName("mtc_track")
    problem = study.updProblem()
    problem.setModelAsCopy(model)
    duration = float(time_s[-1])
    problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(duration))
    _states(osim, problem, params, guess)
    goal = osim.MocoOutputTrackingGoal("toe_reaction", 1.0 / weight_N**2)
    goal.setOutputPath(TOE_REACTION_OUTPUT)
    goal.setOutputIndex(TOE_REACTION_INDEX)
    goal.setExponent(2)  # the squared residual (Moco's default exponent 1 integrates it signed)
    trace = osim.PiecewiseLinearFunction()
    for t, f in zip(time_s, force_N, strict=True):
        trace.addPoint(float(t), float(f))
    goal.setTrackingFunction(trace)
    goal.setDivideByDuration(True)
    problem.addGoal(goal)
    problem.addGoal(osim.MocoControlGoal("effort", TRACK_EFFORT_WEIGHT))
    bound = multiplier_bound_N(params)
    problem.setMultiplierBounds(osim.MocoBounds(-bound, bound))
    solver = study.initCasADiSolver()
    configure_solver(solver, mesh, 1000)
    solver.setGuess(_guess(solver, params, guess))
    clock = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder, contextlib.chdir(folder), interrupts_kept():
        solution = study.solve()
    wall = time.perf_counter() - clock
    ok = bool(solution.success())
    solution.unseal()
    if not ok:
        raise RunFailure(f"Moco's tracking did not converge ({solution.getStatus()}) after "
                         f"{solution.getNumIterations()} iterations")
    return _result(osim, model, solution, wall)


def _states(osim: Any, problem: Any, params: Parameters, guess: dict[str, np.ndarray]) -> None:
    """The states' bounds (`moco_model.state_bounds`), the start from the guess's first values."""
    from mtc_mujoco.core.muscle_law import HillMuscle
    from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD

    start = guess_coordinates(params, guess)
    bounds = state_bounds(params)
    # the plate may turn below its start, down to -pi/4, as the package's problems let it
    bounds["toe_plantarflexion/value"] = (-MAX_INITIAL_DORSIFLEXION_RAD,
                                          params.plantarflexion_limit_rad)
    for key, (low, high) in bounds.items():
        name, kind = key.split("/")
        first = float(np.clip(start[f"{name}/{kind}"][0], low, high))
        problem.setStateInfo(f"{coordinate_path(name)}/{kind}", osim.MocoBounds(low, high),
                             osim.MocoInitialBounds(first))
    a_min = params.hill_minimum_activation
    problem.setStateInfo(f"{MUSCLE_PATH}/activation", osim.MocoBounds(a_min, 1.0),
                         osim.MocoInitialBounds(float(HillMuscle(params).holding_activation())))
    problem.setControlInfo(MUSCLE_PATH, osim.MocoBounds(a_min, 1.0))


def guess_coordinates(params: Parameters, guess: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The model's coordinates and speeds along the guess: the plate's angle, the body's height
    and the pin's travel from it (the loop closure), the junction on the heel-knee line at the
    tendon's slack length plus its elongation from the heel."""
    from mtc_mujoco.core.geometry import heel, knee

    t, theta = guess["time_s"], guess["foot_angle_rad"]
    l1 = params.toe_to_ankle_m
    c = np.array(heel(params, theta), dtype=float)
    k = np.array(knee(params, theta), dtype=float)
    line = k - c
    along = (params.tendon_slack_length_m + guess["tendon_elongation_m"]) / np.hypot(*line)
    junction = c + along * line
    values = {"toe_plantarflexion": theta, "tibia_ty": l1 * np.sin(theta),
              "ankle_slot_tx": l1 * (1.0 - np.cos(theta)), "junction_tx": junction[0],
              "junction_ty": junction[1]}
    out = {}
    for name, value in values.items():
        out[f"{name}/value"] = value
        out[f"{name}/speed"] = np.gradient(value, t)
    return out


def _guess(solver: Any, params: Parameters, guess: dict[str, np.ndarray]) -> Any:
    """The package's solution on Moco's guess times."""
    moco_guess = solver.createGuess()
    t = np.linspace(0.0, float(guess["time_s"][-1]), moco_guess.getNumTimes())
    moco_guess.setTime(t)
    for key, value in guess_coordinates(params, guess).items():
        name, kind = key.split("/")
        moco_guess.setState(f"{coordinate_path(name)}/{kind}", np.interp(t, guess["time_s"], value))
    moco_guess.setState(f"{MUSCLE_PATH}/activation",
                        np.interp(t, guess["time_s"], guess["activation"]))
    moco_guess.setControl(MUSCLE_PATH, np.interp(t, guess["time_s"], guess["excitation"]))
    return moco_guess


def _result(osim: Any, model: Any, solution: Any, wall: float) -> MocoTrack:
    """The solution's excitation, and the toe's reaction (the toe hinge's vertical reaction on
    the plate, as the OpenSim engine measures it) at its times."""
    states = solution.exportToStatesTrajectory(model)
    joint = model.getJointSet().get("toe_hinge")
    reaction = []
    for k in range(states.getSize()):
        state = states.get(k)
        model.realizeAcceleration(state)
        reaction.append(float(joint.calcReactionOnChildExpressedInGround(state).get(1).get(1)))
    return MocoTrack(status=str(solution.getStatus()),
                     iterations=int(solution.getNumIterations()), wall_time_s=wall,
                     time_s=np.asarray(solution.getTimeMat(), dtype=float).ravel(),
                     excitation=np.asarray(solution.getControlMat(MUSCLE_PATH),
                                           dtype=float).ravel(),
                     toe_reaction_N=np.asarray(reaction))
