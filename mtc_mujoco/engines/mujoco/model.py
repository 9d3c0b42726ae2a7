"""The MuJoCo realisation: the MJCF in mjcf/ with mtc_mujoco.Parameters applied through MjSpec.

Scenarios:
  paper  the toe hinge carries the force plate's inertia (Table 1, 1e8) as armature, so the lever is
         held as in the paper's graph;
  free   no such inertia: the plate turns about the toe and the body may rise.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path

import mujoco
import numpy as np

from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.core.run_options import SCENARIOS, check_choice
from mtc_mujoco.core.validation import ArgumentError, positive_seconds
from mtc_mujoco.engines.mujoco.mjcf_files import model_xml, scene_xml
from mtc_mujoco.engines.mujoco.steps import default_timestep_s, junction_mass_kg


def needs_own_model(params: Parameters) -> bool:
    """True when a variant differs from the template in structure, not only in numbers (the
    Hill muscle's actuator types, the Thelen tendon's spline pieces): it runs on a model
    compiled from its own spec, not on a copy of the template (`variant_model`)."""
    return params.muscle_model != "eq1" or params.tendon_law == "thelen"


BODY_MASS_ABOVE_KNEE_M = 0.08  # where the body's sphere is drawn above the knee
# The toe hinge's range ends this far past the plantar-flexion limit: a free run stops at the
# first sample past the limit (take-off), about one step's rotation (< 0.01 rad) beyond it, so
# the joint limit never acts on a run and the results are those of an unlimited hinge; the
# viewer and MuJoCo's own viewer still stop the plate there.
HINGE_RANGE_MARGIN_RAD = 0.1


def initial_tendon_velocity_m_per_s(params: Parameters) -> float:
    """The consistent tendon rate at t = 0, dx/dt = F'(0) / (g'(x0) + k_m) (closed form); 0 for
    the Hill muscle, which starts isometric with the unit held (fibre velocity 0)."""
    from mtc_mujoco.core.tendon_law import tendon_law

    if params.muscle_model == "hill":
        return 0.0
    stiffness = float(tendon_law(params).stiffness(params.initial_elongation_m))
    return float(params.muscle_force_rate_N_per_s(0.0)) / (
        stiffness + params.muscle_stiffness_N_per_m
    )


@functools.lru_cache(maxsize=2)
def _parsed(path: Path) -> mujoco.MjSpec:
    """The MJCF parsed once; build_spec edits a copy (parsing costs ~8x a copy)."""
    return mujoco.MjSpec.from_file(str(path))


def build_spec(
    params: Parameters,
    scenario: str = "paper",
    scene: bool = False,
    timestep_s: float | None = None,
) -> mujoco.MjSpec:
    """Load the MJCF and write every parameter-dependent value into it."""
    check_choice("scenario", scenario, SCENARIOS)
    timestep_s = positive_seconds("timestep_s", timestep_s)  # None, or a finite step > 0
    if not isinstance(params, Parameters):
        raise ArgumentError(f"<params> must be a Parameters, got {type(params).__name__}")
    spec = _parsed(scene_xml() if scene else model_xml()).copy()
    spec.option.gravity = [0.0, 0.0, -params.gravity_m_per_s2]
    if timestep_s is not None:
        spec.option.timestep = timestep_s
    else:
        spec.option.timestep = default_timestep_s(scenario, params)
    _set_foot(spec, params, scenario)
    _set_tibia(spec, params, scenario)
    _set_tendons(spec, params)
    _set_keyframe(spec, params, scenario)
    return spec


def _set_foot(spec: mujoco.MjSpec, params: Parameters, scenario: str) -> None:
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
    # ctrl is the muscle's tension in newtons; Eq. 1 spans C - |A| >= 0 to C + |A|.
    offset, amplitude = params.force_offset_N, abs(params.force_amplitude_N)
    spec.actuator("contractile_element").ctrlrange = [offset - amplitude, offset + amplitude]


def _set_tibia(spec: mujoco.MjSpec, params: Parameters, scenario: str) -> None:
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

    # Junction on the muscle-tendon line, the tendon stretched to carry F(0).
    x0 = params.initial_elongation_m
    spec.body("junction").pos = [-l2, 0.0, params.tendon_slack_length_m + x0]
    spec.geom("junction_bead").mass = junction_mass_kg(params, scenario)


def _set_tendons(spec: mujoco.MjSpec, params: Parameters) -> None:
    """The Achilles tendon's law (polynomial or Thelen spline) and the muscle's spring [N/m]."""
    from mtc_mujoco.core.tendon_law import tendon_law

    achilles = spec.tendon("achilles")
    if params.tendon_law == "thelen":
        from mtc_mujoco.engines.mujoco.thelen_spline import apply_thelen

        apply_thelen(spec, tendon_law(params))
    else:
        achilles.stiffness = list(tendon_law(params).polynomial())
        achilles.springlength = [0.0, params.tendon_slack_length_m]  # dead band: slack below L0
    muscle = spec.tendon("muscle")
    muscle.stiffness = [params.muscle_stiffness_N_per_m, 0.0, 0.0]
    rest = params.muscle_rest_length_m
    muscle.springlength = [rest, rest]


def _set_keyframe(spec: mujoco.MjSpec, params: Parameters, scenario: str) -> None:
    """The keyframe ``start`` (state and control at t = 0), and the Hill muscle if chosen."""
    key = spec.key("start")
    qvel = np.zeros(5)
    qvel[4] = initial_tendon_velocity_m_per_s(params)  # junction_z
    key.qpos = np.zeros(5)
    key.qvel = qvel
    key.ctrl = [float(params.muscle_force_N(0.0))]
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.mujoco.hill import apply_hill

        apply_hill(spec, params, scenario)
    if scenario == "free":
        key.qpos, key.qvel = free_keyframe(params)


def free_keyframe(params: Parameters) -> tuple[np.ndarray, np.ndarray]:
    """qpos, qvel of the free scenario's start (from rest, or a counter-movement).

    Joints: toe_hinge, tibia_slide, ankle_slot_x, junction_x, junction_z; the junction's
    sliders are measured from its body position (-l2, L0 + x0(F(0))).
    """
    from mtc_mujoco.core.geometry import free_start

    start = free_start(params)
    jx, jz = start.junction_xz_m
    vx, vz = start.junction_velocity_xz_m_per_s
    qpos = np.array(
        [
            start.foot_angle_rad,
            start.body_height_m,
            start.slot_x_m,
            jx + params.toe_to_heel_m,
            jz - (params.tendon_slack_length_m + params.initial_elongation_m),
        ]
    )
    qvel = np.array(
        [
            start.foot_rate_rad_per_s,
            start.body_velocity_m_per_s,
            start.slot_rate_m_per_s,
            vx,
            vz,
        ]
    )
    return qpos, qvel


def build_model(
    scenario: str = "paper",
    params: Parameters | None = None,
    scene: bool = False,
    timestep_s: float | None = None,
    **overrides,
) -> mujoco.MjModel:
    """The compiled model for a scenario; keyword overrides are Parameters fields."""
    if params is not None and not isinstance(params, Parameters):
        raise ArgumentError(f"<params> must be a Parameters, got {type(params).__name__}")
    params = (params or Parameters()).replace(**overrides)
    return build_spec(params, scenario, scene=scene, timestep_s=timestep_s).compile()


# --------------------------------------------------------------------------------------------
# Variants without a compile: the numbers of `build_spec` written into a copy of one model
# --------------------------------------------------------------------------------------------
# No Parameters field changes the model's structure (bodies, joints, tendons, sensors and their
# addresses are fixed by the MJCF), so a variant is the template with its numbers rewritten and
# the position-dependent constants recomputed by `mj_setConst`. Every model field then equals the
# spec compile's bit for bit (`tests/test_mujoco_batch.py` holds `diff_models` to it) except
# stat.center / extent / meansize, which only place the renderer's camera. A copy and this write
# cost ~0.3 ms against ~0.7 ms for a compile; a pool of copies rewritten in place costs 0.05 ms.
SHAFT_BOTTOM_M = 0.02  # the tibia_shaft capsule starts this far above the ankle (MJCF fromto)


def structure(params: Parameters, scenario: str) -> tuple:
    """What fixes the compiled model's structure (TEMPORARY shim: default structure only)."""
    hill = params.muscle_model == "hill"
    return (scenario, params.muscle_model, params.hill_activation if hill else None,
            params.tendon_law == "thelen")


