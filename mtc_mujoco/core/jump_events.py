"""The events of a force-plate jump: quiet stance, movement onset, the phases, take-off, landing.

`find_jump_events(measurement, options)` reads a vertical force trace (positive upward, in N,
evenly sampled) by the rules of `JumpOptions`, in this order: the quiet stance (the first still
window on the plate; body weight W its mean force, the noise its standard deviation), the onset
(the smoothed force leaving the stance's band m +- k s for ``onset_hold_s``), take-off and
landing (the force below, then again at or above, their thresholds for their hold times), and
the phases from the body's velocity and displacement (the impulse-momentum integral of
(F - W) / m): a counter-movement's braking and propulsion, a squat jump's propulsion from the
onset. These are jumpmetrics' rules (its ``find_unweighting_start``,
``get_start_of_braking_phase_using_velocity``,
``get_start_of_propulsive_phase_using_displacement``, ``find_frame_when_off_plate``,
``find_landing_frame``, ...); `JumpOptions` names where the defaults depart from them. Each rule
in full: the docs' jump-metrics tutorial.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.jump_options import JumpOptions
from mtc_mujoco.core.measurement import Measurement

# the polynomial order of the onset test's Savitzky-Golay filter (jumpmetrics: cubic)
SMOOTHING_ORDER = 3


@dataclass(frozen=True)
class Event:
    """One event of a trial: its sample (0-based, in the trace read) and its time [s] in the
    file's clock."""

    sample: int
    time_s: float


@dataclass(frozen=True)
class JumpEvents:
    """The events of one jump, found by `find_jump_events`.

    kind: "counter-movement" (the onset a drop below the quiet stance's band) or "squat" (a
    rise above it); quiet_start, quiet_end: the quiet stance's first sample and the one after
    its last; onset: the movement's start; braking_start (counter-movement only: the lowest
    velocity), propulsion_start (the lowest point; a squat jump's onset); peak_force; takeoff
    (the first sample of flight); landing (None: the record ends in flight or off the plate);
    rate_hz: the sampling rate; onset_band_N: the band's (low, high) force.
    """

    kind: str
    rate_hz: float
    quiet_start: Event
    quiet_end: Event
    onset: Event
    braking_start: Event | None
    propulsion_start: Event
    peak_force: Event
    takeoff: Event
    landing: Event | None
    onset_band_N: tuple[float, float]

    def as_dict(self) -> dict[str, object]:
        """Each event's time [s] and sample, as jump_metrics.json holds them (None: absent)."""
        out: dict[str, object] = {"kind": self.kind, "rate_hz": self.rate_hz,
                                  "onset_band_N": list(self.onset_band_N)}
        for name in ("quiet_start", "quiet_end", "onset", "braking_start", "propulsion_start",
                     "peak_force", "takeoff", "landing"):
            event = getattr(self, name)
            out[f"{name}_s"] = None if event is None else event.time_s
            out[f"{name}_sample"] = None if event is None else event.sample
        return out


def samples_of(seconds: float, rate_hz: float) -> int:
    """A span [s] as a whole number of samples at ``rate_hz``, at least 1."""
    return max(1, int(round(seconds * rate_hz)))


def first_run(mask: np.ndarray, start: int, length: int, to_end: bool = False) -> int | None:
    """The first index i >= start where mask holds for ``length`` samples from i (with
    ``to_end``, also where it holds from i to the end, however short); None if nowhere."""
    if start >= mask.size:
        return None
    counts = np.concatenate([[0], np.cumsum(mask[start:], dtype=np.int64)])
    n = mask.size - start
    ends = np.minimum(np.arange(n) + length, n)
    full = (counts[ends] - counts[:n]) == (ends - np.arange(n))
    if not to_end:
        full &= (np.arange(n) + length) <= n
    full &= mask[start:]
    hits = np.flatnonzero(full)
    return None if hits.size == 0 else start + int(hits[0])


def check_force_trace(m: Measurement) -> None:
    """Refuse a trace that is not an evenly sampled force."""
    if m.dimension != "force":
        raise ArgumentError(f"<data> {m.name} is not a force; jump metrics read a force plate's "
                            "vertical force")
    if not m.uniform:
        raise ArgumentError(f"{m.source}: the samples are not evenly spaced; a force plate's "
                            "jump is read from a uniformly sampled trace (resample it first)")


