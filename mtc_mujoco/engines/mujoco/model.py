"""The MuJoCo realisation: the MJCF in mjcf/ with mtc_mujoco.Parameters applied through MjSpec.

Scenarios:
  paper  the toe hinge carries the force plate's inertia (Table 1, 1e8) as armature, so the lever is
         held as in the paper's graph;
  free   no such inertia: the plate turns about the toe and the body may rise.

The muscle's drive (`core.drive`: Eq. 1, or a table) sets the start: the tendon's stretch
carrying F(0), the muscle spring's rest length, the keyframe's control and tendon rate, and the
actuator's control range (the drive's smallest to largest force).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.drive_checks import check_drive
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.core.run_options import SCENARIOS, check_choice
from mtc_mujoco.core.validation import ArgumentError, positive_seconds
from mtc_mujoco.engines.mujoco.mjcf_files import model_xml, scene_xml
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.mujoco.steps import default_timestep_s, junction_mass_kg
from mtc_mujoco.engines.mujoco.variant_fields import (
    BODY_MASS_ABOVE_KNEE_M,
)

# The toe hinge's range ends this far past the plantar-flexion limit: a free run stops at the
# first sample past the limit (take-off), about one step's rotation (< 0.01 rad) beyond it, so
# the joint limit never acts on a run and the results are those of an unlimited hinge; the
# viewer and MuJoCo's own viewer still stop the plate there.
HINGE_RANGE_MARGIN_RAD = 0.1


def initial_tendon_velocity_m_per_s(params: Parameters, drive: Drive = EQUATION_ONE) -> float:
    """The consistent tendon rate at t = 0, dx/dt = F'(0) / (g'(x0) + k_m) (closed form) under
    the drive; 0 for the Hill muscle, which starts isometric with the unit held (fibre
    velocity 0)."""
    from mtc_mujoco.core.tendon_law import tendon_law

    if params.muscle_model == "hill":
        return 0.0
    stiffness = float(tendon_law(params).stiffness(drive.start_elongation_m(params)))
    return float(drive.force_rate_N_per_s(params, 0.0)) / (
        stiffness + params.muscle_stiffness_N_per_m
    )


@functools.lru_cache(maxsize=2)
def _parsed(path: Path) -> mujoco.MjSpec:
    """The MJCF parsed once; build_spec edits a copy (parsing costs ~8x a copy)."""
    return mujoco.MjSpec.from_file(str(path))


def build_spec(
    scenario: str = "paper",
    params: Parameters | None = None,
    scene: bool = False,
    timestep_s: float | None = None,
    *,
    drive: object = None,
    **overrides: Any,
) -> mujoco.MjSpec:
    """The MJCF with every parameter-dependent value written in, as a `mujoco.MjSpec`.

    scenario: "paper" or "free"; params: a `Parameters` (default Table 1) changed by
    ``overrides`` (field=value); scene: the scene (floor, lights, cameras) around the
    mechanism; timestep_s: the step [s] (default the scenario's for this muscle model);
    drive: the muscle's drive, as `make_plan` takes it (default Eq. 1).
    """
    from mtc_mujoco.core.drive_files import read_drive

    check_choice("scenario", scenario, SCENARIOS)
    timestep_s = positive_seconds("timestep_s", timestep_s)  # None, or a finite step > 0
    if params is not None and not isinstance(params, Parameters):
        raise ArgumentError(f"<params> must be a Parameters, got {type(params).__name__}")
    params = (params or Parameters()).replace(**overrides)
    table = read_drive(drive)
    check_drive(table, params)
    return spec_for(params, scenario, scene, timestep_s, table)


def spec_for(
    params: Parameters, scenario: str, scene: bool = False, timestep_s: float | None = None,
    drive: Drive = EQUATION_ONE,
) -> mujoco.MjSpec:
    """`build_spec` for checked choices (a plan's): the MJCF with these numbers written in."""
    spec = _parsed(scene_xml() if scene else model_xml()).copy()
    write_spec(spec, params, scenario, timestep_s, drive)
    return spec


def write_spec(
    spec: mujoco.MjSpec, params: Parameters, scenario: str, timestep_s: float | None = None,
    drive: Drive = EQUATION_ONE,
) -> None:
    """Write every parameter-dependent value of `params` into a parsed MJCF's `spec` (in place):
    options, foot, tibia and junction, tendons, keyframe (and the Hill muscle)."""
    spec.option.gravity = [0.0, 0.0, -params.gravity_m_per_s2]
    if timestep_s is not None:
        spec.option.timestep = timestep_s
    else:
        spec.option.timestep = default_timestep_s(scenario, params)
    _set_foot(spec, params, scenario, drive)
    _set_tibia(spec, params, scenario, drive)
    _set_tendons(spec, params, drive)
    _set_keyframe(spec, params, scenario, drive)


def _set_foot(spec: mujoco.MjSpec, params: Parameters, scenario: str, drive: Drive) -> None:
    """Foot plate, ankle and heel sites [m], toe hinge and the actuator's control range [N]."""
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    # Foot plate from the heel (x = -l2) to the toe (x = 0).
    plate = spec.geom("foot_plate")
    plate.size = [l2 / 2.0, plate.size[1], plate.size[2]]
    plate.pos = [-l2 / 2.0, 0.0, 0.0]
    plate.mass = params.foot_mass_kg
    spec.site("ankle").pos = [-l1, 0.0, 0.0]
    spec.site("heel").pos = [-l2, 0.0, 0.0]
    hinge = spec.joint("toe_hinge")
    hinge.armature = params.force_plate_inertia_kg_m2 if scenario == "paper" else 0.0
    hinge.range = [
        -MAX_INITIAL_DORSIFLEXION_RAD,
        params.plantarflexion_limit_rad + HINGE_RANGE_MARGIN_RAD,
    ]
    # ctrl is the muscle's tension in newtons; Eq. 1 spans C - |A| >= 0 to C + |A|, a table
    # its spline's smallest to largest value (the Hill muscle's is set by `apply_hill`).
    if params.muscle_model != "hill":
        spec.actuator("contractile_element").ctrlrange = list(drive.force_range_N(params))


def _set_tibia(spec: mujoco.MjSpec, params: Parameters, scenario: str, drive: Drive) -> None:
    """Tibia, knee arm, body mass [kg], ankle slot pin and the junction at its start [m]."""
    l1, l2, shank = params.toe_to_ankle_m, params.toe_to_heel_m, params.shank_length_m
    arm = l2 - l1
    # Tibia at the ankle; the knee's muscle origin directly above the heel.
    spec.body("tibia").pos = [-l1, 0.0, 0.0]
    spec.geom("tibia_shaft").fromto = [0.0, 0.0, 0.02, 0.0, 0.0, shank]
    spec.geom("knee_arm").fromto = [0.0, 0.0, shank, -arm, 0.0, shank]
    body = spec.geom("body_mass")
    body.pos = [0.0, 0.0, shank + BODY_MASS_ABOVE_KNEE_M]
    body.mass = params.body_mass_kg
    spec.site("knee").pos = [-arm, 0.0, shank]
    spec.geom("ankle_slot_pin").mass = params.ankle_slot_mass_kg

    # Junction on the muscle-tendon line, the tendon stretched to carry F(0); it hangs from the
    # tibia (the MJCF: the muscle's ends on one branch), so its position is the tibia's frame's.
    x0 = drive.start_elongation_m(params)
    spec.body("junction").pos = [-arm, 0.0, params.tendon_slack_length_m + x0]
    spec.geom("junction_bead").mass = junction_mass_kg(params, scenario)


def _set_tendons(spec: mujoco.MjSpec, params: Parameters, drive: Drive) -> None:
    """The Achilles tendon's law (polynomial or Thelen spline) and the muscle's spring [N/m]."""
    from mtc_mujoco.core.tendon_law import ThelenTendon, tendon_law

    achilles = spec.tendon("achilles")
    if params.tendon_law == "thelen":
        from mtc_mujoco.engines.mujoco.thelen_spline import apply_thelen

        law = tendon_law(params)
        assert isinstance(law, ThelenTendon)  # tendon_law "thelen"
        apply_thelen(spec, law)
    else:
        achilles.stiffness = list(tendon_law(params).polynomial())
        achilles.springlength = [0.0, params.tendon_slack_length_m]  # dead band: slack below L0
    muscle = spec.tendon("muscle")
    muscle.stiffness = [params.muscle_stiffness_N_per_m, 0.0, 0.0]
    rest = drive.muscle_rest_length_m(params)
    muscle.springlength = [rest, rest]


def _set_keyframe(spec: mujoco.MjSpec, params: Parameters, scenario: str, drive: Drive) -> None:
    """The keyframe ``start`` (state and control at t = 0), and the Hill muscle if chosen."""
    key = spec.key("start")
    qvel = np.zeros(5)
    qvel[4] = initial_tendon_velocity_m_per_s(params, drive)  # junction_z
    key.qpos = np.zeros(5)
    key.qvel = qvel
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.mujoco.hill import apply_hill

        apply_hill(spec, params, scenario, drive)  # its control: the activation a(0)
    else:
        key.ctrl = [float(drive.force_N(params, 0.0))]
    if scenario == "free":
        key.qpos, key.qvel = free_keyframe(params, drive)


def free_keyframe(params: Parameters, drive: Drive = EQUATION_ONE) -> tuple[np.ndarray, np.ndarray]:
    """qpos, qvel of the free scenario's start (from rest, or a counter-movement).

    Joints: toe_hinge, tibia_slide, ankle_slot_x, junction_x, junction_z; the junction hangs
    from the tibia, so its sliders are measured in the tibia's frame from the body position
    (-(l2 - l1), L0 + x0(F(0))): its world height less the body's, its speed less the body's.
    """
    from mtc_mujoco.core.geometry import free_start

    start = free_start(params, drive)
    jx, jz = start.junction_xz_m
    vx, vz = start.junction_velocity_xz_m_per_s
    qpos = np.array(
        [
            start.foot_angle_rad,
            start.body_height_m,
            start.slot_x_m,
            jx + params.toe_to_heel_m,
            jz - (params.tendon_slack_length_m + drive.start_elongation_m(params))
            - start.body_height_m,
        ]
    )
    qvel = np.array(
        [
            start.foot_rate_rad_per_s,
            start.body_velocity_m_per_s,
            start.slot_rate_m_per_s,
            vx,
            vz - start.body_velocity_m_per_s,
        ]
    )
    return qpos, qvel


def build_model(
    scenario: str = "paper",
    params: Parameters | None = None,
    scene: bool = False,
    timestep_s: float | None = None,
    *,
    drive: object = None,
    **overrides: Any,
) -> mujoco.MjModel:
    """The compiled model of `build_spec` (the same arguments), a `mujoco.MjModel`."""
    return build_spec(scenario, params, scene, timestep_s, drive=drive, **overrides).compile()