@functools.lru_cache(maxsize=4)
def template(scenario="paper", scene: bool = False) -> mujoco.MjModel:
    if isinstance(scenario, tuple):
        if scenario[1:] != ("eq1", None, False):
            raise NotImplementedError(scenario)
        scenario = scenario[0]
    """The scenario's structure compiled once at the defaults; never mutated (copy it)."""
    return build_model(scenario, scene=scene)


class ModelIndex:
    """Ids of everything `apply_parameters` writes, looked up once per template."""

    def __init__(self, model: mujoco.MjModel):
        for name in ("foot_plate", "tibia_shaft", "knee_arm", "body_mass", "ankle_slot_pin",
                     "junction_bead"):
            setattr(self, "g_" + name, model.geom(name).id)
        for name in ("foot", "tibia", "ankle_slot", "junction"):
            setattr(self, "b_" + name, model.body(name).id)
        for name in ("ankle", "heel", "knee"):
            setattr(self, "s_" + name, model.site(name).id)
        self.dof_toe = int(model.jnt_dofadr[model.joint("toe_hinge").id])
        self.t_achilles = model.tendon("achilles").id
        self.t_muscle = model.tendon("muscle").id
        self.key = model.key("start").id
        self._geom_size = model.geom_size.copy()  # sphere radii: no variant changes them
        self.sensor = {
            model.sensor(i).name: int(model.sensor_adr[i]) for i in range(model.nsensor)
        }

    def radius(self, geom: int) -> float:
        """A geom's first size [m] (a sphere's radius), as every variant has it."""
        return self._geom_size[geom, 0]


