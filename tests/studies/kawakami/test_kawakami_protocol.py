"""Kawakami et al. (2002)'s protocol in the model: the sledge's 40 % load, maximal effort, with and
without the counter-movement; what the abstract reports, held where the model reproduces it."""

from __future__ import annotations

import math

import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.errors import SimulationDiverged
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.kawakami import protocol as kawakami


@pytest.fixture(scope="module")
def protocol():
    return kawakami.run_protocol("mujoco")


def test_the_load_is_40_percent_of_the_maximal_force_at_the_foot():
    # T_max (l2 - l1) / l1 with T_max = cos(alpha) F_max at l_opt (FP(l_opt) = 0): exact to
    # round-off; the start force holds that load still about the ankle, T = W l1 / (l2 - l1)
    params = Parameters(muscle_model="hill")
    expected = (math.cos(params.hill_pennation_rad) * params.hill_max_isometric_force_N
                * (0.20 - 0.15) / 0.15)
    assert_allclose(kawakami.maximal_foot_force_N(params), expected, rtol=1e-12)
    overrides = kawakami.protocol_overrides(params, counter_movement=True)
    weight = overrides["body_mass_kg"] * params.gravity_m_per_s2
    assert_allclose(weight, 0.4 * expected, rtol=1e-12)
    assert_allclose(overrides["force_offset_N"], weight * 0.15 / 0.05, rtol=1e-12)


def test_cm_exceeds_nocm_as_the_abstract_reports(protocol):
    nocm, cm = (kawakami.plantar_flexion_phase(protocol[k]) for k in ("nocm", "cm"))
    for key in ("peak_achilles_force_N", "mtu_average_power_W", "mtu_work_J"):
        assert cm[key] > nocm[key], key
    # the fascicle at the onset of plantar flexion is longer in NoCM; it shortens in both
    assert nocm["fascicle_length_at_onset_mm"] > cm["fascicle_length_at_onset_mm"]
    assert nocm["fascicle_change_in_phase_mm"] < 0 and cm["fascicle_change_in_phase_mm"] < 0
    dorsi = kawakami.dorsiflexion_phases(protocol["cm"])
    # under the low excitation the load lengthens the fascicle and dorsiflexes the foot
    assert dorsi["fascicle_change_low_excitation_mm"] > 0 > dorsi["lowest_foot_angle_deg"]
    # not reproduced (the report says so): the fascicle shortens, not constant, after the onset
    assert dorsi["fascicle_change_onset_to_plantar_flexion_mm"] < 0


def test_the_graph_refuses_the_low_excitation_phase():
    # the load asks more than fvmax times the isometric force as the activation falls: no
    # fibre velocity exists for the massless junction; a one-line refusal, early in the run
    with pytest.raises(SimulationDiverged, match="massless junction"):
        kawakami.run_protocol("bondgraph", 1e-3, ("cm",))
