"""The data side of a fit: the trace read, and what it says of its trial before any model.

A force-plate trace fitted by the toe reaction is read as jump-analysis tools read it
(`core.plate_events`): its quiet stance gives the body weight W and the noise, its onset and
take-off the movement. From them come the fit's defaults (`TrialDefaults`):

* the model starts at rest under W (`rest_overrides`): body_mass_kg = W / g and Eq. 1's start
  force C = W l1 / (l2 - l1), so that the model's static toe reaction is the quiet stance's
  (on MuJoCo, whose plate also reads the foot's weight m_f g, W is the quiet force less it);
* the time zero t0 (the data's time of the model's t = 0) is fitted from `ONSET_LEAD_S` before
  the onset (which a threshold finds late) to `ONSET_LAG_S` after it; before t0 the model is
  at rest;
* the window runs from the earliest t0 to the last sample before take-off;
* the ranges (`data_ranges`): the amplitude from the peak over the weight, the quasi-static
  A = (R_peak - W) l1 / (l2 - l1), from half to twice it; the frequency from the contact time
  T (onset to take-off), omega = pi / (2 T), from half to twice it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.measurement import Measurement, dimension_of, split_unit
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plate_events import PlateEvents, plate_events
from mtc_mujoco.studies.fit.model import TIME_ZERO
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, FitOptions

ONSET_LEAD_S = 0.1  # how far before the detected onset the movement may have begun
# and after it (an onset read off a smoothed force can come early by part of its window)
ONSET_LAG_S = 0.02
RANGE_FACTOR = 2.0  # a data-derived range runs from the estimate / 2 to twice it
# The names force-plate software gives the vertical force (lower case, without unit): such a
# trace is the plate's force on the foot, which the model calls toe_reaction_force_N.
PLATE_QUANTITIES = frozenset({"vertical_force", "toe_force", "toe_reaction_force", "fz",
                              "force_z", "force", "grf", "vgrf", "ground_force_vy",
                              "ground_reaction_force", "z_force", "plate_force"})


def read_data(data: object, options: FitOptions) -> Measurement:
    """`data` as a Measurement: one given, or a file read (`read_measurement`) as the options
    say, in the file's own clock (`read_trial` shifts it); a weights column is read with it."""
    if isinstance(data, Measurement):
        if options.column is not None or options.lowpass_hz is not None or options.flip_sign \
                or options.time_zero_s is not None:
            raise ArgumentError("<data> is a Measurement already; filter or shift it with its "
                                "own methods (lowpass, shifted)")
        return data
    from mtc_mujoco.core.measurement_readers import read_measurement

    weights = options.weights if isinstance(options.weights, str) else None
    return read_measurement(data, options.column, platform=options.platform,  # type: ignore[arg-type]
                            flip_sign=options.flip_sign, lowpass_hz=options.lowpass_hz,
                            weights_column=weights)


def is_plate_trace(m: Measurement) -> bool:
    """Whether the trace is a force plate's vertical force (by its name, or its file kind)."""
    name = m.quantity.lower()
    return m.dimension == "force" and (name in PLATE_QUANTITIES or name.endswith("_vy")
                                       or m.source.lower().endswith(".c3d"))


def check_output_quantity(output: str, m: Measurement) -> None:
    """The output and the data must measure the same thing: a force against a force, and a
    plate's force against the toe reaction only."""
    if dimension_of(output) is None:
        raise ArgumentError(f"<output> {output!r} names no time-series column with a unit")
    if dimension_of(output) != m.dimension:
        raise ArgumentError(
            f"<output> {output} is a {dimension_of(output)}, the data {m.name} a "
            f"{m.dimension}; fit an output of the data's kind"
        )
    stem = (split_unit(output) or (output, ""))[0]
    if is_plate_trace(m) and output != PLATE_OUTPUT and m.quantity.lower() != stem:
        raise ArgumentError(
            f"the data {m.name} is a force plate's vertical force, which the model holds as "
            f"{PLATE_OUTPUT}, not <output> {output}; fit {PLATE_OUTPUT}"
        )


@dataclass(frozen=True, kw_only=True)
class TrialDefaults:
    """What the trace gives the fit: its events, the fitted time zero's range [s] (None where
    it is not fitted), the window [s], the peak of the trace and the quiet stance's samples."""

    events: PlateEvents
    time_zero_range_s: tuple[float, float] | None
    window_s: tuple[float, float] | None
    peak: float
    quiet_samples: int = 0


