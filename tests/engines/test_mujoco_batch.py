"""Variants without a compile, and batched runs: the same models and the same rows, bit for bit."""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.validation import ArgumentError
from mtc_mujoco.engines.mujoco.batch import run_on_models, run_plans
from mtc_mujoco.engines.mujoco.model import build_model
from mtc_mujoco.engines.mujoco.structure import structure
from mtc_mujoco.engines.mujoco.variants import (
    apply_batch,
    apply_parameters,
    diff_models,
    template,
    variant_model,
)
from mtc_mujoco.engines.registry import make_plan, plan_variant
from mtc_mujoco.engines.simulate import simulate

# Written from the template, these place only the renderer's camera and stay the defaults'.
RENDER_ONLY = {"stat.center", "stat.extent", "stat.meansize"}


def _random_variants(count: int, seed: int) -> list[Parameters]:
    rng = np.random.default_rng(seed)
    return [
        Parameters(
            body_mass_kg=rng.uniform(30, 60),
            toe_to_heel_m=rng.uniform(0.18, 0.24),
            force_amplitude_N=rng.uniform(800, 1300),
            junction_mass_kg=rng.uniform(0.05, 0.5),
            paper_junction_mass_kg=rng.uniform(0.05, 2.0),
            foot_mass_kg=rng.uniform(0.05, 0.3),
            shank_length_m=rng.uniform(0.35, 0.5),
            tendon_law="linear" if i % 3 == 0 else "quadratic",
        )
        for i in range(count)
    ]


def _hill_variants(count: int, seed: int, activation: str) -> list[Parameters]:
    """Hill muscles with their fields and the geometry varied (the structure's numbers)."""
    rng = np.random.default_rng(seed)
    return [
        Parameters(
            muscle_model="hill",
            hill_activation=activation,
            hill_max_isometric_force_N=rng.uniform(9000.0, 13000.0),
            hill_optimal_fibre_length_m=rng.uniform(0.044, 0.054),
            hill_pennation_rad=rng.uniform(0.1, 0.45),
            hill_activation_time_constant_s=rng.uniform(0.005, 0.03),
            hill_deactivation_time_constant_s=rng.uniform(0.03, 0.06),
            hill_start_fibre_length_per_optimal=rng.uniform(0.92, 1.0),
            body_mass_kg=rng.uniform(30, 60),
            toe_to_heel_m=rng.uniform(0.18, 0.24),
            shank_length_m=rng.uniform(0.35, 0.5),
            junction_mass_kg=rng.uniform(0.05, 0.5),
            foot_mass_kg=rng.uniform(0.05, 0.3),
            initial_foot_angle_rad=rng.uniform(-0.15, 0.0),  # moves the free start's muscle line
        )
        for _ in range(count)
    ]


def _thelen_variants(count: int, seed: int) -> list[Parameters]:
    """Thelen tendons (the spline's pieces rewritten) with the geometry varied."""
    rng = np.random.default_rng(seed)
    return [
        Parameters(
            tendon_law="thelen",
            thelen_strain_at_max_force=rng.uniform(0.035, 0.07),
            thelen_max_force_N=rng.uniform(8000.0, 13000.0),
            tendon_slack_length_m=rng.uniform(0.22, 0.28),
            body_mass_kg=rng.uniform(30, 60),
            toe_to_heel_m=rng.uniform(0.18, 0.24),
            paper_junction_mass_kg=rng.uniform(0.05, 2.0),
            force_amplitude_N=rng.uniform(800, 1300),
        )
        for _ in range(count)
    ]


VARIANTS = {
    "eq1": lambda seed: _random_variants(8, seed),
    "hill_derived": lambda seed: _hill_variants(4, seed, "derived"),
    "hill_dynamics": lambda seed: _hill_variants(4, seed, "dynamics"),
    # the excitation modes share the dynamics' structure: a batch may mix them
    "hill_excitation_modes": lambda seed: (
        _hill_variants(2, seed, "maximal")
        + [p.replace(hill_excitation=0.6, hill_excitation_initial=0.05,
                     hill_excitation_onset_s=0.05) for p in _hill_variants(1, seed, "excitation")]
        + _hill_variants(1, seed + 1, "dynamics")
    ),
    "thelen": lambda seed: _thelen_variants(4, seed),
    "hill_thelen": lambda seed: [p.replace(tendon_law="thelen") for p in _hill_variants(2, seed,
                                                                                       "derived")],
}


def _plan(scenario: str, params: Parameters, step: float = 8e-4) -> RunPlan:
    """A MuJoCo plan of these parameters at this step [s] (made directly: the writes are held
    to the compile at any step)."""
    return RunPlan(scenario, "mujoco", params, params.half_period_s, step, timestep_given=True)


@pytest.mark.parametrize("kind", sorted(VARIANTS))
@pytest.mark.parametrize("scenario", ["paper", "free"])
def test_written_variant_is_the_spec_compile(scenario, kind):
    """Every numeric field of the model (arrays, opt, stat) equals the compiler's, exactly:
    a numbers-only write into a copy of the structure's template plus mj_setConst reproduces
    what MjSpec.compile derives, for every structure (Eq. 1, the Hill muscle with and without
    activation dynamics, the Thelen tendon's spline)."""
    variants = VARIANTS[kind](1 if scenario == "paper" else 2)
    assert len({structure(p, scenario) for p in variants}) == 1
    for i, params in enumerate(variants):
        step = 2e-4 + 1e-4 * i
        written = variant_model(_plan(scenario, params, step))
        compiled = build_model(scenario, params=params, timestep_s=step)
        differ = set(diff_models(written, compiled)) - RENDER_ONLY
        assert not differ, (i, {k: diff_models(written, compiled)[k] for k in differ})