@functools.lru_cache(maxsize=4)
def model_index(scenario="paper", scene: bool = False) -> ModelIndex:
    """Ids of the named geoms, bodies, sites, joints, tendons and sensors of a scenario's model."""
    return ModelIndex(template(scenario, scene))


def _box_inertia(mass: np.ndarray, half: np.ndarray) -> np.ndarray:
    # The compiler's box: I_x = m (b^2 + c^2) / 3 with half-sizes (a, b, c); (B,) masses and
    # (B, 3) half-sizes give (B, 3).
    a, b, c = half[:, 0], half[:, 1], half[:, 2]
    return np.stack([mass * (b * b + c * c) / 3, mass * (a * a + c * c) / 3,
                     mass * (a * a + b * b) / 3], axis=1)


def _sphere_inertia(mass: np.ndarray, radius: float) -> np.ndarray:
    i = 2 * mass * radius * radius / 5
    return np.stack([i, i, i], axis=1)


# The model arrays `apply_batch` writes, whole rows (a field's other entries keep the template's
# values, which no variant changes).
WRITTEN_FIELDS = (
    "geom_size", "geom_pos", "body_mass", "body_ipos", "body_inertia", "body_pos", "site_pos",
    "dof_armature", "tendon_stiffness", "tendon_stiffnesspoly", "tendon_lengthspring",
    "key_qpos", "key_qvel", "key_ctrl", "actuator_ctrlrange",
)


def apply_parameters(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    params: Parameters,
    scenario: str = "paper",
    timestep_s: float | None = None,
) -> None:
    """Write what `build_spec(params, scenario, timestep_s).compile()` would hold into `model`.

    `model` is a copy of `template(scenario)` (any earlier variant's numbers are overwritten);
    `data` any MjData of the same structure, used as scratch by `mj_setConst`.
    """
    apply_batch([model], data, [params], scenario, timestep_s)


def apply_batch(models, data: mujoco.MjData, params_list, scenario: str = "paper",
                timestep_s: float | None = None) -> None:
    """`apply_parameters` for each (model, params) pair: every written field's values for all
    the variants computed at once in numpy (the operations of a one-by-one write, so the same
    bits), then one whole-row write per field and model, `mj_setConst`, and the statistics."""
    ix, base = model_index(scenario), template(scenario)
    fields = {name: np.array([getattr(base, name)] * len(models)) for name in WRITTEN_FIELDS}
    scalars = _variant_scalars(params_list, scenario)
    _write_foot(fields, ix, scalars, scenario)
    _write_tibia(fields, ix, scalars)
    _write_junction_and_tendons(fields, ix, scalars)
    _write_keyframe(fields, ix, params_list, scalars, scenario)
    for i, (m, params) in enumerate(zip(models, params_list, strict=True)):
        m.opt.gravity[:] = (0.0, 0.0, -params.gravity_m_per_s2)
        m.opt.timestep = default_timestep_s(scenario, params) if timestep_s is None else timestep_s
        for name, values in fields.items():
            getattr(m, name)[:] = values[i]
        mujoco.mj_setConst(m, data)
        # mj_setConst leaves mjStatistic alone: the compiler's meaninertia (trace of M(qpos0) /
        # nv, which scales the constraint solver's tolerance) and meanmass are rewritten here.
        m.stat.meaninertia = float(np.sum(m.dof_M0)) / m.nv
        m.stat.meanmass = float(np.sum(m.body_mass[1:])) / (m.nbody - 1)


