"""Cost per accuracy: every requested step x integrator is in the table; the default passes."""

from __future__ import annotations

import pytest

from mtc_mujoco.studies.steps.integrator import (
    DEFAULT_INTEGRATOR,
    DEFAULT_TIMESTEP_S,
    INTEGRATORS,
    format_table,
    run_integrator_study,
    write_plot,
)
from mtc_mujoco.studies.steps.timestep import STUDIED


@pytest.fixture(scope="module")
def rows():
    return run_integrator_study(timesteps=(1e-3, DEFAULT_TIMESTEP_S),
                                integrators=tuple(INTEGRATORS), repeats=1)


def test_table_holds_every_combination(rows, tmp_path):
    combos = {(r.timestep_s, r.integrator) for r in rows}
    assert combos == {(dt, i) for dt in (1e-3, DEFAULT_TIMESTEP_S) for i in INTEGRATORS}
    cells = [line.split()[:2] for line in format_table(rows).splitlines()[1:7]]
    assert sorted(map(tuple, cells)) == sorted(
        (f"{dt * 1e3:g}", name) for dt in (1e-3, DEFAULT_TIMESTEP_S) for name in INTEGRATORS
    )
    assert write_plot(rows, tmp_path).stat().st_size > 0


def test_default_step_and_integrator_pass(rows):
    (row,) = [
        r for r in rows if r.integrator == DEFAULT_INTEGRATOR and r.timestep_s == DEFAULT_TIMESTEP_S
    ]
    assert row.passed and row.steps == 715
    # The default model is implicitfast at 0.8 ms: the study's run is the package's own run, so
    # its deviations are those the timestep study reports for 0.8 ms (docs/model/mujoco.md;
    # tolerance 10 % of each figure, as the page rounds them to two digits).
    for column, readme in zip(STUDIED, (7.6e-6, 3.8e-6, 3.5e-3, 6.5e-3), strict=True):
        assert row.deviations[column] == pytest.approx(readme, rel=0.1)


def test_above_the_stability_bound_fails(rows):
    # 1 ms is above 2 / omega_max (0.996 ms): the explicit spring integration blows up the
    # junction mode, far outside the 5 % speed tolerance (or diverges outright).
    for r in rows:
        if r.timestep_s == 1e-3 and r.integrator != "rk4":
            assert not r.passed


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="unknown integrator 'rk5'"):
        run_integrator_study(timesteps=[8e-4], integrators=["rk5"])
    with pytest.raises(ValueError, match="not a positive number"):
        run_integrator_study(timesteps=[-1e-3], integrators=["euler"])
