"""Which `Parameters` fields a run reads, so that a field set but not read is refused.

Each engine declares, in its `Capabilities.reads`, the fields its model of each scenario reads,
less those read only to be set aside (the free scenario zeroes the force plate's held inertia;
the paper scenario starts at rest with the plate flat, so the start fields and the
plantar-flexion limit never act there). The fields of the muscle model, the tendon law and the
Hill activation are added here by one rule for every engine: each only where its muscle, curves,
activation mode or tendon law is the run's. The body's mass, weight and gravity are one group
(W = m g ties them). Under a drive table Eq. 1's three constants are not read (under an
excitation table, force_offset_N alone, the start force).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from mtc_mujoco.core.errors import ArgumentError

if TYPE_CHECKING:
    from mtc_mujoco.core.drive import Drive
    from mtc_mujoco.core.parameters import Parameters

LEVERS = frozenset({"toe_to_ankle_m", "toe_to_heel_m"})
WEIGHT = frozenset({"body_mass_kg", "body_weight_N", "gravity_m_per_s2"})
EQ1_CONSTANTS = frozenset({"force_offset_N", "force_amplitude_N", "force_frequency_rad_per_s"})
EQ1 = EQ1_CONSTANTS | {"muscle_model", "tendon_law"}
START = frozenset({"initial_foot_angle_rad", "initial_body_velocity_m_per_s",
                   "plantarflexion_limit_rad"})
# the bodies and the tendon rest length of the mechanism (MuJoCo, OpenSim, the free graph)
GEOMETRY = frozenset({"shank_length_m", "tendon_slack_length_m", "foot_mass_kg",
                      "ankle_slot_mass_kg"})
HILL = frozenset({
    "hill_max_isometric_force_N", "hill_optimal_fibre_length_m",
    "hill_max_contraction_velocity_per_s", "hill_pennation_rad", "hill_passive_strain",
    "hill_fvmax", "hill_lmin", "hill_lmax", "hill_start_fibre_length_per_optimal",
    "hill_activation", "hill_curves",
})
# the shapes of MuJoCo's curves, which De Groote's (hill_curves "degroote2016") fix
MUJOCO_CURVES = frozenset({"hill_fvmax", "hill_lmin", "hill_lmax"})
ACTIVATION_DYNAMICS = frozenset({"hill_activation_time_constant_s",
                                 "hill_deactivation_time_constant_s", "hill_minimum_activation"})
# the step excitation of hill_activation "excitation"
EXCITATION = frozenset({"hill_excitation", "hill_excitation_initial", "hill_excitation_onset_s"})
# the Hill modes that take only the start force F(0) from Eq. 1 (its window pi/omega stays)
EXCITATION_ONLY = ("excitation", "maximal")
TENDON = {
    "quadratic": frozenset({"tendon_quadratic_stiffness_N_per_m2"}),
    "linear": frozenset({"tendon_compliance_m_per_N"}),
    # strain is normalised by the slack length
    "thelen": frozenset({"thelen_strain_at_max_force", "thelen_max_force_N",
                         "tendon_slack_length_m"}),
}


def fields_read(reads: dict[str, frozenset[str]], scenario: str,
                params: Parameters, drive: Drive | None = None) -> frozenset[str]:
    """Every field a run of these parameters reads: the engine's declared ``reads`` of the
    scenario (``"<scenario>/hill"`` where the Hill muscle's model differs), its tendon law's
    constants, Eq. 1's constants unless ``drive`` is a table, and the Hill fields (and their
    activation dynamics) for muscle "hill"."""
    hill = params.muscle_model == "hill"
    base = reads.get(f"{scenario}/hill", reads[scenario]) if hill else reads[scenario]
    names = set(base) | EQ1 | TENDON[params.tendon_law]
    excitation_table = _excitation_table(drive)
    if drive is not None and drive.is_table:
        names -= EQ1_CONSTANTS
        if excitation_table:
            names.add("force_offset_N")  # the start force F(0), held by a0
    if hill:
        names |= HILL
        if params.hill_curves != "mujoco":
            names -= MUJOCO_CURVES
        if params.hill_activation != "derived":
            names |= ACTIVATION_DYNAMICS
        if params.hill_activation == "excitation" and not excitation_table:
            names |= EXCITATION
        if params.hill_activation in EXCITATION_ONLY:
            names.discard("force_amplitude_N")
    if names & WEIGHT:
        names |= WEIGHT
    return frozenset(names)


def _excitation_table(drive: Drive | None) -> bool:
    """Whether ``drive`` is an excitation table (kind ``excitation_1``)."""
    return drive is not None and drive.is_table and drive.kind == "excitation_1"


def why_unread(name: str, scenario: str, label: str, params: Parameters,
               drive: Drive | None = None) -> str:
    """Why the run does not read ``name``, in a few words with what to do."""
    if _excitation_table(drive) and params.muscle_model == "hill":
        if name in EQ1_CONSTANTS:
            return ("an Eq. 1 constant; the drive table gives the excitation u(t), Eq. 1 only "
                    "the start force force_offset_N")
        if name in EXCITATION:
            return ("the step excitation's; the drive table gives the excitation u(t) "
                    "instead")
    if name in EQ1_CONSTANTS and drive is not None and drive.is_table:
        return ("an Eq. 1 constant; the drive table gives the muscle its "
                f"{drive.kind} instead, so Eq. 1 is not used")
    if name in HILL | ACTIVATION_DYNAMICS | EXCITATION and params.muscle_model != "hill":
        return "a Hill-muscle field, read with <muscle_model> hill"
    if name in ACTIVATION_DYNAMICS:
        return ("an activation-dynamics constant, read with <hill_activation> dynamics, "
                "excitation or maximal")
    if name in EXCITATION:
        return "the step excitation's, read with <hill_activation> excitation"
    if name == "force_amplitude_N" and params.muscle_model == "hill":
        return (f"<hill_activation> {params.hill_activation} takes only the start force "
                "force_offset_N from Eq. 1")
    if name in MUJOCO_CURVES:
        return "a shape of MuJoCo's curves, read with hill_curves mujoco"
    for law, names in TENDON.items():
        if name in names and law != params.tendon_law:
            return f"a constant of the {law} tendon law, read with <tendon_law> {law}"
    if name in START and scenario == "paper":
        return "the paper scenario holds the plate and starts at rest; use <scenario> free"
    if name == "force_plate_inertia_kg_m2" and scenario == "free":
        return "the free scenario's plate turns; no force plate holds it"
    return f"the {label} does not use it in the {scenario} scenario"


def check_fields_read(reads: dict[str, frozenset[str]], label: str, scenario: str,
                      params: Parameters,
                      names: Iterable[str], drive: Drive | None = None) -> None:
    """Refuse, in one line, a field in ``names`` (those set) that this run does not read."""
    names = set(names)
    if not names:  # nothing set: nothing to refuse
        return
    read = fields_read(reads, scenario, params, drive)
    for name in sorted(names - read):
        why = why_unread(name, scenario, label, params, drive)
        raise ArgumentError(f"{name} is set but not read by this run ({why}); drop it")


def unread_by(reads: dict[str, frozenset[str]], scenario: str, params_list: Iterable[Parameters],
              names: Iterable[str], drive: Drive | None = None) -> list[str]:
    """Of ``names`` (swept fields), those that some variant in ``params_list`` does not read
    (under ``drive``)."""
    names = set(names)
    unread: set[str] = set()
    seen = set()
    for params in params_list:
        # what a run reads follows from its choices alone (`fields_read`): once per choice set
        choices = (params.muscle_model, params.tendon_law, params.hill_curves,
                   params.hill_activation)
        if choices not in seen:
            seen.add(choices)
            unread |= names - fields_read(reads, scenario, params, drive)
    return sorted(unread)
