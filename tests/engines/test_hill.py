"""The Hill muscle and the Thelen tendon: shared curves against MuJoCo's own, the library's MR
element against closed forms, the engines against each other, the CLI."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from cli_run import cli
from numpy.testing import assert_allclose

from mtc_mujoco.bondgraph import BondGraph, LinearC
from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters
from mtc_mujoco.core.tendon_law import ThelenTendon

HILL = Parameters(muscle_model="hill")


def test_curves_are_mujocos_own():
    # MuJoCo's C functions on the same (L, V) with the package's prm: the same curves, to
    # round-off (both evaluate the same quadratics; 1e-12 of F_max).
    prm = muscle_law.mujoco_muscle_prm(HILL)
    r0, r1 = prm[0], prm[1]
    lengthrange = np.array([0.1, 0.1 + (r1 - r0) * HILL.hill_optimal_fibre_length_m])
    acc0 = 1.0
    rng = np.random.default_rng(0)
    muscle = muscle_law.HillMuscle(HILL)
    for L, V in zip(rng.uniform(0.3, 1.9, 200), rng.uniform(-1.2, 0.6, 200), strict=True):
        length = lengthrange[0] + (L - r0) * HILL.hill_optimal_fibre_length_m
        velocity = V * muscle.v_max_m_per_s
        gain = mujoco.mju_muscleGain(length, velocity, lengthrange, acc0, np.array(prm))
        bias = mujoco.mju_muscleBias(length, lengthrange, acc0, np.array(prm))
        expected_gain = -muscle.F_max_N * float(
            muscle_law.force_length(L) * muscle_law.force_velocity(V, prm[8])
        )
        expected_bias = -muscle.F_max_N * float(muscle_law.passive_force(L, prm[5], prm[7]))
        assert_allclose(gain, expected_gain, rtol=0, atol=1e-12 * muscle.F_max_N)
        assert_allclose(bias, expected_bias, rtol=0, atol=1e-12 * muscle.F_max_N)


def test_activation_dynamics_is_mujocos():
    # mju_muscleDynamics(ctrl, act, prm) with prm = (tau_act, tau_deact, tausmooth = 0).
    rng = np.random.default_rng(1)
    for u, a in zip(rng.uniform(-0.2, 1.2, 100), rng.uniform(0, 1, 100), strict=True):
        expected = mujoco.mju_muscleDynamics(u, a, np.array([0.01, 0.04, 0.0]))
        assert_allclose(muscle_law.activation_rate(u, a, 0.01, 0.04), expected, rtol=1e-12)


def test_inverse_force_velocity_round_trips():
    V = np.linspace(-0.999, 0.399, 301)
    back = [muscle_law.inverse_force_velocity(float(muscle_law.force_velocity(v))) for v in V]
    assert_allclose(back, V, rtol=0, atol=1e-12)
    with pytest.raises(FloatingPointError):
        muscle_law.inverse_force_velocity(1.4)


def test_lumped_triceps_surae_from_rajagopal_2016():
    # Rajagopal2016.osim: soleus 6194.84 N, gastrocnemius medialis 3115.51 N, lateralis 1575.06 N.
    lumped = muscle_law.lumped_triceps_surae()
    assert_allclose(lumped["F_max_N"], 6194.84 + 3115.51 + 1575.06, atol=0.02)
    weights = np.array([6194.84, 3115.51, 1575.06]) / 10885.41
    assert_allclose(lumped["optimal_fibre_length_m"], weights @ [0.044, 0.051, 0.0588], rtol=1e-5)
    cos_alpha = weights @ np.cos([0.38142888, 0.16568155, 0.21022682])
    assert_allclose(lumped["pennation_rad"], math.acos(cos_alpha), rtol=1e-5)


def test_derived_activation_reproduces_eq1_isometrically():
    muscle = muscle_law.HillMuscle(HILL)
    t = np.linspace(0, HILL.half_period_s, 50)
    a = muscle.derived_activation(t)
    line = muscle.line_force_N(a, muscle.start_fibre_length_m, 0.0)
    assert_allclose(line, HILL.muscle_force_N(t), rtol=1e-12)
    assert 0.0 < np.min(a) and np.max(a) <= 1.0


def test_thelen_law_is_thelen_2003():
    law = ThelenTendon(0.3, 0.049, 1000.0)
    e_toe = 0.609 * 0.049
    # continuous at the toe's end with F_toe = 0.33 F0, and F(e0) = F0 to Thelen's rounding
    # of 1.712 and 0.609 (0.33 + 1.712 * 0.391 = 0.99939).
    assert_allclose(law.force(0.3 * e_toe * (1 - 1e-12)), 330.0, rtol=1e-9)
    assert_allclose(law.force(0.3 * 0.049), 1000.0, rtol=1e-3)
    assert float(law.force(-0.001)) == 0.0
    x = np.linspace(0.0, 0.02, 4001)
    forces = law.force(x)
    assert_allclose(law.elongation(forces), x, rtol=0, atol=1e-12)
    energy_rate = np.gradient(law.energy(x), x)
    assert_allclose(energy_rate[1:-1], forces[1:-1], rtol=0, atol=1e-3 * forces.max())


def test_thelen_spline_in_mujoco():
    # The dead-band spline of spatial tendons against the law: within 1e-4 of F0 (the fit's
    # error is 4e-5 F0), read from the compiled model's own stiffness polynomials.
    from mtc_mujoco.engines.mujoco.measure import _tendon_force
    from mtc_mujoco.engines.mujoco.model import build_model

    params = Parameters(tendon_law="thelen")
    model = build_model("paper", params=params)
    stretch = np.linspace(-0.002, 0.04, 2000)
    law = ThelenTendon(
        params.tendon_slack_length_m, params.thelen_strain_at_max_force, params.thelen_max_force_N
    )
    measured = _tendon_force(model, params.tendon_slack_length_m + stretch)
    assert_allclose(measured, law.force(stretch), rtol=0, atol=1e-4 * law.max_force_N)


def test_modulated_r_against_closed_forms():
    # C (q' = -f_R) with an MR in conductance form: f = e g(t) gives q = q0 exp(-(t + t^2/2))
    # for g = 1 + t; f = e q gives q' = -q^2, q = q0 / (1 + q0 t).
    class TimeLaw:
        def flow(self, e, t, s):
            return e * (1.0 + t)

    class StateLaw:
        def flow(self, e, t, s):
            return e * s["q_C"]

    t = np.linspace(0.0, 1.0, 11)
    for law, exact in (
        (TimeLaw(), 0.5 * np.exp(-(t + t**2 / 2))),
        (StateLaw(), 0.5 / (1 + 0.5 * t)),
    ):
        g = BondGraph("mr_test")
        j0 = g.zero("J0")
        g.bond(j0, g.C("C", law=LinearC(compliance_m_per_N=1.0)), name="b_c")
        g.bond(j0, g.MR("MR", law=law), name="b_r")
        g.assign_causality()
        sim = g.simulate(1.0, x0={"q_C": 0.5}, t_eval=t)
        assert_allclose(sim["q_C"], exact, rtol=1e-8)


def test_compare_holds_the_hill_paper_scenario():
    from mtc_mujoco.studies.compare.engines import compare

    # MuJoCo against the graph; OpenSim's Hill rows have their own tests (test_opensim_hill)
    rows, results = compare("paper", opensim=False, muscle_model="hill")
    assert all(r.passed for r in rows), [r.column for r in rows if not r.passed]
    ts = results["bondgraph"].timeseries
    # isometric start: fibre velocity 0 and the tendon carrying F(0)
    assert_allclose(ts["fibre_velocity_m_per_s"][0], 0.0, atol=1e-12)
    assert_allclose(ts["tendon_force_N"][0], 1300.0, rtol=1e-12)
    # the force-length-velocity effect lowers and delays the peak (2291 N at 0.318 s)
    assert 2200 < results["mujoco"].summary["tendon_force_peak_N"] < 2400


def test_compare_holds_the_hill_free_scenario():
    from mtc_mujoco.studies.compare.engines import compare

    rows, _ = compare("free", opensim=False, muscle_model="hill")
    held = [r for r in rows if r.tolerance != float("inf")]
    assert all(r.passed for r in held), [r.column for r in held if not r.passed]
    assert any(r.column == "tendon_velocity_m_per_s" for r in held)


def test_kawakami_cm_exceeds_nocm():
    from mtc_mujoco.studies.kawakami.protocol import plantar_flexion_phase, run_pair

    pair = run_pair("mujoco")
    cm, nocm = (plantar_flexion_phase(pair[k]) for k in ("cm", "nocm"))
    for key in ("peak_achilles_force_N", "mtu_average_power_W", "mtu_work_J"):
        assert getattr(cm, key) > getattr(nocm, key), key
    # the unit's work is the tendon's into the foot at the heel less what it takes from the
    # body at the knee; for a vertical line the heel rises l2 / l1 times as fast as the knee,
    # so the foot's work is about l2 / (l2 - l1) = 4 times the unit's (3.5-4.5: the line tilts)
    for phase in (cm, nocm):
        assert 3.5 < phase.foot_work_J / phase.mtu_work_J < 4.5
    # before plantar flexion the unit lengthens and the tendon takes most of it
    assert cm.mtu_change_before_phase_mm > 0
    assert cm.tendon_change_before_phase_mm > cm.fascicle_change_before_phase_mm > 0
    assert nocm.fascicle_change_in_phase_mm < 0
    assert COUNTER_MOVEMENT_START["initial_body_velocity_m_per_s"] < 0


def test_cli_simulate_hill_writes_the_hill_columns(tmp_path):
    out = tmp_path / "run"
    proc = cli("simulate", "--muscle", "hill", "--engine", "mujoco", "--out", out)
    assert proc.returncode == 0, proc.stderr
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    for column in (
        "fibre_length_m",
        "fibre_velocity_m_per_s",
        "contractile_force_N",
        "activation",
        "muscle_tendon_length_m",
        "contractile_power_W",
        "tendon_power_W",
    ):
        assert column in header
    bad = cli("simulate", "--muscle", "hill", "--engine", "analytic")
    assert bad.returncode == 2 and "no --muscle 'hill'" in bad.stderr


def test_thelen_tendon_in_every_engine():
    # Closed form, bond graph and MuJoCo with the Thelen tendon, paper scenario: the closed form
    # and the graph solve the same equations (1e-6 of the peak, compare's tolerance); MuJoCo's
    # spline and its force within compare's 0.5 %.
    from mtc_mujoco.studies.compare.engines import compare

    rows, results = compare("paper", tendon_law="thelen")
    held = {
        (r.engine, r.column): r
        for r in rows
        if r.column in ("tendon_force_N", "tendon_elongation_m")
    }
    assert all(r.passed for r in held.values()), held
    # the peak elongation is the law's at the peak force (2599.9 N: the paper's k_m spring)
    summary = results["bondgraph"].summary
    law = ThelenTendon(0.25, 0.049, muscle_law.LUMPED["F_max_N"])
    expected_mm = float(law.elongation(summary["tendon_force_peak_N"])) * 1e3
    assert_allclose(summary["tendon_elongation_peak_mm"], expected_mm, rtol=1e-6)
    assert 6.6 < expected_mm < 6.8  # 2.68 % strain of the 0.25 m slack length
