"""Cross-cutting: every fast path against its reference, bit for bit (numpy's own routines, the
one-by-one runs and `summarize`, the checks' detailed walks), whichever module holds it."""

from __future__ import annotations

import numpy as np
import pytest

from mtc_mujoco.core import results, takeoff
from mtc_mujoco.core.errors import ResultRefused
from mtc_mujoco.core.invariants import check_result
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.mujoco import batch as mb
from mtc_mujoco.engines.mujoco import measure as me
from mtc_mujoco.engines.registry import make_plan, plan_variant
from mtc_mujoco.engines.simulate import simulate


def _grids(rng, n):
    """Sample times as the runs make them (k dt, a clock that adds dt) and irregular ones."""
    step = 0.0008
    clock = np.empty(n)
    t = 0.0
    for k in range(n):
        clock[k] = t
        t += step
    return [np.arange(n) * step, clock, np.cumsum(rng.uniform(0.5, 1.5, n)) * 1e-3]


@pytest.mark.parametrize("n", [2, 3, 5, 281, 1000])
def test_gradient_is_numpys(n):
    """`tendon_rate_from_length` replicates np.gradient(f, t) (edge order 1) bit for bit, on
    uniform and non-uniform grids."""
    rng = np.random.default_rng(n)
    for t in _grids(rng, n):
        f = rng.normal(size=n)
        assert np.array_equal(me.tendon_rate_from_length(t, f), np.gradient(f, t))


@pytest.mark.parametrize("n", [2, 3, 281])
def test_trapezoids_are_numpys(n):
    """The summaries' trapezoid sums are np.trapezoid's and the old np.sum / np.diff form's."""
    rng = np.random.default_rng(10 + n)
    for t in _grids(rng, n):
        y = rng.normal(size=n)
        assert results._trapezoid(y, t) == float(np.trapezoid(y, t))
        assert takeoff._trapezoid(y, t) == float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def test_vectorised_paper_summary_is_summarize():
    """The paper batch's vectorised summaries (`paper_summaries`) are exactly `summarize` of
    each variant's columns with the engine's entries (`measure.finish`, `mujoco_summary`), for
    several variants at once; and the single run's series are the batch's columns."""
    base = make_plan("paper", "mujoco")
    plans = [plan_variant(base, Parameters(body_mass_kg=m, force_amplitude_N=a))
             for m, a in ((47.0, 1100.0), (33.0, 1300.0), (58.0, 900.0))]
    runner = mb.thread_runner()
    key = mb.structure(plans[0].params, "paper")
    models = runner.models(key, len(plans))
    initial = runner.initial_states(models, plans, key)
    rolled = mb.roll_group(runner, models, initial, plans, key)
    columns = me.columns(models, rolled.sensordata)
    fast = mb.paper_summaries(models, plans, columns)
    for i, plan in enumerate(plans):
        ts = {name: column[i] for name, column in columns.items()}
        ts, entries = me.finish(plan, models[i], rolled.sensordata[i], rolled.takeoffs[i], ts=ts)
        reference = mb.mujoco_summary(plan, ts, entries)
        assert list(fast[i]) == list(reference)
        assert fast[i] == reference
        single = simulate("paper", "mujoco", params=plan.params).timeseries
        for name, column in ts.items():
            assert np.array_equal(single[name], column), name


@pytest.mark.parametrize("scenario", ["paper", "free"])
def test_rows_do_not_depend_on_the_pool(scenario):
    """More variants than one rollout call takes (`POOL_SIZE`): each row is the variant's run
    on its own, so splitting a batch changes nothing."""
    rng = np.random.default_rng(7)
    count = mb.POOL_SIZE + 5
    base = make_plan(scenario, "mujoco")
    plans = [
        plan_variant(base, Parameters(body_mass_kg=rng.uniform(30, 60),
                                      force_amplitude_N=rng.uniform(800, 1300)))
        for _ in range(count)
    ]
    together = mb.run_plans(plans)
    assert sum(row.ok for row in together) == count
    for plan, row in zip(plans, together, strict=True):
        assert mb.run_plans([plan])[0].summary == row.summary


def test_quick_checks_still_name_the_bad_entry():
    """The finite-value check's quick pass falls back to the walk that names the entry."""
    run = simulate("paper", "mujoco")
    summary = dict(run.summary, tendon_force_peak_N=float("nan"))
    with pytest.raises(ResultRefused, match="tendon_force_peak_N"):
        check_result(summary, run.timeseries)
    summary = dict(run.summary, parameters=dict(run.summary["parameters"], body_mass_kg=None))
    with pytest.raises(ResultRefused, match="parameters.body_mass_kg has no value"):
        check_result(summary, run.timeseries)
    series = dict(run.timeseries)
    series["tendon_force_N"] = series["tendon_force_N"].copy()
    series["tendon_force_N"][5] = np.inf
    where = r"non-finite values in tendon_force_N \(first at sample 5\)"
    with pytest.raises(ResultRefused, match=where):
        check_result(run.summary, series)
    with pytest.raises(FloatingPointError, match="tendon_force_N"):
        results.check_finite({}, series)