def _variant_scalars(params_list, scenario: str) -> dict[str, np.ndarray]:
    """(B,) arrays of the numbers the writes use: lengths [m], masses [kg], the tendon law's
    polynomial and the stretch x0 [m] carrying F(0)."""
    from mtc_mujoco.core.tendon_law import tendon_law

    laws = [tendon_law(p) for p in params_list]
    x0 = [law.elongation(p.force_offset_N) for law, p in zip(laws, params_list, strict=True)]
    column = {
        name: np.array([getattr(p, name) for p in params_list], dtype=float)
        for name in ("toe_to_ankle_m", "toe_to_heel_m", "shank_length_m", "foot_mass_kg",
                     "body_mass_kg", "ankle_slot_mass_kg", "force_plate_inertia_kg_m2",
                     "tendon_slack_length_m", "muscle_stiffness_N_per_m")
    }
    column["bead_kg"] = np.array([junction_mass_kg(p, scenario) for p in params_list], dtype=float)
    column["x0"] = np.array(x0, dtype=float)  # Parameters.initial_elongation_m, once
    column["polynomial"] = np.array([law.polynomial() for law in laws], dtype=float)  # (B, 3)
    column["laws"] = laws
    return column


def _write_foot(f: dict, ix: ModelIndex, v: dict, scenario: str) -> None:
    """Foot plate size [m], mass [kg] and inertia [kg m^2], its sites and the hinge armature."""
    l1, l2 = v["toe_to_ankle_m"], v["toe_to_heel_m"]
    # The foot plate, a box from the heel to the toe and the foot's only massive geom.
    g, b = ix.g_foot_plate, ix.b_foot
    f["geom_size"][:, g, 0] = l2 / 2.0
    f["geom_pos"][:, g] = 0.0
    f["geom_pos"][:, g, 0] = -l2 / 2.0
    f["body_mass"][:, b] = v["foot_mass_kg"]
    f["body_ipos"][:, b] = f["geom_pos"][:, g]
    f["body_inertia"][:, b] = _box_inertia(v["foot_mass_kg"], f["geom_size"][:, g])
    for site, x in ((ix.s_ankle, -l1), (ix.s_heel, -l2)):
        f["site_pos"][:, site] = 0.0
        f["site_pos"][:, site, 0] = x
    paper = scenario == "paper"
    f["dof_armature"][:, ix.dof_toe] = v["force_plate_inertia_kg_m2"] if paper else 0.0


def _write_tibia(f: dict, ix: ModelIndex, v: dict) -> None:
    """Tibia, knee arm and body mass geometry [m], masses [kg] and inertias [kg m^2]."""
    l1, l2, shank = v["toe_to_ankle_m"], v["toe_to_heel_m"], v["shank_length_m"]
    arm = l2 - l1
    # The tibia: fromto capsules become a centre and a half-length (their axes do not turn).
    for array, index, xyz in (
        ("body_pos", ix.b_tibia, (-l1, 0.0, 0.0)),
        ("geom_pos", ix.g_tibia_shaft, (0.0, 0.0, (SHAFT_BOTTOM_M + shank) / 2.0)),
        ("geom_pos", ix.g_knee_arm, (-arm / 2.0, 0.0, shank)),
        ("geom_pos", ix.g_body_mass, (0.0, 0.0, shank + BODY_MASS_ABOVE_KNEE_M)),
        ("site_pos", ix.s_knee, (-arm, 0.0, shank)),
    ):
        for axis, value in enumerate(xyz):
            f[array][:, index, axis] = value
    f["geom_size"][:, ix.g_tibia_shaft, 1] = (shank - SHAFT_BOTTOM_M) / 2.0
    f["geom_size"][:, ix.g_knee_arm, 1] = arm / 2.0
    g, b = ix.g_body_mass, ix.b_tibia
    f["body_mass"][:, b] = v["body_mass_kg"]
    f["body_ipos"][:, b] = f["geom_pos"][:, g]
    radius = ix.radius(g)
    f["body_inertia"][:, b] = _sphere_inertia(v["body_mass_kg"], radius)
    b = ix.b_ankle_slot
    f["body_mass"][:, b] = v["ankle_slot_mass_kg"]
    pin = ix.radius(ix.g_ankle_slot_pin)
    f["body_inertia"][:, b] = _sphere_inertia(v["ankle_slot_mass_kg"], pin)


