"""Table 1 and Eq. 1 as Parameters: the paper's values, and refusal of invalid ones."""

from __future__ import annotations

import math

import pytest

from mtc_mujoco.core.parameters import (
    TABLE_1_GRAVITY_M_PER_S2,
    Parameters,
    field_names,
    parse_assignment,
)
from mtc_mujoco.core.validation import ArgumentError


def test_defaults_are_the_papers_table_1_and_eq_1(params):
    # Values typed from the paper's Table 1 and section 2.6, not from the code.
    assert params.toe_to_ankle_m == 0.15
    assert params.toe_to_heel_m == 0.20
    assert params.body_weight_N == 400.0
    assert params.body_mass_kg == 40.0
    assert params.force_plate_inertia_kg_m2 == 1e8
    assert params.muscle_compliance_m_per_N == 0.1
    assert params.tendon_compliance_m_per_N == 3.0e-6
    assert (params.force_offset_N, params.force_amplitude_N) == (1300.0, 1300.0)
    assert params.force_frequency_rad_per_s == 5.5
    # TF moduli 6.7 and 5.0 are 1/l1 and 1/l2, rounded in the paper to one decimal.
    assert round(1 / params.toe_to_ankle_m, 1) == 6.7
    assert 1 / params.toe_to_heel_m == 5.0


def test_quadratic_law_is_calibrated_on_the_papers_peak_pair(params):
    # k2 = 2600 N / (25.8 mm)^2, calibrated on the paper's own peak pair; exact to rounding.
    assert params.tendon_quadratic_stiffness_N_per_m2 == pytest.approx(2600 / 0.0258**2, rel=1e-12)
    assert params.tendon_law == "quadratic"


def test_eq_1_as_tension(params):
    w = 5.5
    assert params.muscle_force_N(0.0) == pytest.approx(1300.0, rel=1e-12)
    assert params.muscle_force_N(math.pi / (2 * w)) == pytest.approx(2600.0, rel=1e-12)
    assert params.muscle_force_N(math.pi / w) == pytest.approx(1300.0, rel=1e-12)


@pytest.mark.parametrize(
    "name",
    [
        "body_mass_kg",
        "force_plate_inertia_kg_m2",
        "muscle_compliance_m_per_N",
        "tendon_compliance_m_per_N",
        "tendon_quadratic_stiffness_N_per_m2",
        "toe_to_ankle_m",
        "toe_to_heel_m",
        "force_frequency_rad_per_s",
        "junction_mass_kg",
        "paper_junction_mass_kg",
    ],
)
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_non_positive_or_non_finite_values_are_refused(name, value):
    with pytest.raises(ValueError, match=name):
        Parameters().replace(**{name: value})


def test_heel_must_lie_beyond_the_ankle():
    with pytest.raises(ValueError, match="toe_to_heel_m must be greater than toe_to_ankle_m"):
        Parameters(toe_to_ankle_m=0.2, toe_to_heel_m=0.15)


def test_muscle_may_not_push_within_the_window():
    # A > C is a valid sine: within [0, pi/omega] F = C + A sin(omega t) >= C. It is the window
    # that must not reach the trough: pi/omega = 0.571 s here, the trough's F = C - A at 0.857 s.
    from mtc_mujoco.engines.registry import make_plan

    assert make_plan(force_amplitude_N=2000.0).duration_s == pytest.approx(math.pi / 5.5)
    with pytest.raises(ValueError, match="falls to -700 N within the 1 s window"):
        make_plan(force_amplitude_N=2000.0, duration_s=1.0)
    with pytest.raises(ValueError, match="force_amplitude_N must be >= 0"):
        Parameters(force_amplitude_N=-1.0)


def test_unknown_names_and_laws_are_refused():
    with pytest.raises(ValueError, match="unknown parameter 'body_mass'"):
        Parameters().replace(body_mass=3.0)
    with pytest.raises(ValueError, match="tendon_law must be one of quadratic, linear"):
        Parameters(tendon_law="cubic")


@pytest.mark.parametrize(
    "text, message",
    [
        ("body_mass_kg", "malformed"),
        ("=3", "malformed"),
        ("body_mass_kg=", "malformed"),
        ("nope=3", "unknown parameter 'nope'"),
        ("body_mass_kg=heavy", "needs a number"),
    ],
)
def test_parse_assignment_refuses_malformed_text(text, message):
    with pytest.raises(ValueError, match=message):
        parse_assignment(text)


def test_parse_assignment_types_values():
    assert parse_assignment("body_mass_kg=60") == ("body_mass_kg", 60.0)
    assert parse_assignment("tendon_law=linear") == ("tendon_law", "linear")
    assert "tendon_law" in field_names()


# --- the body weight follows the mass: W = m g ------------------------------------------------
# Tolerances: weights and gravities built from exact inputs are compared exactly or to a
# relative 1e-12 (a few roundings of one product or quotient are ~1e-16).


def test_table_1_gravity_gives_the_weight_of_any_mass():
    assert TABLE_1_GRAVITY_M_PER_S2 == 10.0  # Table 1: 40 kg (I) with 400 N (Se)
    assert Parameters().gravity_m_per_s2 == 10.0
    assert Parameters(body_mass_kg=60).body_weight_N == 600.0
    assert Parameters().replace(body_mass_kg=60).body_weight_N == 600.0
    assert Parameters().replace(body_mass_kg=60).gravity_m_per_s2 == 10.0


