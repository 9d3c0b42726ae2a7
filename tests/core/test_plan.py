"""The run plan (core.plan) and the registry that makes it (engines.registry): choices checked
once, defaults resolved by the engine's step rule, capabilities refused in one line, the plan
carried into results and files."""

from __future__ import annotations

import json
import math
import pickle

import pytest

import mtc_mujoco
from mtc_mujoco.core.errors import ArgumentError, MtcError, UnsupportedRun
from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.engines.mujoco import steps
from mtc_mujoco.engines.registry import REGISTRY, get_engine, make_plan, plan_variant


def test_every_engine_is_registered_by_name():
    assert set(REGISTRY) == {"analytic", "bondgraph", "mujoco", "opensim"}
    for name, engine in REGISTRY.items():
        assert engine.name == name and get_engine(name) is engine
    with pytest.raises(ArgumentError, match="unknown engine 'muj'"):
        get_engine("muj")


def test_defaults_are_resolved_by_the_engines_rule():
    # Table 1's window pi/omega; MuJoCo's scenario steps (2.5 ms paper, 0.8 ms free, 0.8 ms for
    # the Hill muscle's free run, 0.1 ms for its maximal-effort jump); the graphs' 1e-4 s
    # output grid.
    plan = make_plan("paper", "mujoco")
    assert plan.duration_s == math.pi / 5.5 and not plan.duration_given
    assert plan.timestep_s == 2.5e-3 and not plan.timestep_given
    assert plan.stability_limit_s == steps.stability_limit_s(plan.params, "paper")
    assert make_plan("free", "mujoco").timestep_s == 8e-4
    assert make_plan("free", "mujoco", muscle_model="hill").timestep_s == 8e-4
    maximal = make_plan("free", "mujoco", muscle_model="hill", hill_activation="maximal")
    assert maximal.timestep_s == steps.HILL_JUMP_TIMESTEP_S
    graph = make_plan("paper", "bondgraph")
    assert graph.timestep_s == 1e-4 and graph.stability_limit_s is None
    assert len(graph.times) == graph.samples == 5713


def test_a_stiff_tendon_lowers_the_default_step_and_refuses_a_larger_one():
    stiff = {"tendon_quadratic_stiffness_N_per_m2": 4e7}
    plan = make_plan("paper", "mujoco", **stiff)
    assert plan.timestep_s == plan.stability_limit_s < 2.5e-3
    with pytest.raises(ArgumentError, match="above the stability bound"):
        make_plan("paper", "mujoco", timestep_s=2.5e-3, **stiff)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"scenario": "free", "engine": "analytic"}, "free scenario runs on engine mujoco"),
        ({"engine": "analytic", "muscle_model": "hill"}, "closed form .* no muscle_model 'hill'"),
        ({"engine": "mujoco", "pivot": "ankle"}, "toe-pivot mechanism"),
        ({"engine": "mujoco", "muscle_model": "hill", "hill_curves": "degroote2016"},
         "MuJoCo model has no hill_curves 'degroote2016'"),
        ({"engine": "opensim", "muscle_model": "hill", "hill_curves": "mujoco"},
         "OpenSim model has no hill_curves 'mujoco'"),
        ({"engine": "opensim", "tendon_law": "thelen"}, "OpenSim model has no tendon_law"),
        ({"engine": "bondgraph", "backend": "warp"}, "bond-graph engine has no backend 'warp'"),
        ({"scenario": "free", "engine": "bondgraph", "pivot": "ankle"}, "about the toe"),
    ],
)
def test_a_capability_the_engine_lacks_is_refused_in_one_line(kwargs, message):
    with pytest.raises(UnsupportedRun, match=message) as error:
        make_plan(**kwargs)
    assert "\n" not in str(error.value) and isinstance(error.value, MtcError)


