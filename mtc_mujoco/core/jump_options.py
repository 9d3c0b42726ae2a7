"""The rules by which a force-plate jump is read: `JumpOptions`, the one place their defaults live.

The defaults are the field's conventions as the force-plate library jumpmetrics (0.2) applies
them: body weight the mean of the first 0.25 s of quiet stance; movement onset where the force,
smoothed by a cubic Savitzky-Golay filter over 0.2 s, leaves the quiet stance's mean by 5
standard deviations and stays out for 0.1 s (Owen et al. 2014; McMahon et al. 2018); take-off
where |F| falls below 10 N, landing where F reaches 20 N for 15 ms; g = 9.81 m/s^2. Where this
package departs from the library it is a field here (the flight's shortest length, the sample
the take-off velocity is read at), with the library's value named in its doc. This module
imports nothing heavy: the command line builds its options from these fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.options import Options, option

JUMP_KINDS = ("auto", "counter-movement", "squat")
VELOCITY_SAMPLES = ("takeoff", "last-contact")
# the fields that must be positive (spans, thresholds, factors, gravity); those that may be 0
POSITIVE = ("quiet_s", "still_fraction", "onset_sd", "onset_hold_s", "takeoff_threshold_N",
            "flight_min_s", "landing_threshold_N", "landing_hold_s", "gravity_m_per_s2")
# the fields that may be None (the default says what then)
OPTIONAL = ("quiet_start_s", "onset_statistics_s", "onset_smoothing_s")
SPANS_S = ("quiet_s", "onset_statistics_s", "onset_hold_s", "onset_smoothing_s",
           "flight_min_s", "landing_hold_s")


@dataclass(frozen=True, kw_only=True)
class JumpOptions(Options):
    """How quiet stance, onset, take-off and landing are found, and the gravity used."""

    what = "jump reading's options"

    jump: str = option(
        "auto", "what movement the trial holds: counter-movement (onset where the force drops "
        "below the quiet stance's band), squat (onset where it rises above it), or auto (the "
        "first of the two)", choices=JUMP_KINDS)
    quiet_s: float = option(
        0.25, "the quiet stance's length in s: body weight and noise are the mean and standard "
        "deviation of its force (jumpmetrics' weighing time)", flag="--quiet-stance")
    quiet_start_s: float | None = option(
        None, "the file's time in s where quiet stance begins (default: the first window of "
        "--quiet-stance seconds on the plate that is still, see --still-fraction)",
        flag="--quiet-stance-start")
    still_fraction: float = option(
        0.02, "a window is still (quiet stance) when its force's standard deviation is at most "
        "this fraction of its mean: standing sway and plate noise are well under a hundredth of "
        "the weight, a movement many times that")
    onset_statistics_s: float | None = option(
        None, "the span in s, from the quiet stance's start, whose mean and standard deviation "
        "set the onset band, and after which the onset is looked for (default --quiet-stance; "
        "jumpmetrics: 0.5 s for a counter-movement, 1 s for a squat jump)",
        flag="--onset-statistics")
    onset_sd: float = option(
        5.0, "the onset band's half-width in standard deviations of the quiet stance (5: "
        "Owen et al. 2014 and jumpmetrics' unweighting; jumpmetrics' squat jump uses 10)")
    onset_hold_s: float = option(
        0.1, "the force stays outside the band this long in s for an onset (jumpmetrics: "
        "0.1 s; 0.175 s for its counter-movement)", flag="--onset-hold")
    onset_smoothing_s: float | None = option(
        0.2, "the cubic Savitzky-Golay window in s the onset test smooths the force with "
        "(jumpmetrics: 0.2 s; 0: the raw force, as Owen et al. 2014)", flag="--onset-smoothing")
    takeoff_threshold_N: float = option(
        10.0, "take-off: the first sample after the onset with |F| below this, in N (Owen et "
        "al. 2014 and jumpmetrics: 10 N)", flag="--takeoff-threshold")
    flight_min_s: float = option(
        0.02, "the force stays below the take-off threshold this long in s, or to the record's "
        "end, for a flight (jumpmetrics: 0.25 s, longer than the model's flights)",
        flag="--flight-min")
    landing_threshold_N: float = option(
        20.0, "landing: the first sample after take-off from which F stays at or above this, "
        "in N, for --landing-hold (jumpmetrics: 20 N)", flag="--landing-threshold")
    landing_hold_s: float = option(
        0.015, "how long in s the force stays at or above the landing threshold (jumpmetrics: "
        "15 ms)", flag="--landing-hold")
    velocity_at: str = option(
        "takeoff", "the sample the take-off velocity is read at: takeoff (the first sample of "
        "flight, the impulse integrated through the force's fall, Owen et al. 2014) or "
        "last-contact (the sample before it, as jumpmetrics, which cuts the trace there: about "
        "g dt faster)", choices=VELOCITY_SAMPLES)
    gravity_m_per_s2: float = option(
        9.81, "gravity in m/s^2: the body's mass is the weight over it (jumpmetrics and the "
        "field's spreadsheets: 9.81; the model's Table 1: 10)", flag="--gravity")

    def __post_init__(self) -> None:
        for name in (*POSITIVE, *OPTIONAL):
            value = getattr(self, name)
            if value is None and name in OPTIONAL:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) or not (
                    math.isfinite(value)):
                raise ArgumentError(f"<{name}> must be a finite number, got {value!r}")
            if name in POSITIVE + ("onset_statistics_s",) and value <= 0.0:
                raise ArgumentError(f"<{name}> must be above 0, got {value!r}")
            if name == "onset_smoothing_s" and value < 0.0:
                raise ArgumentError(f"<{name}> must be at least 0 (0: no smoothing), got "
                                    f"{value!r}")
        for name, choices in (("jump", JUMP_KINDS), ("velocity_at", VELOCITY_SAMPLES)):
            if getattr(self, name) not in choices:
                raise ArgumentError(f"<{name}> {getattr(self, name)!r} is unknown; choose one "
                                    f"of {', '.join(choices)}")

    def check_record(self, duration_s: float) -> None:
        """Refuse a span longer than the record (``duration_s`` [s])."""
        for name in SPANS_S:
            value = getattr(self, name)
            if value is not None and value > duration_s:
                raise ArgumentError(f"<{name}> {value:g} s is longer than the record "
                                    f"({duration_s:g} s)")
