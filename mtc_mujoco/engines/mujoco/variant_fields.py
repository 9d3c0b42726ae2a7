"""A variant's geometry, masses, inertias and tendon springs as model-field arrays: the numbers
`model.build_spec` sets, computed for a batch in numpy (the operations of a one-by-one write,
so the same bits) and written by `variants.apply_batch` into copies of the structure's template.

Each function fills (B, ...) arrays of a dict of model fields from (B,) columns of numbers
(`model._variant_scalars`); the ids come from a `ModelIndex`.
"""

from __future__ import annotations

import numpy as np

from mtc_mujoco.engines.mujoco.quiet import mujoco

BODY_MASS_ABOVE_KNEE_M = 0.08  # where the body's sphere is drawn above the knee
SHAFT_BOTTOM_M = 0.02  # the tibia_shaft capsule starts this far above the ankle (MJCF fromto)


class ModelIndex:
    """Ids of everything `apply_parameters` writes, looked up once per template."""

    # the geoms' (g_), bodies' (b_) and sites' (s_) ids, set by name below
    g_foot_plate: int
    g_tibia_shaft: int
    g_knee_arm: int
    g_body_mass: int
    g_ankle_slot_pin: int
    g_junction_bead: int
    b_foot: int
    b_tibia: int
    b_ankle_slot: int
    b_junction: int
    s_ankle: int
    s_heel: int
    s_knee: int

    def __init__(self, model: mujoco.MjModel) -> None:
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
        # The Achilles tendon and, with the Thelen law, its spline's other pieces, in knot order.
        names = [model.tendon(i).name for i in range(model.ntendon)]
        count = 1 + sum(name.startswith("achilles_spline_") for name in names)
        self.t_achilles_pieces = (self.t_achilles,) + tuple(
            model.tendon(f"achilles_spline_{k}").id for k in range(1, count))
        self.actuator = model.actuator("contractile_element").id
        self.key = model.key("start").id
        self._geom_size = model.geom_size.copy()  # sphere radii: no variant changes them
        self.sensor = {
            model.sensor(i).name: int(model.sensor_adr[i]) for i in range(model.nsensor)
        }
        # Each position's jointpos sensor, in qpos order (None if a joint has none): the
        # positions at t_k are then sensor rows, with no state recorded at every step.
        joints = {int(model.sensor_objid[i]): int(model.sensor_adr[i])
                  for i in range(model.nsensor)
                  if model.sensor_type[i] == mujoco.mjtSensor.mjSENS_JOINTPOS}
        ok = model.nq == model.njnt and all(j in joints for j in range(model.njnt))
        self.qpos_sensors = (np.array([joints[j] for j in sorted(range(model.njnt),
                                                              key=lambda j: model.jnt_qposadr[j])],
                                      dtype=np.intp)
                             if ok else None)

    def radius(self, geom: int) -> float:
        """A geom's first size [m] (a sphere's radius), as every variant has it."""
        return self._geom_size[geom, 0]


def _box_inertia(mass: np.ndarray, half: np.ndarray) -> np.ndarray:
    # The compiler's box: I_x = m (b^2 + c^2) / 3 with half-sizes (a, b, c); (B,) masses and
    # (B, 3) half-sizes give (B, 3).
    a, b, c = half[:, 0], half[:, 1], half[:, 2]
    return np.stack([mass * (b * b + c * c) / 3, mass * (a * a + c * c) / 3,
                     mass * (a * a + b * b) / 3], axis=1)


def _sphere_inertia(mass: np.ndarray, radius: float) -> np.ndarray:
    i = 2 * mass * radius * radius / 5
    return np.stack([i, i, i], axis=1)


def write_body_fields(f: dict, ix: ModelIndex, v: dict, scenario: str) -> None:
    """The foot, the tibia, the junction and the tendons' springs (`build_spec`'s numbers)."""
    _write_foot(f, ix, v, scenario)
    _write_tibia(f, ix, v)
    _write_junction_and_tendons(f, ix, v)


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
    slack, x0 = v["tendon_slack_length_m"], v["x0"]
    # The junction bead on the line, the tendon stretched to carry F(0), in the frame of the
    # tibia it hangs from (at x = -l1): the heel's x, -l2, is -(l2 - l1) there.
    b = ix.b_junction
    f["body_pos"][:, b, 0] = -(v["toe_to_heel_m"] - v["toe_to_ankle_m"])
    f["body_pos"][:, b, 1] = 0.0
    f["body_pos"][:, b, 2] = slack + x0
    f["body_mass"][:, b] = v["bead_kg"]
    bead = ix.radius(ix.g_junction_bead)
    f["body_inertia"][:, b] = _sphere_inertia(v["bead_kg"], bead)
    # Tendons: MuJoCo 4 keeps the linear coefficient in tendon_stiffness and (x^2, x^3) in
    # tendon_stiffnesspoly (the Thelen spline: `write_thelen_fields`).
    t = ix.t_achilles
    if "polynomial" in v:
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
