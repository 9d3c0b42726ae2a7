"""The error hierarchy (core.errors) and the refusals the run plan makes before any work: one
root, the two kinds the command line maps to exit statuses, one line each."""

from __future__ import annotations

import pytest

import mtc_mujoco
from mtc_mujoco.core.errors import (
    ArgumentError,
    MissingDependency,
    MtcError,
    ResultRefused,
    RunFailure,
    SimulationDiverged,
    UnsupportedRun,
)
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.registry import estimate_plans_s, make_plan, plan_variant


def test_one_root_and_two_kinds():
    for kind in (ArgumentError, UnsupportedRun):
        assert issubclass(kind, MtcError) and issubclass(kind, ValueError)
    for kind in (RunFailure, MissingDependency, SimulationDiverged, ResultRefused):
        assert issubclass(kind, MtcError) and issubclass(kind, RuntimeError)
    error = ArgumentError("use a smaller <timestep_s>")
    assert str(error) == "use a smaller timestep_s"
    assert error.render({"timestep_s": "--timestep"}) == "use a smaller --timestep"


def test_bad_parameters_are_argument_errors():
    for bad in ({"body_mass_kg": -1.0}, {"tendon_law": "rubber"}):
        with pytest.raises(ArgumentError):
            Parameters(**bad)
    with pytest.raises(ArgumentError, match="unknown parameter 'mass'"):
        mtc_mujoco.simulate("paper", "analytic", mass=1.0)


def test_a_single_run_steps_on_the_cpu():
    plan = make_plan("paper", "mujoco")
    warp = type(plan)(**{**plan.__dict__, "backend": "warp"})
    with pytest.raises(UnsupportedRun, match="single run steps on the CPU"):
        mtc_mujoco.run_plan(warp)


def test_the_sweep_estimate_costs_each_plan_on_its_own():
    # The Hill muscle's bond graph runs on the numeric engine (5e-4 s a sample against 5e-6 s):
    # the order of the plans must not change the total.
    base = make_plan("paper", "bondgraph")
    eq1 = plan_variant(base, Parameters())
    hill = plan_variant(base, Parameters(muscle_model="hill"))
    assert estimate_plans_s([eq1, hill]) == estimate_plans_s([hill, eq1])
    assert estimate_plans_s([eq1, hill]) > 50 * estimate_plans_s([eq1, eq1])


def test_clip_and_viewer_refuse_what_they_cannot_draw():
    from mtc_mujoco.outputs.rendering import render_clip
    from mtc_mujoco.outputs.viewer import view_plan

    graph = make_plan("paper", "bondgraph")
    with pytest.raises(ArgumentError, match="bondgraph plan; a clip draws a MuJoCo run"):
        render_clip(plan=graph)
    with pytest.raises(ArgumentError, match="drop engine"):
        render_clip(engine="mujoco")
    with pytest.raises(ArgumentError, match="not the run's"):
        render_clip(plan=make_plan("free", "mujoco"), scenario="paper")
    with pytest.raises(ArgumentError, match="the viewer runs MuJoCo"):
        view_plan(graph)


def test_a_start_the_muscle_could_not_give_is_refused():
    # The bound: F_max l2 (sin theta_lim - sin theta_0) = 2600 N x 0.2 m x sin(50 deg) = 398.3 J
    # from rest; a 100 m/s start carries 1/2 x 40 kg x 100^2 = 2e5 J (it would report a 500 m jump).
    from mtc_mujoco.core.invariants import muscle_work_bound_J

    bound = muscle_work_bound_J(Parameters())
    assert abs(bound - 2600.0 * 0.2 * 0.766044443118978) < 1e-9
    with pytest.raises(ArgumentError, match="exceeds all the work the muscle can do"):
        make_plan("free", "bondgraph", initial_body_velocity_m_per_s=100.0)
    # the counter-movement start (1.8 J) and a start just under the bound run
    make_plan("free", "bondgraph", counter_movement=True)
    under = (2 * bound / 40.0) ** 0.5 * 0.99
    make_plan("free", "mujoco", initial_body_velocity_m_per_s=-under)