def test_structure_names_only_what_the_compile_depends_on():
    paper = structure(Parameters(), "paper")
    assert structure(Parameters(tendon_law="linear", hill_activation="dynamics"), "paper") == paper
    assert structure(Parameters(), "free") != paper
    hill = structure(Parameters(muscle_model="hill"), "paper")
    dynamics = structure(Parameters(muscle_model="hill", hill_activation="dynamics"), "paper")
    assert len({paper, hill, dynamics, structure(Parameters(tendon_law="thelen"), "paper")}) == 4
    assert template(dynamics).na == 1 and template(hill).na == 0
    with pytest.raises(ArgumentError, match="Structure"):
        template("paper")


def test_a_mixed_structure_batch_is_refused():
    """apply_batch writes one structure's variants; a mixed list is refused before any write."""
    params_list = [Parameters(), Parameters(muscle_model="hill")]
    base = template(structure(params_list[0], "paper"))
    models = [copy.copy(base) for _ in params_list]
    with pytest.raises(ValueError, match="one model structure; variant 1"):
        apply_batch(models, mujoco.MjData(base), [_plan("paper", p) for p in params_list])
    assert not diff_models(models[0], base)


def test_a_copy_of_another_structure_is_refused():
    """A Hill variant written into an Eq. 1 copy would keep the force actuator's gain type."""
    model = copy.copy(template(structure(Parameters(), "paper")))
    with pytest.raises(ValueError, match="must be copies"):
        hill = _plan("paper", Parameters(muscle_model="hill"))
        apply_parameters(model, mujoco.MjData(model), hill)
    thelen = copy.copy(template(structure(Parameters(tendon_law="thelen"), "paper")))
    with pytest.raises(ValueError, match="data of its size"):  # mj_setConst would overrun it
        spline = _plan("paper", Parameters(tendon_law="thelen"))
        apply_parameters(thelen, mujoco.MjData(model), spline)


def test_diff_models_sees_a_difference():
    a = build_model("paper")
    b = build_model("paper", body_mass_kg=41.0)
    assert {"body_mass", "body_inertia"} <= set(diff_models(a, b))


def _spec_compiled_run(plan) -> dict:
    """The plan's run on a model compiled from its own spec (not a written template copy),
    through the engine's roll-out and measurement (`batch.run_on_models`)."""
    model = build_model(plan.scenario, params=plan.params, timestep_s=plan.timestep_s)
    row = run_on_models([plan], [model], want_series=False)[0]
    assert row.ok, row.error
    return row.summary


@pytest.mark.parametrize("scenario", ["paper", "free"])
def test_batch_rows_are_the_spec_compiled_runs(scenario):
    """A batch (written models, one rollout call, vectorised paper summary) gives each variant
    exactly the summary of a spec-compiled, one-by-one run; `simulate` (a batch of one) too."""
    rng = np.random.default_rng(3)
    variants = [
        Parameters(body_mass_kg=rng.uniform(30, 60), force_amplitude_N=rng.uniform(800, 1300),
                   tendon_law="linear" if i == 1 else "quadratic")
        for i in range(3)
    ]
    base = make_plan(scenario, "mujoco")
    plans = [plan_variant(base, params) for params in variants]
    rows = [row.summary for row in run_plans(plans)]
    for params, plan, row in zip(variants, plans, rows, strict=True):
        reference = _spec_compiled_run(plan)
        assert list(row) == list(reference)
        assert row == reference
        single = simulate(scenario, "mujoco", params=params).summary
        single.pop("parameters")
        assert single == row


def test_mixed_steps_in_one_batch():
    """Variants needing different steps (a stiffer tendon lowers the bound) are grouped, and each
    row still is its single run."""
    variants = [Parameters(), Parameters(tendon_quadratic_stiffness_N_per_m2=4e7), Parameters()]
    base = make_plan("paper", "mujoco")
    rows = [row.summary for row in run_plans([plan_variant(base, p) for p in variants])]
    assert rows[0]["timestep_s"] != rows[1]["timestep_s"]
    for params, row in zip(variants, rows, strict=True):
        single = simulate("paper", "mujoco", params=params).summary
        single.pop("parameters")
        assert single == row


@pytest.mark.parametrize("overrides", [{}, {"muscle_model": "hill"}, {"tendon_law": "thelen"}],
                         ids=["eq1", "hill", "thelen"])
def test_a_paper_runs_positions_are_its_states_bit_for_bit(overrides):
    # The paper run reads its positions at t_k from the jointpos sensors, not from a state
    # recorded at every step: the two must be the same doubles (the clip's frames use them).
    from mtc_mujoco.engines.mujoco import batch
    from mtc_mujoco.engines.mujoco.variants import model_index

    plan = make_plan("paper", "mujoco", **overrides)
    key = structure(plan.params, plan.scenario)
    assert model_index(key).qpos_sensors is not None  # every joint has its position sensor
    model = variant_model(plan)
    initial = batch.thread_runner().initial_states([model], [plan], key)
    ctrl = batch.controls([plan], plan.times)
    _, states = batch.thread_runner().roll([model], initial, ctrl, key, want_states=True)
    from_states = batch._positions(initial[0], states[0], model.nq)
    sensed = run_plans([plan], want_series=True)[0].arrays["qpos"]
    assert sensed.shape == (plan.samples, model.nq)
    assert np.array_equal(sensed, from_states)  # exact: both copy data.qpos
