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

import copy
import functools
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.drive_checks import check_drive
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.run_options import SCENARIOS, check_choice
from mtc_mujoco.core.validation import ArgumentError, positive_seconds
from mtc_mujoco.engines.mujoco.hill import HILL_DYNAMICS_FIELDS, HILL_FIELDS, write_hill_fields
from mtc_mujoco.engines.mujoco.mjcf_files import model_xml, scene_xml
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.mujoco.steps import default_timestep_s, junction_mass_kg
from mtc_mujoco.engines.mujoco.structure import (
    Structure,
    batch_structure,
    representative,
    structure,
)
from mtc_mujoco.engines.mujoco.thelen_spline import write_thelen_fields
from mtc_mujoco.engines.mujoco.variant_fields import (
    BODY_MASS_ABOVE_KNEE_M,
    ModelIndex,
    write_body_fields,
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


# --------------------------------------------------------------------------------------------
# Variants without a compile: the numbers of `build_spec` written into a copy of one model
# --------------------------------------------------------------------------------------------
# A few choices change the model's structure (`structure`: the Hill muscle's actuator types and
# activation state, the Thelen tendon's spline pieces); the other fields are numbers only. A
# variant is its structure's template with its numbers rewritten and the position-dependent
# constants recomputed by `mj_setConst`. Every model field then equals the spec compile's bit
# for bit (`tests/engines/test_mujoco_batch.py` holds `diff_models` to it) except stat.center /
# extent / meansize, which only place the renderer's camera. A copy and this write cost ~0.3-0.5 ms
# against ~0.8-1 ms for a compile; a pool of copies rewritten in place costs ~0.05 ms a variant
# for Eq. 1, ~0.1 ms for the Thelen tendon (+0.3 ms a new strain's fit), ~0.19 ms for the Hill
# muscle (its curves, evaluated for the activation at t = 0).


@functools.lru_cache(maxsize=16)
def template(key: Structure, scene: bool = False) -> mujoco.MjModel:
    """The structure compiled once at its representative parameters; never mutated (copy it)."""
    if not isinstance(key, tuple):
        raise ArgumentError(f"<key> must be a Structure (structure(params, scenario)), got {key!r}")
    key = Structure(*key)
    return build_model(key.scenario, representative(key), scene=scene)


@functools.lru_cache(maxsize=16)
def model_index(key: Structure, scene: bool = False) -> ModelIndex:
    """Ids of the named geoms, bodies, sites, joints, tendons and sensors of a structure's model."""
    return ModelIndex(template(key, scene))


# The model arrays `apply_batch` writes, whole rows (a field's other entries keep the template's
# values, which no variant of the structure changes); the Hill muscle's beyond these.
WRITTEN_FIELDS = (
    "geom_size", "geom_pos", "body_mass", "body_ipos", "body_inertia", "body_pos", "site_pos",
    "dof_armature", "tendon_stiffness", "tendon_stiffnesspoly", "tendon_lengthspring",
    "key_qpos", "key_qvel", "key_ctrl", "actuator_ctrlrange",
)


def written_fields(key: Structure) -> tuple[str, ...]:
    """The model arrays `apply_batch` writes into a copy of this structure's template."""
    if key.muscle_model != "hill":
        return WRITTEN_FIELDS
    return WRITTEN_FIELDS + HILL_FIELDS + (HILL_DYNAMICS_FIELDS if key.activation_dynamics else ())


def apply_parameters(model: mujoco.MjModel, data: mujoco.MjData, plan: RunPlan) -> None:
    """Write what `spec_for(plan.params, plan.scenario, timestep_s=plan.timestep_s).compile()`
    would hold into `model`.

    `model` is a copy of `template(structure(plan.params, plan.scenario))` (any earlier
    variant's numbers are overwritten); `data` any MjData of that structure, used as scratch by
    `mj_setConst`.
    """
    apply_batch([model], data, [plan])


def apply_batch(models: list[mujoco.MjModel], data: mujoco.MjData, plans: list[RunPlan]) -> None:
    """`apply_parameters` for each (model, plan) pair: every written field's values for all
    the variants computed at once in numpy (the operations of a one-by-one write, so the same
    bits), then one whole-row write per field and model, `mj_setConst`, and the statistics.
    The plans share one scenario and `structure` (ValueError if not), the models its
    template's copies."""
    if not plans:
        return
    scenario = plans[0].scenario
    if any(plan.scenario != scenario for plan in plans):
        raise ValueError("apply_batch writes variants of one scenario; batch them apart")
    params_list = [plan.params for plan in plans]
    drives = [plan.drive for plan in plans]
    key = batch_structure(params_list, scenario)
    ix, base = model_index(key), template(key)
    fields = {name: np.array([getattr(base, name)] * len(models)) for name in written_fields(key)}
    scalars = _variant_scalars(params_list, scenario, key, drives)
    write_body_fields(fields, ix, scalars, scenario)
    _write_keyframe(fields, ix, params_list, scalars, key, drives)
    if key.thelen_tendon:
        write_thelen_fields(fields, ix, scalars["laws"])
    if key.muscle_model == "hill":
        write_hill_fields(fields, ix, params_list, scenario, drives)
    _check_copies(models, data, base)
    rows = [(name, list(values)) for name, values in fields.items()]  # each variant's row
    for i, (m, plan) in enumerate(zip(models, plans, strict=True)):
        opt = m.opt
        opt.gravity[:] = (0.0, 0.0, -plan.params.gravity_m_per_s2)
        opt.timestep = plan.timestep_s
        for name, values in rows:
            getattr(m, name)[:] = values[i]
        mujoco.mj_setConst(m, data)
        # mj_setConst leaves mjStatistic alone: the compiler's meaninertia (trace of M(qpos0) /
        # nv, which scales the constraint solver's tolerance) and meanmass are rewritten here
        # (np.sum's own reduction, without its wrapper).
        stat = m.stat
        stat.meaninertia = float(np.add.reduce(m.dof_M0)) / m.nv
        stat.meanmass = float(np.add.reduce(m.body_mass[1:])) / (m.nbody - 1)


def _check_copies(models: list[mujoco.MjModel], data: mujoco.MjData,
                  base: mujoco.MjModel) -> None:
    # Every model a copy of the structure's template (a Hill variant written into an Eq. 1 copy
    # would keep the force actuator's gain type) and the scratch data of its sizes (mj_setConst
    # does not check them): refused before any write, not silently rewritten.
    signature = _signature(base)
    if any(_signature(m) != signature for m in models) or (
            data.ten_length.shape[0], data.act.shape[0]) != (base.ntendon, base.na):
        raise ValueError("apply_batch: the models must be copies of the variants' structure's "
                         "template (`template(structure(params, scenario))`), data of its size")


def _signature(model: mujoco.MjModel) -> tuple:
    return model.na, model.ntendon, model.actuator_gaintype.tobytes()


def _variant_scalars(params_list: list[Parameters], scenario: str, key: Structure,
                     drives: list[Drive]) -> dict[str, Any]:
    """(B,) arrays of the numbers the writes use: lengths [m], masses [kg], the tendon law's
    polynomial (not the Thelen law's: its spline is written apart) and the stretch x0 [m]
    carrying the drive's F(0)."""
    from mtc_mujoco.core.tendon_law import tendon_law

    laws = [tendon_law(p) for p in params_list]
    x0 = [law.elongation(d.start_force_N(p))
          for law, p, d in zip(laws, params_list, drives, strict=True)]
    column: dict[str, Any] = {  # the arrays, and the laws
        name: np.array([getattr(p, name) for p in params_list], dtype=float)
        for name in ("toe_to_ankle_m", "toe_to_heel_m", "shank_length_m", "foot_mass_kg",
                     "body_mass_kg", "ankle_slot_mass_kg", "force_plate_inertia_kg_m2",
                     "tendon_slack_length_m", "muscle_stiffness_N_per_m")
    }
    column["bead_kg"] = np.array([junction_mass_kg(p, scenario) for p in params_list], dtype=float)
    column["x0"] = np.array(x0, dtype=float)  # Drive.start_elongation_m, once
    if not key.thelen_tendon:
        column["polynomial"] = np.array([law.polynomial() for law in laws], dtype=float)  # (B, 3)
    column["laws"] = laws
    return column


def _write_keyframe(f: dict, ix: ModelIndex, params_list: list[Parameters], v: dict,
                    key: Structure, drives: list[Drive]) -> None:
    """The keyframe ``start`` (state and control at t = 0) and the control range [N] (the
    drive's; the Hill muscle's are written over them by `write_hill_fields`)."""
    k, hill = ix.key, key.muscle_model == "hill"
    for i, (params, law, drive) in enumerate(zip(params_list, v["laws"], drives, strict=True)):
        if key.scenario == "free":
            f["key_qpos"][i, k], f["key_qvel"][i, k] = free_keyframe(params, drive)
        else:
            f["key_qpos"][i, k] = 0.0
            f["key_qvel"][i, k] = 0.0
            if not hill:  # junction_z: initial_tendon_velocity_m_per_s (law and x0 above)
                f["key_qvel"][i, k, 4] = float(drive.force_rate_N_per_s(params, 0.0)) / (
                    float(law.stiffness(v["x0"][i])) + params.muscle_stiffness_N_per_m
                )
        if not hill:
            f["key_ctrl"][i, k, 0] = float(drive.force_N(params, 0.0))
            f["actuator_ctrlrange"][i, ix.actuator] = drive.force_range_N(params)


def variant_model(plan: RunPlan) -> mujoco.MjModel:
    """A new model for one plan: a copy of its structure's template with its numbers written
    in (its parameters and step)."""
    key = structure(plan.params, plan.scenario)
    model = copy.copy(template(key))
    apply_parameters(model, _scratch_data(key), plan)
    return model


@functools.lru_cache(maxsize=16)
def _scratch_data(key: Structure) -> mujoco.MjData:
    # mj_setConst's workspace; its contents are never read. One per structure (not thread-safe:
    # the sweep's threads each keep their own, see mtc_mujoco.engines.mujoco.batch).
    return mujoco.MjData(template(key))


def model_arrays(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    """Every numeric array of a model and of its opt and stat structs, by name."""
    out = {}
    for owner, prefix in ((model, ""), (model.opt, "opt."), (model.stat, "stat.")):
        for name in dir(owner):
            if name.startswith("_"):
                continue
            try:
                value = getattr(owner, name)
            except Exception:  # noqa: BLE001 - some attributes refuse to be read
                continue
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                value = np.asarray(value)
            if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
                out[prefix + name] = value
    return out


def diff_models(a: mujoco.MjModel, b: mujoco.MjModel) -> dict[str, float]:
    """Fields in which two models differ: name -> largest |a - b| / max |b| (inf: other shape)."""
    fields_a, fields_b = model_arrays(a), model_arrays(b)
    out = {}
    for name, x in fields_a.items():
        y = fields_b.get(name)
        if y is None or x.shape != y.shape:
            out[name] = float("inf")
        elif x.size and not np.array_equal(x, y):
            scale = max(float(np.max(np.abs(y))), 1e-300)
            out[name] = float(np.max(np.abs(x.astype(float) - y.astype(float)))) / scale
    return out