def window_statistics(values: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The mean and standard deviation (ddof 0) of every window of ``n`` samples (window i
    starts at sample i), from running sums of the values less their overall mean."""
    centred = values - np.mean(values)
    first = np.concatenate([[0.0], np.cumsum(centred)])
    second = np.concatenate([[0.0], np.cumsum(centred * centred)])
    mean = (first[n:] - first[:-n]) / n
    variance = np.maximum((second[n:] - second[:-n]) / n - mean * mean, 0.0)
    return mean + np.mean(values), np.sqrt(variance)


def quiet_stance(m: Measurement, options: JumpOptions) -> int:
    """The quiet stance's first sample (see the module's rule 1)."""
    force, rate = m.value, m.rate_hz
    n = samples_of(options.quiet_s, rate)
    if n < 2 or n > force.size:
        raise ArgumentError(f"<quiet_s> {options.quiet_s:g} s must hold 2 to {force.size} samples "
                            f"at {rate:g} Hz")
    mean, spread = window_statistics(force, n)
    off = np.concatenate([[0], np.cumsum(np.abs(force) < options.takeoff_threshold_N)])
    on_plate = (off[n:] - off[:-n]) == 0
    still = on_plate & (spread <= options.still_fraction * mean)
    if options.quiet_start_s is not None:
        start = int(np.searchsorted(m.time_s, options.quiet_start_s - 0.5 / rate))
        if start >= still.size or not still[start]:
            raise ArgumentError(
                f"{m.source}: the {options.quiet_s:g} s from <quiet_start_s> "
                f"{options.quiet_start_s:g} s are not quiet stance (on the plate, the force's "
                f"spread at most {options.still_fraction:g} of its mean)")
        return start
    hits = np.flatnonzero(still)
    if hits.size == 0:
        raise ArgumentError(
            f"{m.source}: no quiet stance: no {options.quiet_s:g} s on the plate whose force "
            f"varies by at most {options.still_fraction:g} of its mean (least "
            f"{float(np.min(spread / np.maximum(mean, 1e-300))):.3g}); record quiet standing "
            "before the jump, or give <quiet_start_s> and <still_fraction>")
    return int(hits[0])


def smoothed(force: np.ndarray, rate_hz: float, window_s: float | None) -> np.ndarray:
    """The force as the onset test sees it: Savitzky-Golay smoothed over ``window_s`` [s]
    (cubic; None, 0 or a window of at most the order: the force itself)."""
    if not window_s:
        return force
    window = int(round(window_s * rate_hz))
    if window <= SMOOTHING_ORDER:
        return force
    if window > force.size:
        raise ArgumentError(f"<onset_smoothing_s> {window_s:g} s is longer than the trace")
    from scipy.signal import savgol_filter

    return np.asarray(savgol_filter(force, window, SMOOTHING_ORDER))


def onset(m: Measurement, quiet: int, options: JumpOptions) -> tuple[int, str, tuple[float, float]]:
    """The onset's sample, the movement's kind and the band (see the module's rule 2)."""
    force, rate = m.value, m.rate_hz
    n = samples_of(options.onset_statistics_s or options.quiet_s, rate)
    if quiet + n > force.size:
        raise ArgumentError(f"<onset_statistics_s> {n / rate:g} s runs past the record's end")
    mean, spread = float(np.mean(force[quiet:quiet + n])), float(np.std(force[quiet:quiet + n]))
    band = (mean - options.onset_sd * spread, mean + options.onset_sd * spread)
    test = smoothed(force, rate, options.onset_smoothing_s)
    hold = samples_of(options.onset_hold_s, rate)
    found: dict[str, int] = {}
    if options.jump in ("auto", "counter-movement"):
        drop = first_run(test < band[0], quiet + n, hold)
        if drop is not None:
            found["counter-movement"] = drop
    if options.jump in ("auto", "squat"):
        rise = first_run(test > band[1], quiet + n, hold)
        if rise is not None:
            found["squat"] = rise
    if not found:
        where = {"auto": "leaves", "counter-movement": "drops below",
                 "squat": "rises above"}[options.jump]
        raise ArgumentError(
            f"{m.source}: no movement onset: after the quiet stance the force never {where} "
            f"[{band[0]:.6g}, {band[1]:.6g}] N (mean +- {options.onset_sd:g} SD) for "
            f"{options.onset_hold_s:g} s; is there a jump in the record?")
    kind = min(found, key=lambda k: found[k])
    return found[kind], kind, band


def takeoff_and_landing(m: Measurement, start: int,
                        options: JumpOptions) -> tuple[int, int | None]:
    """The take-off's and the landing's samples (see the module's rule 3)."""
    force, rate = m.value, m.rate_hz
    flight = np.abs(force) < options.takeoff_threshold_N
    takeoff = first_run(flight, start, samples_of(options.flight_min_s, rate), to_end=True)
    if takeoff is None:
        raise ArgumentError(
            f"{m.source}: no take-off: after the onset at {m.time_s[start]:g} s the force never "
            f"stays below {options.takeoff_threshold_N:g} N for {options.flight_min_s:g} s (or "
            "to the record's end); record the flight, or lower <flight_min_s>")
    landed = force >= options.landing_threshold_N
    landing = first_run(landed, takeoff, samples_of(options.landing_hold_s, rate))
    return takeoff, landing


def body_kinematics(force: np.ndarray, rate_hz: float, start: int, weight_N: float,
                    gravity_m_per_s2: float) -> tuple[np.ndarray, np.ndarray]:
    """The body's velocity [m/s] and displacement [m] from ``start`` (both 0 there, NaN
    before): (F - W) / m integrated by the trapezoidal rule, m = W / g."""
    mass = weight_N / gravity_m_per_s2
    acceleration = (force[start:] - weight_N) / mass
    dt = 1.0 / rate_hz
    velocity = np.concatenate([[0.0], np.cumsum(0.5 * (acceleration[1:] + acceleration[:-1]))])
    velocity *= dt
    displacement = np.concatenate([[0.0], np.cumsum(0.5 * (velocity[1:] + velocity[:-1]))]) * dt
    pad = np.full(start, np.nan)
    return np.concatenate([pad, velocity]), np.concatenate([pad, displacement])


def find_jump_events(m: Measurement, options: JumpOptions | None = None) -> JumpEvents:
    """The events of the jump a vertical force trace holds, by `JumpOptions`' rules (the
    module's docstring); ArgumentError (one line) where one cannot be found."""
    options = options or JumpOptions()
    check_force_trace(m)
    options.check_record(float(m.time_s[-1] - m.time_s[0]))
    quiet = quiet_stance(m, options)
    weight = float(np.mean(m.value[quiet:quiet + samples_of(options.quiet_s, m.rate_hz)]))
    start, kind, band = onset(m, quiet, options)
    takeoff, landing = takeoff_and_landing(m, start, options)
    velocity, displacement = body_kinematics(m.value, m.rate_hz, quiet, weight,
                                             options.gravity_m_per_s2)
    braking: int | None = None
    propulsion = start
    if kind == "counter-movement":
        braking = start + int(np.argmin(velocity[start:takeoff + 1]))
        propulsion = braking + int(np.argmin(displacement[braking:takeoff + 1]))
    peak = start + int(np.argmax(m.value[start:takeoff + 1]))

    def event(sample: int | None) -> Event | None:
        return None if sample is None else Event(sample, float(m.time_s[sample]))

    quiet_end = quiet + samples_of(options.quiet_s, m.rate_hz)
    quiet_end_time = float(m.time_s[quiet] + (quiet_end - quiet) / m.rate_hz)
    return JumpEvents(kind, m.rate_hz, Event(quiet, float(m.time_s[quiet])),
                      Event(quiet_end, quiet_end_time), Event(start, float(m.time_s[start])),
                      event(braking), Event(propulsion, float(m.time_s[propulsion])),
                      Event(peak, float(m.time_s[peak])), Event(takeoff, float(m.time_s[takeoff])),
                      event(landing), band)
