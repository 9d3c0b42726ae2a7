"""The Moco cross-check of the optimal take-off speed (studies.optimal_moco): bad problems refused
before any work, and Moco's optimum on the package's OpenSim model against the forward OpenSim
run at maximal excitation, the best constant excitation.

The solve runs in this process when opensim loads here, and in a fresh one when an earlier test
loaded casadi (`studies.isolation`); opensim is not imported here, so either works.
"""

from __future__ import annotations

import importlib.util
import os
from dataclasses import replace

import numpy as np
import pytest

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies import optimal_moco

needs_opensim = pytest.mark.skipif(importlib.util.find_spec("opensim") is None,
                                   reason="opensim is not installed (the extra 'opensim')")
MESH = 25


@pytest.mark.parametrize("mesh", [optimal_moco.MIN_MESH_INTERVALS - 1, 25.5, True, -3])
def test_a_bad_mesh_is_refused_before_any_work(mesh):
    with pytest.raises(ArgumentError, match=r"<mesh> must be an integer >= "):
        optimal_moco.solve_moco(mesh=mesh)


def test_a_muscle_the_opensim_model_has_not_is_refused():
    with pytest.raises(ArgumentError, match="hill_curves degroote2016"):
        optimal_moco.solve_moco(Parameters(muscle_model="hill"), mesh=MESH)
    with pytest.raises(ArgumentError, match="muscle_model hill"):
        optimal_moco.solve_moco(Parameters(), mesh=MESH)


@pytest.fixture(scope="module")
def moco_and_forward(tmp_path_factory):
    """Moco's optimum on MESH intervals, solved in an empty working directory (with the files
    that directory holds afterwards), and the forward OpenSim run at maximal excitation."""
    from mtc_mujoco.engines.simulate import simulate

    params = optimal_moco.moco_params()
    folder, here = tmp_path_factory.mktemp("moco_cwd"), os.getcwd()
    os.chdir(folder)
    try:
        jump = optimal_moco.solve_moco(params, mesh=MESH)
    finally:
        os.chdir(here)
    forward = simulate("free", "opensim", params=replace(params, hill_activation="maximal"),
                       hill_curves="degroote2016")
    return params, jump, sorted(os.listdir(folder)), forward.summary


@needs_opensim
@pytest.mark.slow  # a Moco solve on 25 intervals and a forward OpenSim run
def test_moco_converges_to_a_take_off_at_the_limit(moco_and_forward):
    params, jump, leftovers, _ = moco_and_forward
    assert jump["solver"]["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert jump["solver"]["mesh_intervals"] == MESH
    assert jump["solver"]["transcription"] == "hermite-simpson"
    assert leftovers == []  # Moco's stop file went to a temporary folder
    ts = jump["timeseries"]
    # Hermite-Simpson: the mesh points and the interval midpoints
    assert all(len(ts[key]) == 2 * MESH + 1 for key in ts)
    # the final bound holds to IPOPT's constraint tolerance (1e-6 rad)
    assert abs(ts["foot_angle_rad"][-1] - params.plantarflexion_limit_rad) < 1e-5
    assert ts["time_s"][-1] == pytest.approx(jump["takeoff_time_s"], abs=1e-12)
    # the control's bounds, to IPOPT's bound tolerance
    assert np.all(ts["excitation"] >= params.hill_minimum_activation - 1e-6)
    assert np.all(ts["excitation"] <= 1.0 + 1e-6)
    g = params.gravity_m_per_s2
    v = jump["takeoff_velocity_m_per_s"]
    assert jump["jump_height_m"] == pytest.approx(v * v / (2.0 * g), rel=1e-12)
    assert np.isfinite(jump["min_toe_reaction_N"])


@needs_opensim
@pytest.mark.slow  # shares the solve above
def test_moco_optimum_is_at_least_the_maximal_constant_excitation(moco_and_forward):
    _, jump, _, forward = moco_and_forward
    # u = 1 from t = 0 is a feasible control of the same problem (up to De Groote's tanh
    # switch, which at u = 1 keeps the activation's time constant to within tanh's tail), so
    # the optimum reaches at least its speed; the margin 1e-3 m/s (0.13 %) covers the
    # collocation's discretisation of that run on 25 intervals.
    assert jump["takeoff_velocity_m_per_s"] >= forward["takeoff_velocity_m_per_s"] - 1e-3
