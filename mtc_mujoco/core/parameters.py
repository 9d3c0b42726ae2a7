"""Table 1 and Eq. 1 of the paper as one frozen, validated dataclass.

Sign convention used throughout the package: the muscle force F(t) and the tendon force are
tensions, positive when pulling. The paper writes Eq. 1 with A = C = -1300 N because its 20-sim
graph takes muscle tension as negative; as a tension magnitude F(t) = 1300 + 1300 sin(5.5 t).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass

from numpy.typing import ArrayLike

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.activation import HILL_ACTIVATIONS, OPENSIM_MINIMUM_ACTIVATION
from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.choices import HILL_CURVES, MUSCLE_MODELS, TENDON_LAWS  # defined there
from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_ELONGATION_M, PAPER_PEAK_TENDON_FORCE_N
from mtc_mujoco.core.scale import UNBOUNDED, refuse_scale, scale_bounds
from mtc_mujoco.core.validation import ArgumentError, real_number

# Fields that take names, not numbers, and their choices.
CHOICE_FIELDS = {
    "tendon_law": TENDON_LAWS,
    "muscle_model": MUSCLE_MODELS,
    "hill_activation": HILL_ACTIVATIONS,
    "hill_curves": HILL_CURVES,
}

# The quadratic law F = k2 x^2 is calibrated on the paper's own peak pair (2600 N at 25.8 mm):
# k2 = 2600 / 0.0258^2 (docs/model/closed-form.md).
CALIBRATED_K2_N_PER_M2 = PAPER_PEAK_TENDON_FORCE_N / PAPER_PEAK_TENDON_ELONGATION_M**2

# Gravity when neither the body weight nor gravity is given: the paper's Table 1 pairs the 40 kg
# body (I) with a 400 N weight (Se), i.e. W = m g with g = 10 m/s^2.
TABLE_1_GRAVITY_M_PER_S2 = 10.0
# Weight and gravity both given must satisfy W = m g to this relative tolerance: far above the
# rounding of m = W / g and back (a few 1e-16, e.g. a sweep's load W / g or a CSV round trip),
# far below any physical difference.
WEIGHT_CONSISTENCY_RELATIVE = 1e-12
# The two fields that follow the mass when not given (None): at most one of them is free.
_FOLLOWING_FIELDS = ("body_weight_N", "gravity_m_per_s2")

# Normal active ankle plantar-flexion range, 0-50 degrees (American Academy of Orthopaedic
# Surgeons, "Joint Motion: Method of Measuring and Recording", 1965; Norkin & White,
# "Measurement of Joint Motion", 0-50 deg). With the tibia held vertical the plate angle is the
# ankle's plantar-flexion angle, so this bounds the free reading's stance phase.
DEFAULT_PLANTARFLEXION_LIMIT_RAD = math.radians(50.0)
# Counter-movement starts are accepted down to 45 degrees of dorsiflexion of the plate.
MAX_INITIAL_DORSIFLEXION_RAD = math.pi / 4
# The `--counter-movement` start: plate dorsiflexed by 0.17 rad (about 10 degrees) and the body
# moving down at 0.3 m/s. Illustrative values: the experiment's counter-movement kinematics are
# not given in the paper or in the abstract of Kawakami et al. (2002).
COUNTER_MOVEMENT_START = {"initial_foot_angle_rad": -0.17, "initial_body_velocity_m_per_s": -0.3}


# The junction bead of each scenario is its own field (see Parameters); the other scenario's is
# not read, so setting it is refused rather than silently ignored.
JUNCTION_MASS_FIELD = {"paper": "paper_junction_mass_kg", "free": "junction_mass_kg"}


def junction_field(scenario: str, muscle_model: str = "eq1") -> str:
    """The Parameters field holding the junction bead's mass in this scenario's MuJoCo model:
    the paper scenario's own heavier bead for Eq. 1 (the bead study), the 0.05 kg bead of the
    free scenario and of the Hill muscle (the bead its comparison holds at)."""
    if scenario == "paper" and muscle_model != "hill":
        return JUNCTION_MASS_FIELD["paper"]
    return JUNCTION_MASS_FIELD["free"]


def check_scenario_fields(scenario: str, names: Iterable[str],
                          muscle_model: str | None = "eq1") -> None:
    """Refuse a junction-bead field that this scenario (and muscle model) does not use;
    muscle_model None (swept) checks nothing."""
    if muscle_model is None or scenario not in JUNCTION_MASS_FIELD:
        return
    mine = junction_field(scenario, muscle_model)
    for field_name in JUNCTION_MASS_FIELD.values():
        if field_name in names and field_name != mine:
            raise ArgumentError(
                f"{field_name} is not read by the {scenario} scenario with muscle_model "
                f"{muscle_model!r}; its junction bead is {mine}"
            )


POSITIVE_FIELDS = frozenset(
    {
        "toe_to_ankle_m",
        "toe_to_heel_m",
        "body_weight_N",
        "body_mass_kg",
        "gravity_m_per_s2",
        "force_plate_inertia_kg_m2",
        "muscle_compliance_m_per_N",
        "tendon_compliance_m_per_N",
        "tendon_quadratic_stiffness_N_per_m2",
        "force_offset_N",
        "force_frequency_rad_per_s",
        "shank_length_m",
        "tendon_slack_length_m",
        "foot_mass_kg",
        "junction_mass_kg",
        "paper_junction_mass_kg",
        "ankle_slot_mass_kg",
        "plantarflexion_limit_rad",
        "hill_max_isometric_force_N",
        "hill_optimal_fibre_length_m",
        "hill_max_contraction_velocity_per_s",
        "hill_passive_strain",
        "hill_start_fibre_length_per_optimal",
        "hill_activation_time_constant_s",
        "hill_deactivation_time_constant_s",
        "thelen_strain_at_max_force",
        "thelen_max_force_N",
    }
)


@dataclass(frozen=True)
class Parameters:
    """Inputs of the model in SI units; defaults are the paper's Table 1 and Eq. 1.

    Fields marked "MuJoCo geometry" are not in the paper: the bond graph needs no lengths other
    than the lever arms, but a MuJoCo model needs bodies with mass and a tendon with a rest length.
    They are chosen so that they do not change the paper reading's results (docs/model/mujoco.md).

    The body weight follows the mass: W = m g, with g = TABLE_1_GRAVITY_M_PER_S2 (10 m/s^2, Table
    1's 400 N for 40 kg) unless body_weight_N or gravity_m_per_s2 is given. Given only the weight,
    g = W / m; given both, they must satisfy W = m g. The resolved floats are stored in both
    fields; which of them was given is kept (not a field) so that `replace` lets the other one
    follow a new mass: ``Parameters().replace(body_mass_kg=60).body_weight_N == 600.0``.
    """

    # --- Table 1 -----------------------------------------------------------------------------
    toe_to_ankle_m: float = 0.15  # l1, TF = 1/l1 = 6.7
    toe_to_heel_m: float = 0.20  # l2, TF = 1/l2 = 5.0
    # Se acting at the knee; None: m g (400 N). Both of these are floats on every instance
    # (`__post_init__` resolves W = m g); None is only the "not given" of the constructor.
    body_weight_N: float = None  # type: ignore[assignment]
    body_mass_kg: float = 40.0  # I (weight)
    # None: W / m if the weight is given, else TABLE_1_GRAVITY_M_PER_S2 (10 m/s^2)
    gravity_m_per_s2: float = None  # type: ignore[assignment]
    force_plate_inertia_kg_m2: float = 1.0e8  # I (force plate), "the earth mass", on the rotation
    muscle_compliance_m_per_N: float = 0.1  # C (muscle), parallel elastic element
    tendon_compliance_m_per_N: float = 3.0e-6  # C (tendon), used by the linear law
    # --- tendon law ----------------------------------------------------------------------------
    tendon_law: str = "quadratic"
    tendon_quadratic_stiffness_N_per_m2: float = CALIBRATED_K2_N_PER_M2
    # --- Eq. 1, as tension: F = force_offset_N + force_amplitude_N * sin(omega t) --------------
    force_offset_N: float = 1300.0
    force_amplitude_N: float = 1300.0
    force_frequency_rad_per_s: float = 5.5
    # --- MuJoCo geometry (not in the paper) ----------------------------------------------------
    shank_length_m: float = 0.42  # ankle to knee
    tendon_slack_length_m: float = 0.25  # Achilles tendon rest length (no force below it)
    foot_mass_kg: float = 0.1  # the paper's plate is massless; MuJoCo bodies need mass
    # The muscle-tendon junction body (a massless node in the paper's graph). Its mass sets the
    # model's stiffest mode and so MuJoCo's step (`mtc-mujoco bead-study`,
    # docs/model/mujoco.md); the default differs by scenario and each scenario has its own field:
    #   junction_mass_kg: the free scenario (MuJoCo and the free graph, which carries the bead);
    #   paper_junction_mass_kg: the paper scenario (MuJoCo only), chosen by the bead study as the
    #   heaviest candidate whose bead-caused deviations stay within half of every tolerance of
    #   the MuJoCo comparison, so the paper scenario steps at 2.5 ms (229 steps, not 715).
    junction_mass_kg: float = 0.05
    paper_junction_mass_kg: float = 0.5
    # The ankle pin that slides in the tibia's horizontal slot. Its mass sets how stiff MuJoCo's
    # soft loop closure is (constraint regularisation scales with the lightest body's inverse
    # weight), so it is not made lighter than this.
    ankle_slot_mass_kg: float = 0.5
    plantarflexion_limit_rad: float = DEFAULT_PLANTARFLEXION_LIMIT_RAD
    # --- free scenario start (counter-movement option; not in the paper) -----------------------
    # Plate angle at t = 0 (negative = dorsiflexed, heel below the toe) and the body's vertical
    # speed at t = 0 (negative = moving down). 0 and 0 is the start from rest; the start is made
    # kinematically consistent from them (see mtc_mujoco.core.geometry.free_start).
    initial_foot_angle_rad: float = 0.0
    initial_body_velocity_m_per_s: float = 0.0
    # --- muscle model: Eq. 1 (the paper's force source, default) or a Hill-type muscle --------
    # Hill values: the triceps surae of Rajagopal et al. (2016), lumped (core/muscle_law.py).
    muscle_model: str = "eq1"
    hill_max_isometric_force_N: float = muscle_law.LUMPED["F_max_N"]  # 10885.4 N
    hill_optimal_fibre_length_m: float = muscle_law.LUMPED["optimal_fibre_length_m"]  # 0.04814
    # in optimal fibre lengths per second (Rajagopal 2016: 10)
    hill_max_contraction_velocity_per_s: float = (
        muscle_law.RAJAGOPAL_2016_MAX_CONTRACTION_VELOCITY_PER_S
    )
    hill_pennation_rad: float = muscle_law.LUMPED["pennation_rad"]  # 0.3111 rad, 17.8 deg
    hill_passive_strain: float = muscle_law.MILLARD_2012_PASSIVE_STRAIN  # FP = 1 at 1 + 0.7
    hill_fvmax: float = muscle_law.MILLARD_2012_ECCENTRIC_MULTIPLIER  # 1.4
    hill_lmin: float = muscle_law.MUJOCO_LMIN
    hill_lmax: float = muscle_law.MUJOCO_LMAX
    hill_start_fibre_length_per_optimal: float = 1.0  # fibre length at t = 0 / l_opt
    # "derived": a(t) from Eq. 1; "dynamics": that a(t) as the excitation of first-order
    # dynamics; "excitation": a step excitation u(t) (the three fields below); "maximal": u = 1
    # (core/activation.py). Every mode starts at the activation that holds F(0).
    hill_activation: str = "derived"
    hill_activation_time_constant_s: float = muscle_law.MUJOCO_TAU_ACTIVATION_S
    hill_deactivation_time_constant_s: float = muscle_law.MUJOCO_TAU_DEACTIVATION_S
    hill_minimum_activation: float = OPENSIM_MINIMUM_ACTIVATION  # the excitation's floor
    hill_excitation: float = 1.0  # u from the onset on (hill_activation "excitation")
    hill_excitation_initial: float = 0.0  # u before the onset
    hill_excitation_onset_s: float = 0.0
    # the curve set: "mujoco" (MuJoCo's piecewise quadratics, with hill_lmin, hill_lmax and
    # hill_fvmax) or "degroote2016" (De Groote et al. 2016, OpenSim's DeGrooteFregly2016Muscle)
    hill_curves: str = "mujoco"
    # --- Thelen (2003) tendon law (tendon_law = "thelen"): strain at thelen_max_force_N --------
    # OpenSim's default strain at maximal isometric force, 0.049 (Rajagopal 2016 tendons);
    # the normalising force defaults to the lumped triceps surae's F_max.
    thelen_strain_at_max_force: float = 0.049
    thelen_max_force_N: float = muscle_law.LUMPED["F_max_N"]

    def __post_init__(self) -> None:
        self._check(_field_names())

    def _check(self, names: Iterable[str]) -> None:
        """Check and normalise the fields ``names`` one by one (in declaration order), then
        the relations between all of them (W = m g, the Hill muscle, the levers, Eq. 1, the
        ranges): `replace` checks only the fields it changed, the others were when made."""
        for name in names:
            self._check_field(name)
        self._resolve_weight()
        values = self.__dict__
        for name, given in zip(_FOLLOWING_FIELDS, self.given_weight(), strict=True):
            low, high = _scale_bounds()[name]
            if not given and not low <= values[name] <= high:
                refuse_scale(name, values[name], (low, high), "W = m g: change the mass or gravity")
        self._check_hill()
        self._check_relations()

    def _check_field(self, name: str) -> None:
        """Check and normalise one field: a choice among its names, or a real number (stored
        as a float) within its range."""
        value = self.__dict__[name]
        if name in CHOICE_FIELDS:
            if value not in CHOICE_FIELDS[name]:
                raise ArgumentError(
                    f"{name} must be one of {', '.join(CHOICE_FIELDS[name])}, got {value!r}"
                )
            return
        # Any real number type (numpy scalars, ints, fractions) is stored as a float, so
        # equal parameter sets compare and hash equal; the rest is refused naming the field.
        # (A finite float is kept as it is: a sweep builds thousands of these.)
        if type(value) is not float or not math.isfinite(value):
            if value is None and name in _FOLLOWING_FIELDS:
                return  # resolved by _resolve_weight
            value = real_number(name, value)
            object.__setattr__(self, name, value)
        if name in POSITIVE_FIELDS and value <= 0:
            raise ArgumentError(f"{name} must be > 0, got {value!r}")
        low, high = _scale_bounds().get(name, UNBOUNDED)
        if not low <= value <= high:
            refuse_scale(name, value, (low, high))

    def _check_relations(self) -> None:
        """The relations between fields: the levers, Eq. 1's amplitude, the plate's range, the
        muscle's rest length."""
        if self.toe_to_heel_m <= self.toe_to_ankle_m:
            raise ArgumentError(
                "toe_to_heel_m must be greater than toe_to_ankle_m (the heel lies beyond the "
                f"ankle), got {self.toe_to_heel_m} <= {self.toe_to_ankle_m}"
            )
        if self.force_amplitude_N < 0.0:
            raise ArgumentError(
                f"force_amplitude_N must be >= 0, got {self.force_amplitude_N} (a negative "
                "amplitude is the same sine half a period on: shift the window instead)"
            )
        if self.plantarflexion_limit_rad >= math.pi / 2:
            raise ArgumentError(
                f"plantarflexion_limit_rad must be < pi/2, got {self.plantarflexion_limit_rad}"
            )
        if (
            not -MAX_INITIAL_DORSIFLEXION_RAD
            <= self.initial_foot_angle_rad
            < (self.plantarflexion_limit_rad)
        ):
            raise ArgumentError(
                "initial_foot_angle_rad must lie in [-pi/4, plantarflexion_limit_rad), got "
                f"{self.initial_foot_angle_rad}"
            )
        if self.muscle_rest_length_m <= 0:
            raise ArgumentError(
                "shank_length_m must exceed tendon_slack_length_m plus the tendon's initial "
                f"stretch ({self.tendon_slack_length_m + self.initial_elongation_m:.4f} m), "
                f"got {self.shank_length_m}"
            )

    @classmethod
    def preset(cls, name: str) -> Parameters:
        """The named parameter set ``name`` (`core.presets`: "paper", the defaults, "in-vivo");
        an unknown name is refused in one line listing the presets."""
        from mtc_mujoco.core.presets import get_preset

        return cls().replace(**get_preset(name, cls()).assignments())

    def _resolve_weight(self) -> None:
        """W = m g: fill in whichever of body_weight_N and gravity_m_per_s2 is None, check both
        when both are given, and remember which were given (for `replace`)."""
        values = self.__dict__
        mass, weight, gravity = (
            values["body_mass_kg"], values["body_weight_N"], values["gravity_m_per_s2"]
        )
        given = (weight is not None, gravity is not None)
        if weight is None:
            if gravity is None:
                gravity = TABLE_1_GRAVITY_M_PER_S2
            weight = mass * gravity
            if not 0.0 < weight < math.inf:
                raise ArgumentError(
                    f"body_weight_N = body_mass_kg * gravity_m_per_s2 = {mass!r} * {gravity!r} "
                    f"= {weight!r} is not a positive finite weight; change the mass or gravity"
                )
        elif gravity is None:
            gravity = weight / mass
            if not 0.0 < gravity < math.inf:
                raise ArgumentError(
                    f"gravity_m_per_s2 = body_weight_N / body_mass_kg = {weight!r} / {mass!r} = "
                    f"{gravity!r} is not a positive finite gravity; change the weight or mass"
                )
        elif abs(weight - mass * gravity) > WEIGHT_CONSISTENCY_RELATIVE * weight:
            raise ArgumentError(
                f"body_weight_N = {weight:.15g} N is not body_mass_kg * gravity_m_per_s2 = "
                f"{mass:.15g} kg * {gravity:.15g} m/s^2 = {mass * gravity:.15g} N; give the "
                "weight or the gravity, not both, or make them agree"
            )
        values["body_weight_N"], values["gravity_m_per_s2"] = weight, gravity
        values["_weight_given"] = given

    def _check_hill(self) -> None:
        muscle_law.check_hill(self)
        # Eq. 1's activation within [0, 1] is checked with the run's drive (`core.drive`): an
        # activation table does not read Eq. 1.

    # --- derived quantities ------------------------------------------------------------------
    @property
    def muscle_stiffness_N_per_m(self) -> float:
        """1 / C_m: the muscle's series spring stiffness [N/m]."""
        return 1.0 / self.muscle_compliance_m_per_N

    @property
    def heel_arm_about_ankle_m(self) -> float:
        """l2 - l1: the heel's lever arm about the ankle [m]."""
        return self.toe_to_heel_m - self.toe_to_ankle_m

    @property
    def half_period_s(self) -> float:
        """pi / omega: the default window, from F(0) over the force peak back to F(0)."""
        return math.pi / self.force_frequency_rad_per_s

    @property
    def force_peak_time_s(self) -> float:
        """pi / (2 omega): time of Eq. 1's force peak [s]."""
        return math.pi / (2.0 * self.force_frequency_rad_per_s)

    @property
    def initial_elongation_m(self) -> Real:
        """Tendon stretch [m] that carries F(0) (muscle's parallel spring at rest at t = 0); a
        float, typed as the tendon laws' float-or-array result (kept as they return it, so the
        numbers keep their bits)."""
        from mtc_mujoco.core.tendon_law import tendon_law

        return tendon_law(self).elongation(self.force_offset_N)

    @property
    def muscle_rest_length_m(self) -> Real:
        """Muscle length at t = 0 in the MuJoCo geometry (knee above the heel, plate flat)."""
        return self.shank_length_m - self.tendon_slack_length_m - self.initial_elongation_m

    def muscle_force_N(self, t: ArrayLike) -> Real:
        """Eq. 1 as a tension [N] at times ``t`` [s]."""
        import numpy as np

        omega = self.force_frequency_rad_per_s
        return self.force_offset_N + self.force_amplitude_N * np.sin(omega * np.asarray(t))

    def muscle_force_rate_N_per_s(self, t: ArrayLike) -> Real:
        """dF/dt of Eq. 1 [N/s] at times ``t`` [s]."""
        import numpy as np

        omega = self.force_frequency_rad_per_s
        return self.force_amplitude_N * omega * np.cos(omega * np.asarray(t))

    def changed_fields(self) -> dict:
        """The fields whose values differ from the defaults' (Table 1), in declaration order."""
        default, values = _default_values(), self.__dict__
        return {name: values[name] for name in _field_names() if values[name] != default[name]}

    def given_weight(self) -> tuple[bool, bool]:
        """Whether body_weight_N and gravity_m_per_s2 were given (not followed from W = m g)."""
        return self.__dict__["_weight_given"]

    def as_dict(self) -> dict:
        """Every field and its value, in declaration order (the resolved weight and gravity):
        ``Parameters(**p.as_dict()) == p``, with both weight and gravity then given."""
        values = dict(self.__dict__)  # the fields in declaration order, then what was given
        del values["_weight_given"]
        if len(values) == len(_field_names()):
            return values
        values = self.__dict__
        return {name: values[name] for name in _field_names()}

    def replace(self, **overrides: object) -> Parameters:
        """A copy with some fields changed; unknown names are refused with the valid list.

        Of body_weight_N and gravity_m_per_s2, one that was not given follows W = m g again
        (a new mass moves the weight unless the weight was given, then gravity follows)."""
        unknown = sorted(set(overrides) - _field_set())
        if unknown:
            raise ArgumentError(
                f"unknown parameter {unknown[0]!r}; valid names: {', '.join(field_names())}"
            )
        # dataclasses.replace without its per-field bookkeeping (every field is an init field):
        # the same fields, then the same checks in __post_init__.
        copy = object.__new__(type(self))
        values = copy.__dict__
        values.update(self.__dict__)
        weight_given, gravity_given = values.pop("_weight_given")
        if not weight_given:
            values["body_weight_N"] = None
        if not gravity_given:
            values["gravity_m_per_s2"] = None
        values.update(overrides)
        changed = set(overrides).union(_FOLLOWING_FIELDS)  # (those two follow W = m g again)
        copy._check([name for name in _field_names() if name in changed])
        return copy


@functools.cache
def _scale_bounds() -> dict[str, tuple[float, float]]:
    """Field -> (lowest, highest) value accepted (`core.scale`: within 1e9 of the defaults)."""
    defaults = {f.name: f.default for f in dataclasses.fields(Parameters)
                if f.name not in CHOICE_FIELDS}
    defaults["body_weight_N"] = Parameters.body_mass_kg * TABLE_1_GRAVITY_M_PER_S2  # W = m g
    defaults["gravity_m_per_s2"] = TABLE_1_GRAVITY_M_PER_S2
    return scale_bounds(defaults, POSITIVE_FIELDS)  # type: ignore[arg-type]


def field_names() -> list[str]:
    """Names of every Parameters field, in declaration order (a new list each call)."""
    return list(_field_names())


@functools.cache
def _field_names() -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(Parameters))


@functools.cache
def _default_values() -> dict:
    return Parameters().as_dict()


@functools.cache
def _field_set() -> frozenset[str]:
    return frozenset(_field_names())


def check_field_name(name: str) -> None:
    """Refuse a name that is no `Parameters` field (ArgumentError listing the fields)."""
    if name not in _field_set():
        raise ArgumentError(f"unknown parameter {name!r}; valid names: {', '.join(field_names())}")


def parse_assignment(text: str) -> tuple[str, object]:
    """Parse a CLI ``NAME=VALUE`` into a field name and a typed value."""
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    if not sep or not name or not raw:
        raise ArgumentError(
            f"<fixed> {text!r} is malformed; write NAME=VALUE, e.g. body_mass_kg=60"
        )
    check_field_name(name)
    if name in CHOICE_FIELDS:
        return name, raw
    try:
        return name, float(raw)
    except ValueError:
        raise ArgumentError(f"<fixed> {name} needs a number, got {raw!r}") from None