def test_given_gravity_sets_the_weight():
    params = Parameters(gravity_m_per_s2=9.81, body_mass_kg=60)
    assert params.body_weight_N == pytest.approx(588.6, rel=1e-12)
    assert Parameters(gravity_m_per_s2=9.81).replace(body_mass_kg=60) == params
    assert parse_assignment("gravity_m_per_s2=9.81") == ("gravity_m_per_s2", 9.81)
    assert "gravity_m_per_s2" in field_names()


def test_given_weight_is_kept_and_gravity_follows():
    params = Parameters(body_weight_N=500)
    assert (params.body_weight_N, params.gravity_m_per_s2) == (500.0, 12.5)
    heavier = params.replace(body_mass_kg=60)
    assert heavier.body_weight_N == 500.0
    assert heavier.gravity_m_per_s2 == pytest.approx(500 / 60, rel=1e-12)
    # Explicitness survives a chain of replaces and a change of another field.
    again = heavier.replace(toe_to_heel_m=0.21).replace(body_mass_kg=50)
    assert (again.body_weight_N, again.gravity_m_per_s2) == (500.0, 10.0)


def test_a_follower_given_later_takes_over():
    # The weight was not given, so giving gravity later moves the weight, and vice versa.
    assert Parameters().replace(gravity_m_per_s2=9.81).body_weight_N == pytest.approx(392.4)
    assert Parameters().replace(body_weight_N=300).gravity_m_per_s2 == 7.5
    # None returns a field to following W = m g.
    back = Parameters(body_weight_N=500).replace(body_weight_N=None, body_mass_kg=60)
    assert back.body_weight_N == 600.0


def test_weight_and_gravity_that_disagree_are_refused():
    with pytest.raises(ArgumentError) as error:
        Parameters(body_weight_N=500, gravity_m_per_s2=9.81)
    message = str(error.value)
    assert "\n" not in message
    for text in ("body_weight_N = 500 N", "40 kg", "9.81 m/s^2", "392.4 N", "not both"):
        assert text in message
    # A given weight and a given gravity stay given, so a new mass breaks their agreement.
    with pytest.raises(ValueError, match="body_weight_N = 400 N is not"):
        Parameters(body_weight_N=400, gravity_m_per_s2=10).replace(body_mass_kg=60)
    # Agreement to rounding is accepted: W = m g with m = W / g computed in floats.
    mass = 485.3 / 9.81
    agreed = Parameters(body_weight_N=485.3, gravity_m_per_s2=9.81, body_mass_kg=mass)
    assert (agreed.body_weight_N, agreed.gravity_m_per_s2) == (485.3, 9.81)
    with pytest.raises(ValueError, match="not both"):
        Parameters(body_weight_N=400 * (1 + 1e-9), gravity_m_per_s2=10)


def test_gravity_must_be_positive_and_finite():
    for value in (0.0, -9.81, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="gravity_m_per_s2"):
            Parameters(gravity_m_per_s2=value)


def test_as_dict_round_trip_has_fields_only():
    params = Parameters(body_weight_N=500).replace(body_mass_kg=60)
    values = params.as_dict()
    assert list(values) == field_names()
    assert Parameters(**values) == params
    assert values["body_weight_N"] == 500.0 and values["gravity_m_per_s2"] == 500 / 60
    # Equal fields compare and hash equal whichever of weight and gravity was given.
    assert Parameters(**Parameters().as_dict()) == Parameters()
    assert hash(Parameters(**Parameters().as_dict())) == hash(Parameters())
    assert not any(name.startswith("_") for name in values)


def test_sweep_and_sensitivity_variants_of_the_mass_carry_its_weight(tmp_path):
    # The held plate's toe reaction is the body weight (closed form R = W), so each run's row
    # shows which weight its variant had: m g with g = 10, to a relative 1e-12.
    from mtc_mujoco.studies.sensitivity.analysis import run_sensitivity
    from mtc_mujoco.studies.sweep import run as sweep

    variants = sweep.variant_parameters(sweep.expand_grid([("body_mass_kg", [30.0, 60.0])]))
    assert [p.body_weight_N for p in variants] == [300.0, 600.0]
    sweep.run_sweep("paper", "analytic", [("body_mass_kg", [30.0, 60.0])], tmp_path / "grid",
                    plots=None)
    run_sensitivity(
        "paper", "analytic", "sobol",
        [("body_mass_kg", 30.0, 60.0), ("force_amplitude_N", 800.0, 1300.0)],
        4, ["toe_reaction_force_peak_N"], tmp_path / "sobol", progress=False,
    )
    for folder, count in (("grid", 2), ("sobol", None)):
        rows = sweep.read_sweep_csv(tmp_path / folder / "sweep.csv")
        assert count is None or len(rows) == count
        masses = {float(r["body_mass_kg"]) for r in rows}
        assert len(masses) > 1  # (Saltelli points share masses across amplitudes)
        for row in rows:
            expected = 10.0 * float(row["body_mass_kg"])
            assert float(row["toe_reaction_force_peak_N"]) == pytest.approx(expected, rel=1e-12)


def test_a_heavier_body_jumps_lower():
    """Free jump, MuJoCo: 60 kg weighs 600 N under the same 10 m/s^2, and the same tendon pushes
    it off slower, so it jumps lower than 40 kg (6.0 cm): a 60 kg body weighing 400 N (gravity
    6.7 m/s^2) would jump higher, 6.8 cm."""
    import mtc_mujoco

    light = mtc_mujoco.simulate("free", "mujoco").summary
    heavy = mtc_mujoco.simulate("free", "mujoco", body_mass_kg=60).summary
    assert heavy["parameters"]["body_weight_N"] == 600.0
    assert heavy["parameters"]["gravity_m_per_s2"] == 10.0
    assert heavy["jump_height_m"] < light["jump_height_m"]
