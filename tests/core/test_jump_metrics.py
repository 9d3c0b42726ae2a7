"""Jump metrics held against traces whose answers are known by construction, and the refusals.

`jump_traces.ramp_trace` is piecewise linear with its corners on samples, so the trapezoidal
rule integrates it exactly: its take-off velocity is J / m with J written out by hand below,
and every metric has a closed form.
"""

from __future__ import annotations

import numpy as np
import pytest
from jump_traces import DT_S, RATE_HZ, counter_movement_trace, ramp_contact, ramp_trace
from numpy.testing import assert_allclose

from mtc_mujoco import ArgumentError
from mtc_mujoco.core.jump_events import first_run, window_statistics
from mtc_mujoco.core.jump_metrics import jump_metrics
from mtc_mujoco.core.jump_options import JumpOptions
from mtc_mujoco.core.measurement import from_arrays

G = 9.81
W, PEAK, RISE_S, FALL_S, QUIET_S = 700.0, 1800.0, 0.3, 0.1, 1.5
# the onset test on the raw force: a noise-free trace's band has zero width, and a smoothing
# filter would spread the ramp's corner over the samples before it
RAW = {"onset_smoothing_s": 0.0}
# sums of a few thousand terms of ~1e3 N: their rounding is ~1e-13 relative; 1e-10 is far
# above it and far below any difference of rule (one sample is ~1e-3 relative)
EXACT = 1e-10


def measurement(force: np.ndarray):
    return from_arrays(np.arange(force.size) / RATE_HZ, force, "vertical_force_N")


def ramp_answers() -> dict[str, float]:
    """The ramp's metrics in closed form (J: the triangle over the weight while rising, the
    fall's mean force P / 2 less W over its length)."""
    mass = W / G
    impulse = (PEAK - W) * RISE_S / 2.0 + (PEAK / 2.0 - W) * FALL_S
    velocity = impulse / mass
    return {"mass": mass, "impulse": impulse, "velocity": velocity,
            "height": velocity**2 / (2.0 * G), "flight": round(2.0 * velocity / G, 3)}


def test_ramp_metrics_are_its_closed_form():
    known = ramp_answers()
    result = jump_metrics(measurement(ramp_trace()), **RAW)
    e = result.events
    quiet = round(QUIET_S * RATE_HZ)
    # the samples by construction: quiet stance 0..1499, the contact's first sample (W) at
    # 1500, the ramp's first W at 1501, the first above W at 1502, the peak 300 later, zero
    # force (the first of flight) FALL_S after it
    assert (e.kind, e.quiet_start.sample, e.onset.sample) == ("squat", 0, quiet + 2)
    assert e.peak_force.sample == quiet + 1 + round(RISE_S * RATE_HZ)
    assert e.takeoff.sample == e.peak_force.sample + round(FALL_S * RATE_HZ)
    assert e.landing.sample == e.takeoff.sample + round(known["flight"] * RATE_HZ)
    assert_allclose(result.body_weight_N, W, rtol=EXACT)
    assert_allclose(result.takeoff_velocity_m_per_s, known["velocity"], rtol=EXACT)
    assert_allclose(result.jump_height_m, known["height"], rtol=EXACT)
    # the impulse from the onset misses the ramp's first step over the weight, a triangle
    # (P - W) / n * dt / 2 with n the ramp's samples
    missed = (PEAK - W) / (RISE_S * RATE_HZ) * DT_S / 2.0
    assert_allclose(result.net_impulse_N_s, known["impulse"] - missed, rtol=EXACT)
    assert_allclose(result.flight_time_s, known["flight"], rtol=EXACT)
    assert_allclose(result.jump_height_flight_time_m, G * known["flight"] ** 2 / 8, rtol=EXACT)
    assert_allclose(result.peak_force_N, PEAK, rtol=EXACT)
    assert_allclose(result.rfd_N_per_s, (PEAK - W) / RISE_S, rtol=EXACT)
    assert_allclose(result.peak_rfd_N_per_s, (PEAK - W) / RISE_S, rtol=EXACT)
    assert_allclose(result.time_to_takeoff_s, RISE_S + FALL_S - DT_S, rtol=EXACT)
    assert result.countermovement_depth_m is None
    assert result.window_s == (e.onset.time_s, e.takeoff.time_s)


def test_peak_power_is_the_sampled_product_of_force_and_velocity():
    # F v at each sample, with v the exact integral of the piecewise-linear force
    contact = np.append(ramp_contact(W, PEAK, RISE_S, FALL_S), 0.0)
    velocity = np.concatenate([[0.0], np.cumsum(0.5 * (contact[1:] + contact[:-1]) - W)])
    velocity *= DT_S * G / W
    result = jump_metrics(measurement(ramp_trace()), **RAW)
    assert_allclose(result.peak_power_W, np.max(contact * velocity), rtol=EXACT)


