"""The speed paths give the bits of what they replace: numpy's own routines, the one-by-one
runs, the checks' detailed walks."""

from __future__ import annotations

import numpy as np
import pytest

from mtc_mujoco.core import results, takeoff
from mtc_mujoco.core.invariants import ResultRefused, check_result
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.mujoco import batch as mb
from mtc_mujoco.engines.mujoco import engine as me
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


def test_paper_columns_are_the_measurements():
    """The single paper run's time series (row 0 of the batch's columns) is exactly what
    `mujoco_engine.measurements` makes of the same sensor data, column for column."""
    params = Parameters(body_mass_kg=47.0, force_amplitude_N=1100.0)
    step, times, _ = mb.plan_run(params, "paper")
    model, initial, ctrl = mb._prepared_paper(params, step, len(times))
    sensordata, _ = mb.thread_runner().roll([model], initial, ctrl, "paper")
    columns = mb.paper_columns([model], sensordata)
    expected = me.measurements(model, sensordata[0])
    assert list(columns) == list(expected)
    for name, column in columns.items():
        assert np.array_equal(column[0], expected[name]), name
    ts = simulate("paper", "mujoco", params=params).timeseries
    for name, column in expected.items():
        assert np.array_equal(ts[name], column), name


@pytest.mark.parametrize("scenario", ["paper", "free"])
def test_rows_do_not_depend_on_the_pool(scenario):
    """More variants than one rollout call takes (`POOL_SIZE`): each row is the variant's run
    on its own, so splitting a batch changes nothing."""
    rng = np.random.default_rng(7)
    count = mb.POOL_SIZE + 5
    variants = [
        Parameters(body_mass_kg=rng.uniform(30, 60), force_amplitude_N=rng.uniform(800, 1300))
        for _ in range(count)
    ]
    together = mb.run_variants(variants, scenario)
    assert sum(isinstance(row, dict) for row in together) == count
    for params, row in zip(variants, together, strict=True):
        assert mb.run_variants([params], scenario)[0] == row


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
