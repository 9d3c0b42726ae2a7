"""Jump metrics against the force-plate library jumpmetrics, with the events set by its rules.

jumpmetrics' `process_jump_trial` (unfiltered) finds take-off where |F| stays below 10 N for
0.25 s, keeps the 2 s before it, weighs the body over the first 0.25 s of those, and reads the
take-off velocity at the last sample before take-off. `PEER` states the same rules in
`JumpOptions`: the onset statistics over 0.5 s, 5 SD and 0.175 s for a counter-movement, 1 s,
10 SD and 0.1 s for a squat jump (its `get_jump_events` defaults), the Savitzky-Golay window
of 0.2 s, g = 9.81 m/s^2. Held within 0.5 %: body weight, take-off velocity, jump height from
it, from the net impulse and from the flight time, peak force, time to take-off, the mean and
peak rate of force development, a counter-movement's depth; events within two samples. (The
net impulse here runs from the onset, jumpmetrics' from the start of its 2 s: the quiet stance
between adds its noise, measured 0.15 % of the height at most.) The traces: constructed
ones (quick), and the package's MuJoCo engine's (slow).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from jump_traces import RATE_HZ, counter_movement_trace, model_trace, ramp_trace

from mtc_mujoco.core.jump_metrics import JumpMetrics, jump_metrics
from mtc_mujoco.core.measurement import from_arrays

COMMON = {"quiet_s": 0.25, "onset_smoothing_s": 0.2, "takeoff_threshold_N": 10.0,
          "flight_min_s": 0.25, "landing_threshold_N": 20.0, "landing_hold_s": 0.015,
          "velocity_at": "last-contact", "gravity_m_per_s2": 9.81}
PEER = {
    "counter-movement": {**COMMON, "jump": "counter-movement", "onset_statistics_s": 0.5,
                         "onset_sd": 5.0, "onset_hold_s": 0.175},
    "squat": {**COMMON, "jump": "squat", "onset_statistics_s": 1.0, "onset_sd": 10.0,
              "onset_hold_s": 0.1},
}
# the agreement: 0.5 % on the metrics, two samples on the events
METRIC_RTOL = 0.005
EVENT_SAMPLES = 2


def peer(force: np.ndarray, kind: str, weight_N: float) -> tuple[pd.Series, int]:
    """jumpmetrics' metrics of a trace and where its 2 s before take-off begin in it."""
    from jumpmetrics.core.io import (
        find_first_frame_where_force_exceeds_threshold,
        find_frame_when_off_plate,
    )
    from jumpmetrics.core.jump_processing import process_jump_trial

    # its take-off search starts where the force first exceeds this (1000 N by default, above
    # the model's 400 N body's peaks): 1.2 W, above quiet stance, below every push
    helper = 1.2 * weight_N
    frame = process_jump_trial(force, int(RATE_HZ), "countermovement" if kind != "squat"
                               else "squat", 0.25, "trial",
                               threshold_for_helping_determine_takeoff=helper,
                               lowpass_filter=False, compute_jump_height_from_flight_time=True)
    series = pd.Series(force)
    first = find_first_frame_where_force_exceeds_threshold(series, helper)
    takeoff = find_frame_when_off_plate(series[first:], RATE_HZ)
    return frame["results_dataframe"].iloc[0], max(0, takeoff - 2 * int(RATE_HZ))


def ours(force: np.ndarray, kind: str, quiet_start: int) -> JumpMetrics:
    """This package's metrics, the quiet stance where jumpmetrics weighs the body (the start of
    the 2 s it keeps)."""
    m = from_arrays(np.arange(force.size) / RATE_HZ, force, "vertical_force_N")
    return jump_metrics(m, quiet_start_s=quiet_start / RATE_HZ, **PEER[kind])


