"""A force-plate trial's events as jump-analysis tools find them: the quiet stance (body weight
and noise), the movement's onset and the take-off.

The rules are the field's conventions (Owen et al. 2014; McMahon et al. 2018; the defaults of
the force-plate library jumpmetrics): the quiet stance is the first `QUIET_S` of the record,
accepted when still (its standard deviation at most `STILL_FRACTION` of its mean); the body
weight and the noise are its mean and standard deviation. The onset is the first sample after
it from which the force stays outside mean +- `ONSET_SD` standard deviations for `ONSET_HOLD_S`;
the take-off is the first sample after the onset (or after the peak, without a quiet stance)
below `TAKEOFF_THRESHOLD_N` that stays below it for `FLIGHT_MIN_S`, or to the record's end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

QUIET_S = 0.25
STILL_FRACTION = 0.02
ONSET_SD = 5.0
ONSET_HOLD_S = 0.1
TAKEOFF_THRESHOLD_N = 10.0
FLIGHT_MIN_S = 0.02
RULE = (
    f"quiet stance: the first {QUIET_S:g} s, still when its SD <= {STILL_FRACTION:g} of its mean "
    f"(weight = mean, noise = SD); onset: the first sample from which |F - W| > {ONSET_SD:g} SD "
    f"for {ONSET_HOLD_S:g} s; take-off: the first sample after it below {TAKEOFF_THRESHOLD_N:g} N "
    f"for {FLIGHT_MIN_S:g} s (or to the end)"
)


@dataclass(frozen=True, kw_only=True)
class PlateEvents:
    """What a vertical force trace says of its trial: the quiet stance's weight [N], noise [N]
    and span [s] (None without one), the onset [s], the take-off (the first flight sample)
    and the last sample in contact before it [s] (None where the trace has none)."""

    body_weight_N: float | None = None
    noise_N: float | None = None
    quiet_span_s: tuple[float, float] | None = None
    onset_s: float | None = None
    takeoff_s: float | None = None
    last_contact_s: float | None = None
    rule: str = RULE


def _held(mask: np.ndarray, samples: int) -> np.ndarray:
    """Where `mask` holds for `samples` samples from each index on (or to the end)."""
    run = np.zeros(mask.size + 1, dtype=int)
    for i in range(mask.size - 1, -1, -1):  # run length of True from each index
        run[i] = run[i + 1] + 1 if mask[i] else 0
    ends = mask.size - np.arange(mask.size)
    return run[:-1] >= np.minimum(samples, ends)


def _samples(time_s: np.ndarray, span_s: float) -> int:
    step = float(np.median(np.diff(time_s)))
    return max(1, int(round(span_s / step)))


def plate_events(time_s: npt.ArrayLike, force_N: npt.ArrayLike) -> PlateEvents:
    """The quiet stance, onset and take-off of a vertical force trace (module doc's rules)."""
    t = np.asarray(time_s, dtype=float)
    f = np.asarray(force_N, dtype=float)
    quiet = t <= t[0] + QUIET_S
    weight = noise = onset = None
    span = None
    search_from = int(np.argmax(f))
    if np.count_nonzero(quiet) >= 10:
        mean, sd = float(np.mean(f[quiet])), float(np.std(f[quiet], ddof=1))
        if mean > TAKEOFF_THRESHOLD_N and sd <= STILL_FRACTION * mean:
            weight, noise = mean, sd
            span = (float(t[0]), float(t[quiet][-1]))
            after = np.flatnonzero(~quiet)
            outside = np.abs(f - mean) > ONSET_SD * max(sd, 1e-12 * mean)
            held = _held(outside, _samples(t, ONSET_HOLD_S))
            hits = after[held[after]] if after.size else after
            if hits.size:
                onset = float(t[hits[0]])
                search_from = int(hits[0])
    below = f < TAKEOFF_THRESHOLD_N
    flight = _held(below, _samples(t, FLIGHT_MIN_S))
    later = np.flatnonzero(flight[search_from:]) + search_from
    takeoff = last = None
    if later.size and later[0] > 0:
        takeoff, last = float(t[later[0]]), float(t[later[0] - 1])
    return PlateEvents(body_weight_N=weight, noise_N=noise, quiet_span_s=span, onset_s=onset,
                       takeoff_s=takeoff, last_contact_s=last)
