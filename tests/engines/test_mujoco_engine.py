"""MuJoCo against the bond graph in the paper scenario; the free scenario; determinism."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.engines.simulate import simulate


@pytest.mark.parametrize(
    "column, rtol",
    [
        # The tolerances, relative to each output's peak, at every sample from t = 0:
        # force and elongation 0.5 %, speed and power 5 % (the junction bead rings at ~2 kHz).
        ("tendon_force_N", 5e-3),
        ("tendon_elongation_m", 5e-3),
        ("tendon_velocity_m_per_s", 5e-2),
        ("tendon_power_W", 5e-2),
    ],
)
def test_mujoco_matches_the_bond_graph(mujoco_run, bondgraph_on_mujoco_grid, column, rtol):
    ours = mujoco_run.timeseries[column]
    ref = bondgraph_on_mujoco_grid.timeseries[column]
    assert_allclose(mujoco_run.timeseries["time_s"], bondgraph_on_mujoco_grid.timeseries["time_s"])
    assert_allclose(ours, ref, rtol=0, atol=rtol * np.max(np.abs(ref)))


def test_toe_reaction_and_moment_match(mujoco_run, bondgraph_on_mujoco_grid):
    # 2 % of the peak: the soft loop closure lets the body sag by micrometres at the start and
    # the sag rings (up to ~4 N of 400 N, 0.6 N m of 70 N m).
    for column in ("toe_reaction_force_N", "toe_moment_Nm"):
        ref = bondgraph_on_mujoco_grid.timeseries[column]
        assert_allclose(mujoco_run.timeseries[column], ref, atol=2e-2 * np.max(np.abs(ref)))


def test_loop_closure_holds_below_0_1_mm(mujoco_run, mujoco_free_run):
    for run in (mujoco_run, mujoco_free_run):
        assert np.max(run.timeseries["constraint_violation_m"]) < 1e-4


def test_measurements_come_from_the_sensors(mujoco_run, params):
    ts = mujoco_run.timeseries
    # The actuator sensor reports Eq. 1 exactly as applied (zero-order hold at step starts).
    assert_allclose(ts["muscle_force_N"], params.muscle_force_N(ts["time_s"]), rtol=1e-12)
    # The tendon power is the product of the measured force and speed.
    assert_allclose(ts["tendon_power_W"], ts["tendon_force_N"] * ts["tendon_velocity_m_per_s"])


def test_free_scenario_rises_and_reports_takeoff(mujoco_free_run, params):
    s, ts = mujoco_free_run.summary, mujoco_free_run.timeseries
    assert ts["body_height_m"][-1] > 0.05  # the body rises (the plate turns about the toe)
    assert s["takeoff_reason"] in ("toe_reaction_zero", "plantarflexion_limit")
    assert 0.0 < s["takeoff_time_s"] < params.force_peak_time_s
    assert s["takeoff_velocity_m_per_s"] > 0
    assert s["jump_height_m"] == pytest.approx(
        s["takeoff_velocity_m_per_s"] ** 2 / (2 * params.gravity_m_per_s2), rel=1e-12
    )
    assert ts["time_s"][-1] == pytest.approx(s["takeoff_time_s"])


def test_same_input_gives_bit_identical_output(mujoco_run):
    again = simulate("paper", "mujoco")
    for column, values in mujoco_run.timeseries.items():
        assert np.array_equal(values, again.timeseries[column]), column


def test_timestep_above_the_stability_bound_is_refused():
    with pytest.raises(ValueError, match="above the stability bound"):
        # the paper scenario's 0.5 kg bead: 1.8 / omega_max = 2.84 ms
        simulate("paper", "mujoco", timestep_s=3e-3)


def test_stiffer_tendon_lowers_the_default_step():
    # 4 k2 doubles the tendon stiffness at the peak force (g' = 2 sqrt(k2 F)), so the stiffest
    # mode is sqrt(2) faster; the default step drops with the bound instead of diverging.
    run = simulate("paper", "mujoco", tendon_quadratic_stiffness_N_per_m2=4 * 3.906e6)
    assert run.summary["timestep_s"] <= run.summary["stability_limit_timestep_s"]
    from mtc_mujoco.engines.mujoco.model import default_timestep_s

    assert run.summary["timestep_s"] < default_timestep_s("paper")