def agreement(force: np.ndarray, kind: str, weight_N: float) -> tuple[dict, dict]:
    """Each metric's relative difference from jumpmetrics', and each event's in samples."""
    theirs, crop = peer(force, kind, weight_N)
    mine = ours(force, kind, crop)
    their_weight = float(np.mean(force[crop:crop + 250]))  # its get_bodyweight, 0.25 s
    pairs = {
        "body_weight_N": (mine.body_weight_N, their_weight),
        "takeoff_velocity_m_per_s": (mine.takeoff_velocity_m_per_s, theirs.takeoff_velocity),
        "jump_height_m": (mine.jump_height_m, theirs.jump_height_takeoff_velocity),
        "jump_height_impulse_m": (mine.jump_height_impulse_m,
                                  theirs.jump_height_net_vertical_impulse),
        "jump_height_flight_time_m": (mine.jump_height_flight_time_m,
                                      theirs.jump_height_flight_time),
        "peak_force_N": (mine.peak_force_N, theirs.maximum_force),
        "time_to_takeoff_s": (mine.time_to_takeoff_s, theirs.movement_time),
    }
    # the mean and the peak RFD from the braking start (a squat jump: the onset) to the peak
    # force, the phase jumpmetrics names for them
    phase = "propulsive" if kind == "squat" else "braking"
    pairs["rfd_N_per_s"] = (mine.rfd_N_per_s, theirs[f"{phase}_peakforce_rfd_slope_between_events"])
    pairs["peak_rfd_N_per_s"] = (
        mine.peak_rfd_N_per_s, theirs[f"{phase}_peakforce_rfd_instantaneous_peak_between_events"])
    if kind != "squat":
        pairs["countermovement_depth_m"] = (mine.countermovement_depth_m,
                                            -theirs.lowering_displacement)
    metrics = {name: a / b - 1.0 for name, (a, b) in pairs.items()}
    e = mine.events
    events = {"propulsion_start": e.propulsion_start.sample
              - (theirs.frame_start_of_propulsive_phase + crop),
              "peak_force": e.peak_force.sample - (theirs.frame_peak_force + crop)}
    if kind == "squat":
        events["onset"] = e.onset.sample - (theirs.frame_start_of_propulsive_phase + crop)
    else:
        events["onset"] = e.onset.sample - (theirs.frame_start_of_unweighting_phase + crop)
        events["braking_start"] = e.braking_start.sample - (
            theirs.frame_start_of_breaking_phase + crop)
    return metrics, events


def check(metrics: dict, events: dict) -> None:
    for name, difference in metrics.items():
        assert abs(difference) <= METRIC_RTOL, f"{name}: {difference:+.2e} from jumpmetrics"
    for name, samples in events.items():
        assert abs(samples) <= EVENT_SAMPLES, f"{name}: {samples} samples from jumpmetrics"


def test_constructed_counter_movement_agrees_with_jumpmetrics():
    check(*agreement(counter_movement_trace(noise_N=2.0, seed=5), "counter-movement", 700.0))


def test_constructed_squat_jump_agrees_with_jumpmetrics():
    check(*agreement(ramp_trace(noise_N=2.0, seed=3), "squat", 700.0))


def test_a_different_rule_is_seen():
    # the take-off velocity read at the take-off sample (this package's default) takes in the
    # last interval, the force falling to zero while gravity decelerates the body: g dt
    # slower than jumpmetrics' reading, 0.7 % lower a height here; the comparison can fail
    force = ramp_trace(noise_N=2.0, seed=3)
    theirs, _ = peer(force, "squat", 700.0)
    m = from_arrays(np.arange(force.size) / RATE_HZ, force, "vertical_force_N")
    mine = jump_metrics(m, **{**PEER["squat"], "velocity_at": "takeoff"})
    assert mine.jump_height_m / theirs.jump_height_takeoff_velocity - 1.0 < -METRIC_RTOL


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["counter-movement", "squat"])
def test_model_jump_agrees_with_jumpmetrics(kind):
    force, _ = model_trace(kind)
    check(*agreement(force, kind, 400.0))
