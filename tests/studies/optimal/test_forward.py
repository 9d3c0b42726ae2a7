"""The optimal jump's model run forward as a batch (studies.optimal.forward): against the bond
graph (the same equations, an error-controlled solver), MuJoCo (another engine) and its own
step."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import Parameters
from mtc_mujoco.studies.optimal import forward
from mtc_mujoco.studies.optimal.model import JumpModel
from mtc_mujoco.studies.optimal.problem import standing_params
from mtc_mujoco.studies.optimal.schedules import counter_movement_schedules

ONSETS = np.array([0, 39])  # onsets 5 ms and 0.2 s of the family
WINDOW_S = 0.42  # past both take-offs (0.21 s and 0.37 s)


def _family(params: Parameters):
    return counter_movement_schedules(params.hill_minimum_activation, 0.3).take(ONSETS)


def test_the_batch_converges_with_its_step():
    params = standing_params(Parameters(muscle_model="hill"))
    schedules = _family(params)
    coarse = forward.run_batch(JumpModel(params), schedules, WINDOW_S)
    fine = forward.run_batch(JumpModel(params), schedules, WINDOW_S, step_s=forward.STEP_S / 2)
    # RK4 at 0.5 ms against 0.25 ms: the rise to 1e-4 relative (measured 1e-5), far below
    # the search's 0.1 % margin
    assert_allclose(coarse.rise_m, fine.rise_m, rtol=1e-4)
    assert_allclose(coarse.takeoff_time_s, fine.takeoff_time_s, atol=1e-4)


def test_the_batch_is_mujocos_jump_to_its_bead():
    """The same held excitations on MuJoCo's batch (its own integrator, a 0.05 kg junction
    bead and a soft loop closure)."""
    from mtc_mujoco.engines.mujoco.batch import run_plans
    from mtc_mujoco.studies.optimal.search import mujoco_plans

    params = standing_params(Parameters(muscle_model="hill"))
    schedules = _family(params)
    runs = forward.run_batch(JumpModel(params), schedules, WINDOW_S)
    rows = run_plans(mujoco_plans(params, schedules, WINDOW_S))
    rises = [row.summary["body_rise_peak_m"] for row in rows]
    # MuJoCo's rise against the massless junction's: within 0.2 % (its flight differs by a
    # few per cent under any drive; the rise, mostly contact, by 0.06 % at onset 0.2 s:
    # measured)
    assert_allclose(rises, runs.rise_m, rtol=2e-3)


@pytest.mark.slow  # the bond graph's error-controlled runs, one per curve set (~40-120 s)
@pytest.mark.parametrize("curves", ["mujoco", "degroote2016"])
def test_the_batch_is_the_bond_graphs_jump(curves):
    from mtc_mujoco.engines.simulate import simulate

    params = standing_params(Parameters(muscle_model="hill", hill_curves=curves))
    schedules = _family(params).take(np.array([1]))  # onset 0.2 s
    runs = forward.run_batch(JumpModel(params), schedules, 0.5)
    graph = simulate("free", "bondgraph", params=params.replace(hill_activation="excitation"),
                     drive=schedules.table(0, 0.5), duration_s=0.5).summary
    # the same equations, RK4 at 0.5 ms against LSODA at rtol 1e-10: the rise to 1e-4
    # relative (measured 2e-6 on MuJoCo's curves), the take-off to 0.1 ms
    assert_allclose(runs.rise_m[0], graph["body_rise_peak_m"], rtol=1e-4)
    assert_allclose(runs.takeoff_time_s[0], graph["takeoff_event_time_s"], atol=1e-4)


def test_the_rise_is_the_highest_point_not_a_contact_peak_plus_the_flight():
    """Two runs by hand: one higher in contact (0.30 m) than its flight's top (0.10 m + 0.05 m),
    one whose flight's top (0.10 m + 0.20 m) is above its contact peak (0.12 m)."""
    model = JumpModel(standing_params(Parameters(muscle_model="hill")))
    g = model.params.gravity_m_per_s2
    v = np.sqrt(2.0 * g * np.array([0.05, 0.20]))  # flights of 0.05 m and 0.20 m
    h = np.array([[0.0, 0.30, 0.10, np.nan], [0.0, 0.12, 0.10, np.nan]])
    keep = {"h": h, "v": np.zeros_like(h), "theta": np.zeros_like(h), "R": np.ones_like(h)}
    out = {"t": np.array([0.3, 0.3]), "reason": np.array(["toe_reaction_zero"] * 2),
           "v": v, "h": np.array([0.10, 0.10])}
    runs = forward._runs(model, out, keep, np.linspace(0.0, 0.3, 4))
    # exact sums of the numbers above, to rounding
    assert_allclose(runs.rise_m, [0.30, 0.30], rtol=1e-12)
