"""The exported model's plantar-flexion limit and its coordinates' ranges.

The package's free runs end when the plate reaches the plantar-flexion limit
(`plantarflexion_limit_rad`, `core.takeoff`). The exported model (`model.write_osim`) carries that
limit as OpenSim's CoordinateLimitForce `plantarflexion_limit` on `toe_plantarflexion`, so a
forward run in OpenSim stops the plate there: a linear stop K = 2 E / delta^2 that takes up the
design energy E = W * DESIGN_JUMP_HEIGHT_M within LIMIT_PENETRATION_RAD, critically damped for the
body's inertia about the toe at the limit, ramped in over LIMIT_TRANSITION_DEG, and the same stop
at -MAX_INITIAL_DORSIFLEXION_RAD. Inside the range the force is exactly zero, so a run of the
exported model is the engine's up to the limit; the engine's own model leaves it out. The
coordinates' ranges (`coordinate_ranges`, the GUI's sliders, not enforced) are those the
mechanism reaches over the plate's range. The numbers: the docs' OpenSim model page.
"""

from __future__ import annotations

import math

from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.engines.opensim.quiet import osim

LIMIT_NAME = "plantarflexion_limit"
LIMIT_COORDINATE = "toe_plantarflexion"
# The stop's design: half the 0.1 degree a forward run may pass the limit by, at the kinetic
# energy of a 0.5 m jump, several times the package's jumps (the docs' OpenSim page measures
# the penetrations they give).
LIMIT_PENETRATION_RAD = math.radians(0.05)
DESIGN_JUMP_HEIGHT_M = 0.5
LIMIT_TRANSITION_DEG = 0.01
# The bead between the tendon and the muscle lies on the heel-knee line to within its inertia's
# offset (tens of micrometres); its ranges are the line's box widened by this much.
BEAD_RANGE_MARGIN_M = 0.01


def limit_stiffness_Nm_per_rad(params: Parameters) -> float:
    """The stop's stiffness [N m/rad]: the design energy taken up within the penetration."""
    energy_J = params.body_weight_N * DESIGN_JUMP_HEIGHT_M
    return 2.0 * energy_J / LIMIT_PENETRATION_RAD**2


def limit_damping_Nms_per_rad(params: Parameters) -> float:
    """The stop's damping [N m s/rad]: critical for the body's inertia about the toe at the
    limit."""
    lever_m = params.toe_to_ankle_m * math.cos(params.plantarflexion_limit_rad)
    inertia = params.body_mass_kg * lever_m**2
    return 2.0 * math.sqrt(limit_stiffness_Nm_per_rad(params) * inertia)


def add_plantarflexion_limit(model: osim.Model, params: Parameters) -> osim.CoordinateLimitForce:
    """Add the CoordinateLimitForce `plantarflexion_limit` (see the module) to ``model``.

    OpenSim's rotational coordinate limits are in degrees, its stiffness and damping per degree
    (it converts them to radians when the model is connected)."""
    per_degree = math.pi / 180.0
    stiffness = limit_stiffness_Nm_per_rad(params) * per_degree
    force = osim.CoordinateLimitForce(
        LIMIT_COORDINATE,
        math.degrees(params.plantarflexion_limit_rad),
        stiffness,
        -math.degrees(MAX_INITIAL_DORSIFLEXION_RAD),
        stiffness,
        limit_damping_Nms_per_rad(params) * per_degree,
        LIMIT_TRANSITION_DEG,
        False,  # no dissipated-energy state: the model's states stay the engine's
    )
    force.setName(LIMIT_NAME)
    model.addForce(force)
    return force


def coordinate_ranges(params: Parameters) -> dict[str, tuple[float, float]]:
    """Each coordinate's [min, max] (rad, m) over the plate's range, from
    -MAX_INITIAL_DORSIFLEXION_RAD to the plantar-flexion limit, with the loop closed: the
    body's height l1 sin(theta), the pin's travel l1 (1 - cos(theta)), and the bead between the
    heel (-l2 cos(theta), l2 sin(theta)) and the knee (-l2, shank + l1 sin(theta))."""
    low, high = -MAX_INITIAL_DORSIFLEXION_RAD, params.plantarflexion_limit_rad
    l1, l2, shank = params.toe_to_ankle_m, params.toe_to_heel_m, params.shank_length_m
    widest = max(-low, high)
    margin = BEAD_RANGE_MARGIN_M
    return {
        LIMIT_COORDINATE: (low, high),
        "tibia_ty": (l1 * math.sin(low), l1 * math.sin(high)),
        "ankle_slot_tx": (0.0, l1 * (1.0 - math.cos(widest))),
        "junction_tx": (-l2 - margin, -l2 * math.cos(widest) + margin),
        "junction_ty": (l2 * math.sin(low) - margin, shank + l1 * math.sin(high) + margin),
    }
