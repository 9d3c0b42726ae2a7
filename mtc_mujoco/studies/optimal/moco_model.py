"""The package's free OpenSim model as Moco solves it: its muscle under Moco's control with De
Groote's activation dynamics and the package's time constants (`moco_model`), the check that
OpenSim evaluates those dynamics as stated (`check_activation_dynamics`), and the bounds on the
problem's states and the loop closure's multipliers. Importing it does not import opensim."""

from __future__ import annotations

from typing import Any

import numpy as np

from mtc_mujoco.core.errors import MissingDependency, RunFailure
from mtc_mujoco.core.parameters import Parameters

# De Groote's tanh steepness between activation and deactivation: OpenSim's recommended value
# (its DeGrooteFregly2016Muscle logs that the property's default, 0.1, gives activation times
# inconsistent with the time constants, and recommends 10).
ACTIVATION_SMOOTHING = 10.0
MUSCLE_PATH = "/forceset/triceps_surae"
JOINT_OF = {"toe_plantarflexion": "toe_hinge", "tibia_ty": "tibia_slide",
            "ankle_slot_tx": "ankle_slot", "junction_tx": "junction_txty",
            "junction_ty": "junction_txty"}


def osim_module() -> Any:
    """The `opensim` module (`engines.opensim.quiet`); MissingDependency naming the extra
    where it is not installed."""
    try:
        from mtc_mujoco.engines.opensim.quiet import osim
    except ModuleNotFoundError:
        raise MissingDependency(
            "the Moco optimum needs opensim; install the optional extra: pip install "
            "'mtc_mujoco[opensim]'"
        ) from None
    return osim


def moco_model(params: Parameters) -> Any:
    """The package's free OpenSim model with Moco in control of the muscle: its
    PrescribedController removed, the muscle's activation dynamics on (De Groote's, with the
    package's time constants, `ACTIVATION_SMOOTHING`, default activation a0) and its control
    bounded to [hill_minimum_activation, 1]."""
    osim = osim_module()
    from mtc_mujoco.core.muscle_law import HillMuscle
    from mtc_mujoco.engines.opensim.model import build_model

    model = build_model(params, "free")
    model.updControllerSet().clearAndDestroy()
    muscle = osim.DeGrooteFregly2016Muscle.safeDownCast(
        model.updForceSet().get(MUSCLE_PATH.rsplit("/", 1)[1]))
    muscle.set_ignore_activation_dynamics(False)
    muscle.set_activation_time_constant(params.hill_activation_time_constant_s)
    muscle.set_deactivation_time_constant(params.hill_deactivation_time_constant_s)
    muscle.set_activation_dynamics_smoothing(ACTIVATION_SMOOTHING)
    muscle.set_default_activation(float(HillMuscle(params).holding_activation()))
    muscle.setMinControl(params.hill_minimum_activation)
    muscle.setMaxControl(1.0)
    model.finalizeConnections()
    model.initSystem()
    return model


def degroote_activation_rate(params: Parameters, excitation: float, activation: float) -> float:
    """De Groote's activation dynamics da/dt [1/s] with the package's time constants: the
    package's rates (tau_act (0.5 + 1.5 a) rising, tau_deact / (0.5 + 1.5 a) falling), blended
    by f = tanh(`ACTIVATION_SMOOTHING` (u - a)) / 2 where the package switches by a step."""
    u, a = float(excitation), float(activation)
    f = 0.5 * np.tanh(ACTIVATION_SMOOTHING * (u - a))
    factor = 0.5 + 1.5 * a
    rate = ((f + 0.5) / (params.hill_activation_time_constant_s * factor)
            + (0.5 - f) * factor / params.hill_deactivation_time_constant_s)
    return float(rate * (u - a))


# (u, a) where `check_activation_dynamics` compares: rising, falling, and near u = a
ACTIVATION_PROBES = ((1.0, 0.2), (0.05, 0.6), (0.5, 0.45))


def check_activation_dynamics(model: Any, params: Parameters) -> None:
    """Refuse (RunFailure) a model whose muscle does not follow `degroote_activation_rate`
    (to 1e-9 relative): OpenSim 4.6's DeGrooteFregly2016Muscle keeps the time constants and
    smoothing of the first such muscle whose activation dynamics a process evaluates (in
    function-level statics), so a second solve with other constants in the same process
    would silently use the first one's."""
    osim = osim_module()
    muscle = osim.DeGrooteFregly2016Muscle.safeDownCast(
        model.getForceSet().get(MUSCLE_PATH.rsplit("/", 1)[1]))
    state = model.initSystem()
    for u, a in ACTIVATION_PROBES:
        muscle.setActivation(state, a)
        model.realizeVelocity(state)
        controls = osim.Vector(model.getNumControls(), 0.0)
        controls.set(0, u)
        model.setControls(state, controls)
        model.realizeAcceleration(state)
        got = float(muscle.getStateVariableDerivativeValue(state, "activation"))
        want = degroote_activation_rate(params, u, a)
        if abs(got - want) > 1e-9 * abs(want):
            raise RunFailure(
                f"OpenSim's muscle gives da/dt = {got:.6g}/s at u = {u}, a = {a} where its time "
                f"constants give {want:.6g}/s: this process already ran a De Groote muscle "
                "with other activation time constants (OpenSim 4.6 keeps the first's); solve "
                "in a fresh process (<fresh_process>)"
            )


def coordinate_path(name: str) -> str:
    """The model path of coordinate ``name`` (its joint's folder)."""
    return f"/jointset/{JOINT_OF[name]}/{name}"


def state_bounds(params: Parameters) -> dict[str, tuple[float, float]]:
    """Loose bounds on every coordinate value and speed (m, rad, m/s, rad/s), wide of any
    state a take-off reaches (the forward runs'), so that none is active at the optimum."""
    from mtc_mujoco.core.geometry import free_start

    start, l1 = free_start(params), params.toe_to_ankle_m
    bounds = {
        "toe_plantarflexion/value": (start.foot_angle_rad, params.plantarflexion_limit_rad),
        "toe_plantarflexion/speed": (-10.0, 50.0),
        "tibia_ty/value": (-l1, l1),
        "tibia_ty/speed": (-5.0, 10.0),
        "ankle_slot_tx/value": (-l1, l1),
        "ankle_slot_tx/speed": (-10.0, 10.0),
    }
    for i, name in enumerate(("junction_tx", "junction_ty")):
        x0 = start.junction_xz_m[i]
        bounds[f"{name}/value"] = (x0 - params.shank_length_m, x0 + params.shank_length_m)
        bounds[f"{name}/speed"] = (-20.0, 20.0)
    return bounds


def multiplier_bound_N(params: Parameters) -> float:
    """The bound on the loop closure's multipliers (its force on the ankle, N): twice the lever
    ratio l2 / l1 times F_max, wide of any ankle force the muscle can cause (the plate balances
    the tendon's pull at the heel against the ankle, and the line force stays below De Groote's
    eccentric force-velocity peak, 1.8 cos(alpha) F_max < 2 F_max). Moco's default bound,
    1000 N, is below the ankle's force at the forward runs' peak (about l2 / l1 times the
    2.9 kN tendon force): with it IPOPT did not converge in 300 iterations."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    lever = params.toe_to_heel_m / params.toe_to_ankle_m
    return 2.0 * lever * HillMuscle(params).F_max_N
