"""Kawakami et al. (2002)'s protocol in the model: the sledge's 40 % load, maximal effort, with and
without the counter-movement; what the abstract reports, held where the model reproduces it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.kawakami import protocol as kawakami
from mtc_mujoco.studies.kawakami.options import KawakamiOptions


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
    weight = float(overrides["body_mass_kg"]) * params.gravity_m_per_s2
    assert_allclose(weight, 0.4 * expected, rtol=1e-12)
    assert_allclose(overrides["force_offset_N"], weight * 0.15 / 0.05, rtol=1e-12)
    # the options' load fraction is the one read (0.3: three quarters of the 0.4 load)
    light = kawakami.protocol_overrides(params, True, KawakamiOptions(load_fraction=0.3))
    assert_allclose(light["body_mass_kg"], 0.75 * float(overrides["body_mass_kg"]), rtol=1e-12)


def test_a_weak_draw_keeps_eq1_valid():
    # the in-vivo start force, 40 % of 3.5 kN = 1400 N, is just above Eq. 1's 1300 N amplitude;
    # a weaker muscle lowers the (unread) amplitude to the start force, and the plan says so
    params = Parameters.preset("in-vivo").replace(hill_max_isometric_force_N=3000.0)
    overrides = kawakami.protocol_overrides(params, counter_movement=False)
    assert overrides["force_amplitude_N"] == overrides["force_offset_N"] < 1300.0
    plan = kawakami.protocol_plan("in-vivo", "nocm", hill_max_isometric_force_N=3000.0)
    assert plan.preset == "in-vivo" and plan.params.force_amplitude_N < 1300.0


def test_cm_exceeds_nocm_as_the_abstract_reports(protocol):
    nocm, cm = (kawakami.plantar_flexion_phase(protocol[k]) for k in ("nocm", "cm"))
    for key in ("peak_achilles_force_N", "mtu_average_power_W", "mtu_work_J"):
        assert getattr(cm, key) > getattr(nocm, key), key
    # the fascicle at the onset of plantar flexion is longer in NoCM; it shortens in both
    assert nocm.fascicle_length_at_onset_mm > cm.fascicle_length_at_onset_mm
    assert nocm.fascicle_change_in_phase_mm < 0 and cm.fascicle_change_in_phase_mm < 0
    dorsi = kawakami.dorsiflexion_phases(protocol["cm"])
    # under the low excitation the load lengthens the fascicle and dorsiflexes the foot
    assert dorsi.fascicle_change_low_excitation_mm > 0 > dorsi.lowest_foot_angle_deg
    # not reproduced (the report says so): the fascicle shortens, not constant, after the onset
    assert dorsi.fascicle_change_onset_to_plantar_flexion_mm < 0


def test_the_phase_peaks_lie_within_the_run(protocol):
    # the plantar-flexion phase is part of the run: its peaks cannot exceed the run's (the
    # summary's peak is a parabola through the samples, hence 1e-6 above the largest sample)
    for result in protocol.values():
        phase = kawakami.plantar_flexion_phase(result)
        s = result.summary
        assert phase.peak_achilles_force_N <= s["tendon_force_peak_N"] * (1 + 1e-6)
        assert phase.peak_tendon_elongation_mm <= s["tendon_elongation_peak_mm"] * (1 + 1e-6)
        ts = result.timeseries
        inside = (ts["time_s"] >= phase.phase_start_s) & (ts["time_s"] <= phase.phase_end_s)
        assert phase.peak_achilles_force_N == np.max(ts["tendon_force_N"][inside])


SLIP_S = 0.03  # past the low excitation's slip (about 20-28 ms after the start)


@pytest.mark.slow  # the graph's slip takes some 10 s; the slip law's own test is the quick one
def test_the_graph_follows_mujoco_through_the_eccentric_plateau():
    # The CM's low excitation asks the fibres for more than fvmax times their isometric force
    # (at about 20 ms): past the plateau the graph's fibres give way (the slip continuation),
    # MuJoCo's bead lets them. On MuJoCo's grid the tendon forces agree to 1 % of the peak, the
    # tolerance compare holds the free Hill jump's tendon force to (measured 0.4 %: MuJoCo's
    # bead and the slip's regularisation differ only inside the slip).
    from mtc_mujoco.engines.simulate import run_plan

    mujoco = run_plan(kawakami.protocol_plan("paper", "cm", "mujoco", duration_s=SLIP_S))
    graph = run_plan(kawakami.protocol_plan("paper", "cm", "bondgraph", duration_s=SLIP_S,
                                            timestep_s=mujoco.summary["timestep_s"]))
    force = mujoco.timeseries["tendon_force_N"]
    difference = np.abs(graph.timeseries["tendon_force_N"] - force)
    assert np.max(difference) <= 0.01 * np.max(force), np.max(difference) / np.max(force)
    # the slip did happen: the contractile element asked beyond fvmax times its isometric force
    params = graph.plan.params
    from mtc_mujoco.core.muscle_law import HillMuscle

    muscle = HillMuscle(params)
    ts = graph.timeseries
    isometric = ts["activation"] * muscle.F_max_N * muscle.fl(ts["fibre_length_m"])
    assert np.max(ts["contractile_force_N"] / isometric) >= muscle.fvmax


@pytest.mark.slow
def test_the_graph_runs_the_whole_protocol_beside_mujoco():
    # both presets, both movements: the peak force and elongation over the run within 1 %
    # (compare's tolerance of the free Hill jump's peak force); measured 4e-4 apart at most
    for preset in ("paper", "in-vivo"):
        mujoco = kawakami.run_protocol("mujoco", preset=preset)
        graph = kawakami.run_protocol("bondgraph", 1e-3, preset=preset)
        for key in ("nocm", "cm"):
            for column in ("tendon_force_peak_N", "tendon_elongation_peak_mm"):
                assert_allclose(graph[key].summary[column], mujoco[key].summary[column],
                                rtol=0.01, err_msg=f"{preset} {key} {column}")
