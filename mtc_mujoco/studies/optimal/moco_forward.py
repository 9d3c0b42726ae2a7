"""The Moco problem's baselines run forward: its own model at u = 1 (the bound its optimum must
reach, by OpenSim's integrator) and the OpenSim engine's maximal-excitation run (the package's
activation dynamics), each where opensim can load (`core.isolation`)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.isolation import run_apart
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.moco import MIN_MESH_INTERVALS, check_moco_problem, moco_params
from mtc_mujoco.studies.optimal.moco_model import (
    MUSCLE_PATH,
    check_activation_dynamics,
    moco_model,
    osim_module,
)

# The forward run's output grid [s] and the window it may take to reach take-off [s]
FORWARD_STEP_S = 1e-4
FORWARD_WINDOW_S = 0.5


def maximal_excitation_forward(params: Parameters | None = None) -> dict[str, float]:
    """The Moco problem's model (`moco_model`: the bead, De Groote's activation dynamics) run
    forward by OpenSim's integrator (`engines.opensim.engine.run_rows`) at u = 1 from t = 0, to
    the plate's plantar-flexion limit: a feasible control of the problem, the bound its optimum
    must reach. Returns takeoff_time_s and takeoff_velocity_m_per_s, interpolated linearly to
    the limit's crossing between the last two samples (`FORWARD_STEP_S` apart)."""
    params = moco_params() if params is None else params
    check_moco_problem(params, MIN_MESH_INTERVALS)
    return run_apart("opensim", _forward_here, params)


def _forward_here(params: Parameters) -> dict[str, float]:
    """`maximal_excitation_forward` in this process."""
    osim = osim_module()
    from mtc_mujoco.core.run_options import time_grid
    from mtc_mujoco.engines.opensim import INTEGRATOR_ACCURACY
    from mtc_mujoco.engines.opensim.engine import Handles, run_rows

    model = moco_model(params)
    check_activation_dynamics(model, params)
    name = MUSCLE_PATH.rsplit("/", 1)[1]
    controller = osim.PrescribedController()
    controller.setName("maximal_excitation")
    controller.addActuator(osim.Muscle.safeDownCast(model.getForceSet().get(name)))
    controller.prescribeControlForActuator(name, osim.Constant(1.0))
    model.addController(controller)
    model.finalizeConnections()
    rows, takeoff = run_rows(Handles.of(model, params, "free"), "free",
                             time_grid(FORWARD_WINDOW_S, FORWARD_STEP_S), INTEGRATOR_ACCURACY)
    if takeoff.reason != "plantarflexion_limit":
        raise RunFailure(f"the maximal-excitation run of the Moco model ends by "
                         f"{takeoff.reason!r}, not at the plantar-flexion limit")
    before, after = rows[-2], rows[-1]
    limit = params.plantarflexion_limit_rad
    w = (limit - before["foot_angle_rad"]) / (after["foot_angle_rad"] - before["foot_angle_rad"])
    return {key: float(before[col] + w * (after[col] - before[col])) for key, col in (
        ("takeoff_time_s", "time_s"), ("takeoff_velocity_m_per_s", "body_velocity_m_per_s"))}


def engine_maximal_summary(params: Parameters) -> dict[str, Any]:
    """The OpenSim engine's free run of ``params`` at maximal excitation (the package's
    activation dynamics, De Groote's curves): its summary, run where opensim can load."""
    return run_apart("opensim", _engine_maximal_here, params)


def _engine_maximal_here(params: Parameters) -> dict[str, Any]:
    """`engine_maximal_summary` in this process."""
    from mtc_mujoco.engines.simulate import simulate

    return simulate("free", "opensim", params=replace(params, hill_activation="maximal"),
                    hill_curves="degroote2016").summary