def test_counter_movement_is_a_run_option():
    plan = make_plan("free", "mujoco", counter_movement=True)
    assert plan.counter_movement
    for name, value in COUNTER_MOVEMENT_START.items():
        assert getattr(plan.params, name) == value
    with pytest.raises(ArgumentError, match="applies to the free scenario"):
        make_plan("paper", "mujoco", counter_movement=True)
    with pytest.raises(ArgumentError, match="drop it or initial_foot_angle_rad"):
        make_plan("free", "mujoco", counter_movement=True, initial_foot_angle_rad=-0.1)
    result = mtc_mujoco.simulate("free", "bondgraph", counter_movement=True)
    assert result.summary["initial_body_velocity_m_per_s"] == -0.3


def test_a_plan_is_frozen_hashable_picklable_and_written_with_its_run(tmp_path):
    plan = make_plan("free", "mujoco", body_mass_kg=50.0)
    assert pickle.loads(pickle.dumps(plan)) == plan
    assert hash(plan) == hash(pickle.loads(pickle.dumps(plan)))
    with pytest.raises(AttributeError):
        plan.engine = "bondgraph"  # type: ignore[misc]
    result = mtc_mujoco.run_plan(plan)
    assert result.plan == plan
    result.write(tmp_path / "run")
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert written["plan"] == plan.to_dict()
    again = RunPlan.from_dict(written["plan"], written["parameters"])
    assert again == plan
    loaded = mtc_mujoco.load(tmp_path / "run")
    assert loaded.plan == plan
    assert loaded.summary == result.summary  # json round-trips floats exactly (repr)
    rerun = mtc_mujoco.run_plan(loaded.plan)
    assert rerun.summary == result.summary


def test_load_refuses_a_folder_without_a_run(tmp_path):
    with pytest.raises(ArgumentError, match="summary.json is missing"):
        mtc_mujoco.load(tmp_path)


def test_a_variant_keeps_the_given_settings_and_resolves_its_own():
    base = make_plan("paper", "mujoco", duration_s=0.3)
    variant = plan_variant(base, Parameters(force_frequency_rad_per_s=11.0, muscle_model="hill"))
    assert variant.duration_s == 0.3 and variant.duration_given
    assert variant.timestep_s == steps.default_timestep_s("paper", variant.params)
    free_window = plan_variant(make_plan("paper", "bondgraph"),
                               Parameters(force_frequency_rad_per_s=11.0))
    assert free_window.duration_s == math.pi / 11.0


def test_a_loaded_plan_keeps_the_weight_following_the_mass(tmp_path):
    mtc_mujoco.simulate("paper", "analytic").write(tmp_path / "run")
    params = mtc_mujoco.load(tmp_path / "run").plan.params
    assert params.replace(body_mass_kg=60.0).body_weight_N == 600.0
    explicit = mtc_mujoco.simulate("paper", "analytic", body_weight_N=500.0)
    explicit.write(tmp_path / "explicit")
    again = mtc_mujoco.load(tmp_path / "explicit").plan.params
    assert again.replace(body_mass_kg=60.0).body_weight_N == 500.0


def test_a_sweep_folder_records_its_base_run_however_given(tmp_path):
    specs = [("body_mass_kg", [40.0, 50.0])]
    base = Parameters(force_offset_N=1500.0)
    mtc_mujoco.sweep("paper", "analytic", specs, tmp_path, params=base, plots=None)
    record = json.loads((tmp_path / "sweep.json").read_text())
    assert record["base"] == {"force_offset_N": 1500.0}
    again = mtc_mujoco.sweep("paper", "analytic", specs, tmp_path, force_offset_N=1500.0,
                             plots=None)
    assert (again.ran, again.skipped) == (0, 2)  # the same base run, given another way
    with pytest.raises(ArgumentError, match="other settings"):
        mtc_mujoco.sweep("paper", "analytic", specs, tmp_path, plots=None)
    with pytest.raises(ArgumentError, match="both swept and set"):
        mtc_mujoco.sweep("paper", "analytic", specs, tmp_path / "b", body_mass_kg=45.0)
