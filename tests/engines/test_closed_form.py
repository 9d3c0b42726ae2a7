"""The closed form of the paper reading: its own equations and its energy balance."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.engines import closed_form


def _fine(params):
    return np.linspace(0.0, params.half_period_s, 20001)


def test_solution_satisfies_the_force_balance(params):
    t = _fine(params)
    ts = closed_form.solve(params, t)
    law = tendon_law(params)
    x = ts["tendon_elongation_m"]
    # Tendon and muscle carry the same force: g(x) = F - k_m (x - x0). Round-off only: rtol 1e-12.
    assert_allclose(law.force(x), ts["tendon_force_N"], rtol=1e-12)
    muscle = params.muscle_force_N(t) - params.muscle_stiffness_N_per_m * (
        x - params.initial_elongation_m
    )
    assert_allclose(muscle, ts["tendon_force_N"], rtol=1e-12)


def test_velocity_is_the_derivative_of_elongation(params):
    t = _fine(params)
    ts = closed_form.solve(params, t)
    numeric = np.gradient(ts["tendon_elongation_m"], t, edge_order=2)
    # Second-order differences at dt = 29 us: error ~ dt^2 x''' ~ 1e-9 m/s, far below 1e-6 of peak.
    peak = np.max(np.abs(ts["tendon_velocity_m_per_s"]))
    assert_allclose(numeric, ts["tendon_velocity_m_per_s"], atol=1e-6 * peak)


def test_power_integrates_to_the_change_of_elastic_energy(params):
    for law_name in ("quadratic", "linear"):
        p = params.replace(tendon_law=law_name)
        t = _fine(p)
        ts = closed_form.solve(p, t)
        work = np.trapezoid(ts["tendon_power_W"] * np.ones_like(t), t)
        half = len(t) // 2 + 1
        stored = np.trapezoid(ts["tendon_power_W"][:half], t[:half])
        energy = ts["tendon_energy_J"]
        # Trapezoid rule on 20001 samples: relative error ~1e-9; 1e-7 leaves margin.
        assert_allclose(stored, energy[half - 1] - energy[0], rtol=1e-7)
        assert abs(work - (energy[-1] - energy[0])) < 1e-7 * energy.max()


def test_linear_law_gives_the_papers_compliance_elongation(params):
    p = params.replace(tendon_law="linear")
    ts = closed_form.solve(p, _fine(p))
    # 3.0e-6 m/N x ~2600 N = 7.8 mm, the linear reading, which does not match the paper's 25.8 mm.
    assert_allclose(ts["tendon_elongation_m"].max(), 7.8e-3, rtol=1e-4)


def test_ankle_pivot_toe_force_balances_the_tendon_about_the_ankle(params):
    t = _fine(params)
    ts = closed_form.solve(params, t, pivot="ankle")
    arm = params.toe_to_heel_m - params.toe_to_ankle_m
    assert_allclose(ts["toe_reaction_force_N"] * params.toe_to_ankle_m, ts["tendon_force_N"] * arm)