def test_last_contact_velocity_misses_the_last_interval():
    trace = ramp_trace()
    at_takeoff = jump_metrics(measurement(trace), **RAW)
    before = jump_metrics(measurement(trace), velocity_at="last-contact", **RAW)
    tf = at_takeoff.events.takeoff.sample
    last = (0.5 * (trace[tf] + trace[tf - 1]) - W) * DT_S * G / W
    assert_allclose(at_takeoff.takeoff_velocity_m_per_s - before.takeoff_velocity_m_per_s,
                    last, rtol=1e-9)  # a difference of two ~2.6 m/s sums: 1e-16 / 4e-3
    # the last interval, the force falling from 18 N to 0 while gravity decelerates: about
    # g dt, 0.4 % of the velocity, 0.8 % of the height
    assert_allclose(last, -G * DT_S, rtol=0.02)  # 18/2 N of 700 N: 1.3 % of g


def test_counter_movement_phases_follow_the_velocity():
    result = jump_metrics(measurement(counter_movement_trace(noise_N=0.0)), **RAW)
    e = result.events
    quiet = round(QUIET_S * RATE_HZ)
    assert e.kind == "counter-movement"
    assert e.onset.sample == quiet + 1  # the first sample of the dip below W
    # the dip of 0.3 s ends at W; the velocity is lowest where the force is back at W and
    # the body lowest where v = 0, inside the push
    assert e.braking_start.sample == quiet + round(0.3 * RATE_HZ)
    assert e.onset.sample < e.braking_start.sample < e.propulsion_start.sample < e.peak_force.sample
    assert result.countermovement_depth_m > 0.0
    assert result.flight_time_s is not None


def test_landing_absent_when_the_record_ends_in_flight():
    trace = ramp_trace()
    known = ramp_answers()
    result = jump_metrics(measurement(trace[: round((QUIET_S + 0.45) * RATE_HZ)]), **RAW)
    assert result.events.landing is None
    assert result.flight_time_s is None and result.jump_height_flight_time_m is None
    assert_allclose(result.takeoff_velocity_m_per_s, known["velocity"], rtol=EXACT)


def test_quiet_stance_found_after_stepping_on():
    # 0.2 s off the plate and a step on (a spike), then quiet stance: the weight is the
    # stance's, not the step's
    trace = ramp_trace()
    lead = np.concatenate([np.zeros(200), np.linspace(0.0, 1400.0, 50), np.full(50, 1100.0)])
    result = jump_metrics(measurement(np.concatenate([lead, trace])), **RAW)
    assert result.events.quiet_start.sample > lead.size - 1
    assert_allclose(result.body_weight_N, W, rtol=EXACT)


def test_window_statistics_match_numpy():
    values = np.random.default_rng(4).normal(700.0, 3.0, 400)
    mean, spread = window_statistics(values, 50)
    assert_allclose(mean[17], np.mean(values[17:67]), rtol=1e-12)  # running sums of 400 terms
    assert_allclose(spread[17], np.std(values[17:67]), rtol=1e-9)   # a difference of squares


def test_first_run():
    mask = np.array([0, 1, 1, 0, 1, 1, 1, 0, 1], bool)
    assert first_run(mask, 0, 3) == 4
    assert first_run(mask, 5, 3) is None
    assert first_run(mask, 5, 3, to_end=True) == 8


@pytest.mark.parametrize(("force", "words"), [
    (700.0 + 200.0 * np.sin(np.arange(3000) * 0.02), "no quiet stance"),  # swaying throughout
    (np.full(3000, 700.0) + np.random.default_rng(0).normal(0, 2, 3000), "no movement onset"),
    (np.concatenate([np.full(1500, 700.0), np.full(1500, 900.0)]), "no take-off"),
])
def test_refusals_name_the_missing_phase(force, words):
    with pytest.raises(ArgumentError, match=words):
        jump_metrics(measurement(force))


def test_refusals_of_the_trace_and_the_options():
    t = np.arange(3000) / RATE_HZ
    with pytest.raises(ArgumentError, match="not a force"):
        jump_metrics(from_arrays(t, np.ones(3000), "body_height_m"))
    uneven = from_arrays(t**1.01, ramp_trace()[:3000], "vertical_force_N")
    with pytest.raises(ArgumentError, match="not evenly spaced"):
        jump_metrics(uneven)
    with pytest.raises(ArgumentError, match="unknown argument 'onset_sds'"):
        jump_metrics(measurement(ramp_trace()), onset_sds=3)
    with pytest.raises(ArgumentError, match="not quiet stance"):
        jump_metrics(measurement(ramp_trace()), quiet_start_s=1.4)
    assert JumpOptions.default("onset_sd") == 5.0


@pytest.mark.parametrize(("field", "value", "words"), [
    ("quiet_s", 0.0, "must be above 0"),
    ("onset_sd", float("nan"), "must be a finite number"),
    ("onset_smoothing_s", -0.1, "must be at least 0"),
    ("jump", "hop", "'hop' is unknown"),
    ("velocity_at", "peak", "'peak' is unknown"),
])
def test_options_are_checked_when_made(field, value, words):
    with pytest.raises(ArgumentError, match=words):
        JumpOptions(**{field: value})


def test_a_span_longer_than_the_record_is_refused():
    with pytest.raises(ArgumentError, match="onset_hold_s 1e\\+300 s is longer than the record"):
        jump_metrics(measurement(ramp_trace()), onset_hold_s=1e300)
