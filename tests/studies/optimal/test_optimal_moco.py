"""The Moco cross-check of the optimal take-off speed (studies.optimal.moco): bad problems refused
before any work, and Moco's optimum on the package's OpenSim model against the forward OpenSim
run at maximal excitation, the best constant excitation.

The solve runs in this process when opensim loads here, and in a fresh one when an earlier test
loaded casadi (`core.isolation`); opensim is not imported here, so either works.
"""

from __future__ import annotations

import importlib.util
import os

import numpy as np
import pytest

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal import moco as optimal_moco
from mtc_mujoco.studies.optimal import moco_forward

needs_opensim = pytest.mark.skipif(importlib.util.find_spec("opensim") is None,
                                   reason="opensim is not installed (the extra 'opensim')")
MESH = 25


@pytest.mark.parametrize("mesh", [optimal_moco.MIN_MESH_INTERVALS - 1, 25.5, True, -3])
def test_a_bad_mesh_is_refused_before_any_work(mesh):
    lowest = optimal_moco.MIN_MESH_INTERVALS
    with pytest.raises(ArgumentError, match=rf"^mesh must be an integer >= {lowest}, got "):
        optimal_moco.solve_moco(mesh=mesh)


def test_a_muscle_the_opensim_model_has_not_is_refused():
    with pytest.raises(ArgumentError, match="hill_curves degroote2016"):
        optimal_moco.solve_moco(Parameters(muscle_model="hill"), mesh=MESH)
    with pytest.raises(ArgumentError, match="muscle_model hill"):
        optimal_moco.solve_moco(Parameters(), mesh=MESH)


@pytest.fixture(scope="module")
def moco_and_forward(tmp_path_factory):
    """Moco's optimum on MESH intervals, solved in an empty working directory (with the files
    that directory holds afterwards), the Moco model's own forward run at u = 1, and the OpenSim
    engine's forward run at maximal excitation (the package's activation dynamics)."""
    params = optimal_moco.moco_params()
    folder, here = tmp_path_factory.mktemp("moco_cwd"), os.getcwd()
    os.chdir(folder)
    try:
        jump = optimal_moco.solve_moco(params, mesh=MESH)
    finally:
        os.chdir(here)
    same_model = moco_forward.maximal_excitation_forward(params)
    # in a fresh process where an earlier test loaded casadi (`core.isolation`)
    engine = moco_forward.engine_maximal_summary(params)
    return params, jump, sorted(os.listdir(folder)), same_model, engine


@needs_opensim
@pytest.mark.slow  # a Moco solve on 25 intervals (about 90 s) and two forward OpenSim runs
def test_moco_converges_to_a_take_off_at_the_limit(moco_and_forward):
    params, jump, leftovers, _, _ = moco_and_forward
    assert jump.solver_stats.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert jump.solver_stats.mesh_intervals == MESH
    assert jump.solver_stats.transcription == "hermite-simpson"
    assert leftovers == []  # Moco's stop file went to a temporary folder
    ts = jump.timeseries
    # Hermite-Simpson: the mesh points and the interval midpoints
    assert all(len(ts[key]) == 2 * MESH + 1 for key in ts)
    # the final bound holds to IPOPT's constraint tolerance (1e-6 rad)
    assert abs(ts["foot_angle_rad"][-1] - params.plantarflexion_limit_rad) < 1e-5
    assert ts["time_s"][-1] == pytest.approx(jump.takeoff_time_s, abs=1e-12)
    # the control's bounds, to IPOPT's bound tolerance
    assert np.all(ts["excitation"] >= params.hill_minimum_activation - 1e-6)
    assert np.all(ts["excitation"] <= 1.0 + 1e-6)
    g = params.gravity_m_per_s2
    v = jump.takeoff_velocity_m_per_s
    assert jump.jump_height_m == pytest.approx(v * v / (2.0 * g), rel=1e-12)
    assert np.isfinite(jump.least_toe_reaction_N)


# Hermite-Simpson's error in the take-off speed on 25 intervals: the optima on 25 and 50
# intervals differ by 1.6e-4 m/s (measured); the forward runs' integrator (accuracy 1e-7) is
# far below it. The margin is three times that difference.
MESH_MARGIN_M_PER_S = 5e-4
# De Groote's tanh switch slows the activation's last rise at u = 1 (by 1e-3 of activation at
# most, measured against the package's step switch): the Moco model's forward run at u = 1
# takes off 2.4e-4 m/s slower than the OpenSim engine's (measured); the margin covers that
# plus the mesh's.
SWITCH_MARGIN_M_PER_S = 1e-3


@needs_opensim
@pytest.mark.slow  # shares the solve above
def test_moco_optimum_is_at_least_the_maximal_constant_excitation(moco_and_forward):
    _, jump, _, same_model, engine = moco_and_forward
    v = jump.takeoff_velocity_m_per_s
    # u = 1 from t = 0 is a feasible control of the same problem: the optimum reaches it
    assert v >= same_model["takeoff_velocity_m_per_s"] - MESH_MARGIN_M_PER_S
    # the optimum is that control (u = 1 but for its last, ineffective values: measured), so it
    # takes off when the forward run does, to the mesh's error (measured 4e-5 relative)
    assert jump.takeoff_time_s == pytest.approx(same_model["takeoff_time_s"], rel=1e-3)
    # and the engine's maximal run, with the package's activation dynamics
    assert v >= engine["takeoff_velocity_m_per_s"] - SWITCH_MARGIN_M_PER_S


@needs_opensim
@pytest.mark.slow  # the guess's forward run and three IPOPT iterations (about 15 s)
def test_a_solve_that_does_not_converge_is_a_run_failure_in_one_line():
    with pytest.raises(RunFailure, match=r"^Moco did not converge \(Maximum_Iterations_Exceeded\) "
                                         r"after 3 iterations") as caught:
        optimal_moco.solve_moco(mesh=optimal_moco.MIN_MESH_INTERVALS, max_iterations=3)
    assert "\n" not in str(caught.value)


@needs_opensim
@pytest.mark.slow  # Moco on 20 intervals (about 25 s) and the package's search and solve
def test_the_reports_cross_check_converges_from_quiet_standing_and_agrees():
    from mtc_mujoco.studies.optimal.options import MOCO_MESH, OptimalOptions
    from mtc_mujoco.studies.optimal.study import MocoTask, run_moco

    result = run_moco(MocoTask(params=Parameters(hill_curves="degroote2016"), mesh=MOCO_MESH))
    assert not isinstance(result, str), result  # a message: Moco did not converge
    assert result.mesh_intervals == MOCO_MESH
    assert result.own_mesh_intervals == OptimalOptions().mesh_intervals
    # the package on its own mesh against Moco on its coarser one: the tanh switch and both
    # meshes' errors, the margin of the u = 1 comparison above (measured: 1.6e-4 m/s)
    assert abs(result.moco_takeoff_velocity_m_per_s
               - result.own_takeoff_velocity_m_per_s) <= SWITCH_MARGIN_M_PER_S
    # the take-off to the forward runs' tolerance above (measured: 6e-4 relative)
    assert result.moco_takeoff_time_s == pytest.approx(result.own_takeoff_time_s, rel=1e-3)
