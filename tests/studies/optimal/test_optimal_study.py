"""The optimal jump's study (studies.optimal.study): the tendon sweep's tendons, a job in a
worker, and the workers' order."""

from __future__ import annotations

import importlib.util

import pytest

from mtc_mujoco import Parameters
from mtc_mujoco.core.isolation import map_apart
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.options import (
    K2_FACTORS,
    SEARCH_MARGIN,
    SWEEP_CURVES,
    OptimalOptions,
)
from mtc_mujoco.studies.optimal.study import (
    OptimalJob,
    run_jobs,
    tendon_label,
    tendon_sweep_params,
)

HILL = Parameters(muscle_model="hill")


def test_the_sweep_runs_from_the_calibrated_tendon_to_thelens():
    tendons = tendon_sweep_params(HILL)
    assert len(tendons) == len(K2_FACTORS) + 1
    assert tendons[0] == HILL and tendons[-1].tendon_law == "thelen"
    stiffness = []
    for params in tendons:
        law = tendon_law(params)
        stiffness.append(float(law.stiffness(law.elongation(2600.0))))
    # the quadratic law's stiffness at a force grows as sqrt(k2): 2 sqrt(k2 F)
    for factor, s in zip(K2_FACTORS, stiffness, strict=False):
        assert s == pytest.approx(stiffness[0] * factor**0.5, rel=1e-9)
    # OpenSim's Thelen tendon is about as stiff at 2600 N as the stiffest quadratic one
    assert stiffness[-1] == pytest.approx(stiffness[-2], rel=0.05)
    assert "Thelen" in tendon_label(tendons[-1])


def _square(x: int) -> int:
    return x * x


def test_workers_return_in_the_items_order():
    assert map_apart(_square, [3, 1, 2], workers=2) == [9, 1, 4]
    assert map_apart(_square, [], workers=2) == []


@pytest.mark.skipif(importlib.util.find_spec("casadi") is None, reason="casadi missing")
@pytest.mark.slow  # two searches and solves in spawned workers, the stiffest tendon (~1 min)
def test_a_stiff_tendons_optimum_is_found_in_a_worker():
    stiff = tendon_sweep_params(HILL)[-2]  # 32 times the calibrated k2
    options = OptimalOptions(problem="squat", search_runs=256, starts=2, mesh_intervals=100,
                             hill_curves=SWEEP_CURVES)  # the sweep's curves
    jobs = [OptimalJob(label=f"{t.tendon_quadratic_stiffness_N_per_m2:g}", params=t,
                       options=options) for t in (HILL, stiff)]
    results = run_jobs(jobs, workers=2)
    assert [r.failure for r in results] == [None, None]
    for r in results:
        c = r.found.certificate
        assert c.replay_against_search_relative >= -SEARCH_MARGIN
    assert results[1].stiffness_kN_per_m > results[0].stiffness_kN_per_m


@pytest.mark.skipif(importlib.util.find_spec("casadi") is None, reason="casadi missing")
@pytest.mark.slow  # the report's 21 sweep optimisations on both budgets: about 10 min of a core
def test_the_sweeps_budget_finds_the_optima_both_take_off_conditions_find():
    from numpy.testing import assert_allclose

    from mtc_mujoco.studies.optimal.options import PROBLEMS, SAME_OPTIMUM
    from mtc_mujoco.studies.optimal.report import _jobs

    base = Parameters()
    budget = _jobs(base)[len(PROBLEMS):]  # the report's: each start's own condition
    both = _jobs(base, sweep_both_conditions=True)[len(PROBLEMS):]
    assert not any(job.both_conditions for job in budget)
    results = run_jobs([*budget, *both])
    for job, reduced, full in zip(budget, results[:len(budget)], results[len(budget):],
                                  strict=True):
        assert reduced.found is not None and full.found is not None, job.label
        # the same optimum by the rule that counts two starts as one (SAME_OPTIMUM, 0.1 %)
        assert_allclose(reduced.found.jump.goal_value, full.found.jump.goal_value,
                        rtol=SAME_OPTIMUM, err_msg=job.label)
