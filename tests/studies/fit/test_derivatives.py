"""The Jacobian's steps follow each engine's own error: the error each engine declares bounds the
noise its output shows as a function of a parameter (measured as Moré and Wild's ECnoise does,
from the sixth differences of the output on a fine grid of the parameter), and the central
differences at the steps it gives barely move when the steps are halved."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest

from mtc_mujoco.engines.registry import make_plan
from mtc_mujoco.engines.simulate import run_plan
from mtc_mujoco.studies.fit.derivatives import output_error


def _noise(plan, name: str, value: float, relative: float) -> tuple[float, float]:
    """(the output's noise as ECnoise estimates it: the RMS sixth difference over
    sqrt(C(12, 6)), the largest |output|) along `name` on 9 points `relative` apart."""
    rows = []
    for k in range(9):
        params = plan.params.replace(**{name: value * (1.0 + relative * k)})
        ts = run_plan(make_plan(plan.scenario, plan.engine, duration_s=plan.duration_s,
                                params=params)).timeseries
        rows.append(np.interp(np.arange(0.0, 0.2, 1e-3), ts["time_s"], ts["tendon_force_N"]))
    sixth = np.diff(np.array(rows), n=6, axis=0)
    return float(np.sqrt(np.mean(sixth**2) / comb(12, 6))), float(np.max(np.abs(rows)))


@pytest.mark.parametrize("scenario, engine", [("paper", "analytic"), ("paper", "bondgraph"),
                                              ("paper", "mujoco"), ("free", "mujoco")])
def test_the_declared_error_bounds_the_output_noise(scenario, engine):
    plan = make_plan(scenario, engine, duration_s=0.2)
    eps, source = output_error(plan)
    assert source
    # A grid 1e-4 apart in omega: wide enough that an adaptive solver changes its steps along
    # it, narrow enough that a smooth output's sixth difference (~(1e-4 omega t)^6 f) is far
    # below rounding.
    noise, scale = _noise(plan, "force_frequency_rad_per_s", 5.5, 1e-4)
    assert noise <= eps * scale, (noise / scale, eps)


def test_central_differences_barely_move_when_the_steps_are_halved():
    # The closed form's tendon force fitted to itself: J at the central steps and at half of
    # them differ by the truncation error, (h/2)^2 f''' / 6 against h^2 f''' / 6, about
    # (3 eps)^(2/3) = 1e-10 relative, and by rounding over the step, eps / h = 1e-10 relative.
    from mtc_mujoco.core.measurement import from_arrays
    from mtc_mujoco.studies.fit.fitting import fit

    ts = run_plan(make_plan("paper", "analytic", timestep_s=1e-3)).timeseries
    noise = np.random.default_rng(0).normal(0.0, 5.0, ts["time_s"].size)
    result = fit(from_arrays(ts["time_s"], ts["tendon_force_N"] + noise, "tendon_force_N"),
                 "tendon_force_N", {"force_amplitude_N": (1000.0, 1500.0),
                                    "force_frequency_rad_per_s": (4.0, 7.0)},
                 engine="analytic", timestep_s=1e-3, starts=0, profile=False)
    assert result.jacobian["step_halving_change"] < 1e-6
    assert result.jacobian["steps"]["force_frequency_rad_per_s"] == pytest.approx(
        (3.0 * result.jacobian["output_relative_error"]) ** (1.0 / 3.0)
        * result.values["force_frequency_rad_per_s"], rel=1e-12)