def _write_junction_and_tendons(f: dict, ix: ModelIndex, v: dict) -> None:
    """Junction bead position [m], mass [kg] and inertia; the Achilles polynomial [N/m, N/m^2,
    N/m^3] and dead band [m], the muscle's spring [N/m] and rest length [m]."""
    l2, slack, x0 = v["toe_to_heel_m"], v["tendon_slack_length_m"], v["x0"]
    # The junction bead on the line, the tendon stretched to carry F(0).
    b = ix.b_junction
    f["body_pos"][:, b, 0] = -l2
    f["body_pos"][:, b, 1] = 0.0
    f["body_pos"][:, b, 2] = slack + x0
    f["body_mass"][:, b] = v["bead_kg"]
    bead = ix.radius(ix.g_junction_bead)
    f["body_inertia"][:, b] = _sphere_inertia(v["bead_kg"], bead)
    # Tendons: MuJoCo 4 keeps the linear coefficient in tendon_stiffness and (x^2, x^3) in
    # tendon_stiffnesspoly.
    t = ix.t_achilles
    f["tendon_stiffness"][:, t] = v["polynomial"][:, 0]
    f["tendon_stiffnesspoly"][:, t] = v["polynomial"][:, 1:]
    f["tendon_lengthspring"][:, t, 0] = 0.0
    f["tendon_lengthspring"][:, t, 1] = slack
    t = ix.t_muscle
    f["tendon_stiffness"][:, t] = v["muscle_stiffness_N_per_m"]
    f["tendon_stiffnesspoly"][:, t] = 0.0
    rest = v["shank_length_m"] - slack - x0  # Parameters.muscle_rest_length_m
    f["tendon_lengthspring"][:, t, 0] = rest
    f["tendon_lengthspring"][:, t, 1] = rest


def _write_keyframe(f: dict, ix: ModelIndex, params_list, v: dict, scenario: str) -> None:
    """The keyframe ``start`` (state and control at t = 0) and the control range [N]."""
    k = ix.key
    for i, (params, law) in enumerate(zip(params_list, v["laws"], strict=True)):
        if scenario == "free":
            f["key_qpos"][i, k], f["key_qvel"][i, k] = free_keyframe(params)
        else:
            f["key_qpos"][i, k] = 0.0
            f["key_qvel"][i, k] = 0.0
            # junction_z: initial_tendon_velocity_m_per_s, with the law and x0 above
            f["key_qvel"][i, k, 4] = float(params.muscle_force_rate_N_per_s(0.0)) / (
                float(law.stiffness(v["x0"][i])) + params.muscle_stiffness_N_per_m
            )
        f["key_ctrl"][i, k, 0] = float(params.muscle_force_N(0.0))
        offset, amplitude = params.force_offset_N, abs(params.force_amplitude_N)
        f["actuator_ctrlrange"][i, 0] = (offset - amplitude, offset + amplitude)


def variant_model(
    params: Parameters, scenario: str = "paper", timestep_s: float | None = None
) -> mujoco.MjModel:
    """A new model for one variant: a copy of the template with its numbers written in."""
    check_choice("scenario", scenario, SCENARIOS)
    model = copy.copy(template(scenario))
    apply_parameters(model, _scratch_data(scenario), params, scenario, timestep_s)
    return model


@functools.lru_cache(maxsize=4)
def _scratch_data(scenario: str) -> mujoco.MjData:
    # mj_setConst's workspace; its contents are never read. One per scenario (not thread-safe:
    # the sweep's threads each keep their own, see mtc_mujoco.engines.mujoco.batch).
    return mujoco.MjData(template(scenario))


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
