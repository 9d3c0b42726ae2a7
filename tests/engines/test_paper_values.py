"""Every engine against the paper's reported values and qualitative claims (section 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

ENGINES = ("analytic_run", "bondgraph_run", "mujoco_run")


@pytest.fixture(params=ENGINES)
def run(request):
    return request.getfixturevalue(request.param)


def test_peak_tendon_force_is_2600_N(run):
    # The paper's 2600 N within 0.5 % (the tolerance); the model gives 2600 less k_m times
    # the muscle's shortening (0.08 N).
    assert run.summary["tendon_force_peak_N"] == pytest.approx(2600.0, rel=5e-3)


def test_peak_tendon_elongation_is_25_8_mm(run):
    assert run.summary["tendon_elongation_peak_mm"] == pytest.approx(25.8, rel=5e-3)


def test_peak_comes_at_a_quarter_period(run):
    # pi / (2 omega) within 1 ms.
    assert abs(run.summary["tendon_force_peak_time_s"] - math.pi / (2 * 5.5)) < 1e-3


def test_speed_is_largest_just_after_onset(run):
    ts = run.timeseries
    v = ts["tendon_velocity_m_per_s"]
    # "just after the input force supply": the maximum falls in the first 2 % of the window.
    assert ts["time_s"][np.argmax(v)] < 0.02 * ts["time_s"][-1]


def test_speed_changes_sign_at_the_force_peak(run):
    ts = run.timeseries
    v = ts["tendon_velocity_m_per_s"]
    first_negative = ts["time_s"][np.argmax(v < 0)]
    # Within a couple of sampling steps of the force peak (2 ms, or two MuJoCo steps of 2.5 ms):
    # the first negative sample comes up to one step after the sign change, and the peak time
    # refined from the samples around the flat maximum may sit up to about one step off.
    assert v.min() < 0 < v.max()
    tolerance = max(2e-3, 2 * run.summary["timestep_s"])
    assert abs(first_negative - run.summary["tendon_force_peak_time_s"]) < tolerance


def test_power_is_positive_then_negative(run):
    ts = run.timeseries
    peak = run.summary["tendon_force_peak_time_s"]
    power = ts["tendon_power_W"]
    # Away from the peak by 5 ms (the sign change's own width in MuJoCo's ringing).
    assert np.all(power[ts["time_s"] < peak - 5e-3] > 0)
    assert np.all(power[ts["time_s"] > peak + 5e-3] < 0)


def test_work_on_the_tendon_equals_its_elastic_energy(run, params):
    from mtc_mujoco.core.tendon_law import tendon_law

    ts = run.timeseries
    law = tendon_law(params)
    x = ts["tendon_elongation_m"]
    gained = law.energy(x.max()) - law.energy(x[0])
    # Stored energy = integral of positive power. Trapezoid on 0.1 ms samples: 1e-6; MuJoCo's
    # power is within 1 % over the rise (its speed rings by ~0.3 % of the peak): 1 %.
    rel = 1e-2 if run.summary["engine"] == "mujoco" else 1e-5
    assert run.summary["tendon_energy_stored_J"] == pytest.approx(gained, rel=rel)