def read_trial(m: Measurement, output: str, options: FitOptions) -> TrialDefaults:
    """The trial's events (in the file's clock) and the defaults they give, the window in the
    clock of the fit (shifted by a given time zero); none but the peak for an output other
    than the toe reaction, or a trace that is not a force."""
    peak = float(np.max(m.value))
    if output != PLATE_OUTPUT or m.dimension != "force":
        return TrialDefaults(events=PlateEvents(), time_zero_range_s=None, window_s=None,
                             peak=peak)
    events = plate_events(m.time_s, m.value)
    given = options.time_zero_s
    zero = None
    if events.onset_s is not None and given is None:
        zero = (max(float(m.time_s[0]), events.onset_s - ONSET_LEAD_S),
                events.onset_s + ONSET_LAG_S)
    window = None
    if events.last_contact_s is not None:
        if given is not None:
            window = (0.0, events.last_contact_s - given)
        else:
            begin = zero[0] if zero is not None else max(0.0, float(m.time_s[0]))
            window = (begin, events.last_contact_s)
    quiet = 0
    if events.quiet_span_s is not None:
        low, high = events.quiet_span_s
        quiet = int(np.count_nonzero((m.time_s >= low) & (m.time_s <= high)))
    return TrialDefaults(events=events, time_zero_range_s=zero, window_s=window, peak=peak,
                         quiet_samples=quiet)


def rest_overrides(base: Parameters, events: PlateEvents, given: set[str],
                   engine: str) -> dict[str, float]:
    """body_mass_kg = W / g and C = W l1 / (l2 - l1) from the quiet stance's force less what
    the engine's plate reads of the foot's own weight (`invariants.foot_weight_leak_N`: MuJoCo's
    m_f g), those the call did not give (set or fitted): the model's static toe reaction is then
    the quiet stance's force."""
    from mtc_mujoco.core.invariants import foot_weight_leak_N

    if events.body_weight_N is None:
        return {}
    weight = events.body_weight_N - foot_weight_leak_N(engine, base)
    out = {}
    if not given & {"body_mass_kg", "body_weight_N"}:
        out["body_mass_kg"] = weight / base.gravity_m_per_s2
    if "force_offset_N" not in given:
        l1, l2 = base.toe_to_ankle_m, base.toe_to_heel_m
        out["force_offset_N"] = weight * l1 / (l2 - l1)
    return out


def data_ranges(base: Parameters, trial: TrialDefaults) -> list[tuple[str, float, float]]:
    """The default ranges of a toe-reaction fit (module doc): A, omega and, where fitted, t0."""
    events = trial.events
    l1, l2 = base.toe_to_ankle_m, base.toe_to_heel_m
    static = events.body_weight_N if events.body_weight_N is not None else \
        base.force_offset_N * (l2 - l1) / l1
    if trial.peak <= static:
        raise ArgumentError(
            f"the trace's peak {trial.peak:.4g} N does not rise above the body's static "
            f"{static:.4g} N: there is no push to fit; give <ranges>")
    amplitude = (trial.peak - static) * l1 / (l2 - l1)
    ranges = [("force_amplitude_N", amplitude / RANGE_FACTOR, amplitude * RANGE_FACTOR)]
    if events.onset_s is not None and events.takeoff_s is not None:
        contact = events.takeoff_s - events.onset_s
    elif events.takeoff_s is not None:
        contact = events.takeoff_s - max(trial.window_s[0] if trial.window_s else 0.0, 0.0)
    else:
        contact = base.half_period_s / 2.0
    omega = math.pi / (2.0 * contact)
    ranges.append(("force_frequency_rad_per_s", omega / RANGE_FACTOR, omega * RANGE_FACTOR))
    if trial.time_zero_range_s is not None:
        ranges.append((TIME_ZERO, *trial.time_zero_range_s))
    return ranges


def data_start(ranges: list[tuple[str, float, float]]) -> dict[str, float]:
    """The start of data-derived ranges: the estimate (their geometric middle), the time zero
    at the middle of its range."""
    return {name: (0.5 * (low + high) if name == TIME_ZERO else math.sqrt(low * high))
            for name, low, high in ranges}
