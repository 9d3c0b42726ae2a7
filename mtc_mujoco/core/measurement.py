"""A measured time series (a force-plate trace, a marker's height): time, value, unit, source and
what was done to it.

`Measurement` holds the samples in SI units (N, m, rad) with the name they carry
(``vertical_force_N``), the file and column they came from, the centre of pressure when the file
has one, and `history`: one line per step taken since the file, each with its numbers. The
readers are `mtc_mujoco.core.measurement_readers`. Rules, stated once: a name ends with its unit
(`UNITS`, converted to SI on reading); time strictly increasing and every value finite; the
vertical force positive upward (a trace with a negative mean is refused unless ``flip_sign``);
the low-pass filter a Butterworth filter run forwards and backwards (`scipy.signal.sosfiltfilt`:
no phase lag, -6 dB at the stated cut-off), on uniform samples; resampling linear or a natural
cubic spline, only inside the recorded span.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.scale import SCALE_FACTOR

# unit -> (dimension, factor to the SI unit). The pound-force is the avoirdupois pound
# (0.45359237 kg, exact by definition) under standard gravity (9.80665 m/s^2, exact).
UNITS: dict[str, tuple[str, float]] = {
    "N": ("force", 1.0),
    "kN": ("force", 1e3),
    "lbf": ("force", 0.45359237 * 9.80665),
    "m": ("length", 1.0),
    "cm": ("length", 1e-2),
    "mm": ("length", 1e-3),
    "rad": ("angle", 1.0),
    "deg": ("angle", np.pi / 180.0),
    "Nm": ("moment", 1.0),
    "Nmm": ("moment", 1e-3),
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
}
SI_UNITS = {"force": "N", "length": "m", "angle": "rad", "moment": "Nm", "time": "s"}
# The largest magnitude a recorded value may have, SI: the package's scale rule (`core.scale`,
# a factor 1e9) about the scale of Table 1's leg: its 400 N body weight (forces; moments over
# 1 m) and 1 m (lengths).
MAX_MAGNITUDE = {"force": 400.0 * SCALE_FACTOR, "moment": 400.0 * SCALE_FACTOR,
                 "length": SCALE_FACTOR}
# the model's compound units, as the time-series columns name them
COMPOUND_UNITS = {"m_per_s": "velocity", "W": "power", "J": "energy"}
# sampling counts as uniform when every step is within this fraction of the mean step
UNIFORM_STEP_RELATIVE = 1e-6
RESAMPLING = ("linear", "cubic")


def split_unit(name: str) -> tuple[str, str] | None:
    """``vertical_force_kN`` -> ("vertical_force", "kN"); None when the name ends with no unit
    of `UNITS` (nor a compound unit of the model's columns, ``_m_per_s``)."""
    for unit in COMPOUND_UNITS:
        if name.endswith("_" + unit) and len(name) > len(unit) + 1:
            return name[: -len(unit) - 1], unit
    stem, sep, unit = name.rpartition("_")
    if sep and stem and unit in UNITS:
        return stem, unit
    return None


def dimension_of(name: str) -> str | None:
    """The dimension a name's unit measures ("force", "length", ...), None without a unit."""
    parts = split_unit(name)
    if parts is None:
        return None
    unit = parts[1]
    return COMPOUND_UNITS[unit] if unit in COMPOUND_UNITS else UNITS[unit][0]


def to_si(name: str, unit: str, values: np.ndarray) -> tuple[np.ndarray, str, str | None]:
    """Values in `unit` as SI: (values, SI unit, a history line or None when already SI).
    Refuses a unit not in `UNITS`, naming the column."""
    if unit in COMPOUND_UNITS:  # the model's own SI compounds (m_per_s, W, J)
        return values, unit, None
    if unit not in UNITS:
        raise ArgumentError(
            f"column {name!r}: unit {unit!r} is unknown; use one of {', '.join(UNITS)}"
        )
    dimension, factor = UNITS[unit]
    si = SI_UNITS[dimension]
    if unit == si:
        return values, si, None
    return values * factor, si, f"converted {name} from {unit} to {si} (x {factor:.12g})"


@dataclass(frozen=True, eq=False)
class Measurement:
    """A measured trace in SI units, with where it came from and what was done to it.

    time_s: sample times [s], strictly increasing; value: the samples, in `unit` (SI: N, m or
    rad); quantity: what they measure, without unit (``vertical_force``); source: the file (or
    "arrays"); column: the column read; history: what was done since the file, one line each;
    cop_m: the centre of pressure, (n, 2) [m] in the plate's horizontal axes `cop_axes`, or None
    (NaN where undefined); extra: other per-sample columns read with it (``weight``). Two
    Measurements compare as objects (their arrays are not compared).
    """

    time_s: np.ndarray
    value: np.ndarray
    quantity: str
    unit: str
    source: str = "arrays"
    column: str = ""
    history: tuple[str, ...] = ()
    cop_m: np.ndarray | None = None
    cop_axes: tuple[str, str] = ("x", "y")
    extra: dict[str, np.ndarray] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        time = np.asarray(self.time_s, dtype=float)
        value = np.asarray(self.value, dtype=float)
        object.__setattr__(self, "time_s", time)
        object.__setattr__(self, "value", value)
        if time.ndim != 1 or value.shape != time.shape:
            raise ArgumentError(
                f"{self.source}: time and {self.name} must be 1-D of one length, got shapes "
                f"{time.shape} and {value.shape}"
            )
        if time.size < 2:
            raise ArgumentError(f"{self.source}: {time.size} sample(s); a trace needs at least 2")
        check_finite(self.source, "time", time)
        check_finite(self.source, self.column or self.name, value)
        check_magnitude(self.source, self.column or self.name, self.dimension, value)
        steps = np.diff(time)
        if not np.all(steps > 0):
            row = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise ArgumentError(
                f"{self.source}: time is not increasing at sample {row + 1} ({time[row]!r} s "
                f"after {time[row - 1]!r} s); sort the rows or remove repeated times"
            )
        if self.cop_m is not None:
            cop = np.asarray(self.cop_m, dtype=float)
            if cop.shape != (time.size, 2):
                raise ArgumentError(f"{self.source}: the centre of pressure must be (n, 2)")
            object.__setattr__(self, "cop_m", cop)

    @property
    def name(self) -> str:
        """The trace's name with its unit, e.g. ``vertical_force_N``."""
        return f"{self.quantity}_{self.unit}"

    @property
    def dimension(self) -> str | None:
        """What the trace measures: "force", "length", "angle", ... (from its unit)."""
        return dimension_of(self.name)

    @property
    def samples(self) -> int:
        """How many samples the trace holds."""
        return int(self.time_s.size)

    @property
    def rate_hz(self) -> float:
        """The sampling rate [Hz]: 1 / the mean step."""
        return float((self.samples - 1) / (self.time_s[-1] - self.time_s[0]))

    @property
    def uniform(self) -> bool:
        """Whether every step is within UNIFORM_STEP_RELATIVE of the mean step."""
        steps = np.diff(self.time_s)
        mean = (self.time_s[-1] - self.time_s[0]) / (self.samples - 1)
        return bool(np.max(np.abs(steps - mean)) <= UNIFORM_STEP_RELATIVE * mean)

    def with_step(self, line: str, **changes: object) -> Measurement:
        """A copy with `changes` applied and `line` appended to the history."""
        return dataclasses.replace(self, history=(*self.history, line), **changes)  # type: ignore[arg-type]

    def lowpass(self, cutoff_hz: float, order: int = 4) -> Measurement:
        """The trace (and its centre of pressure) low-passed: a Butterworth filter of `order`
        with cut-off `cutoff_hz` [Hz], run forwards and backwards (zero lag; -6 dB at the
        cut-off). Refused for non-uniform sampling, a cut-off at or above the Nyquist
        frequency, or a trace too short for the filter's padding."""
        from scipy import signal

        if not self.uniform:
            raise ArgumentError(
                f"{self.source}: the samples are not evenly spaced, so <lowpass_hz> cannot filter "
                "them; resample first or leave the filter out"
            )
        nyquist = self.rate_hz / 2.0
        if not 0.0 < cutoff_hz / nyquist < 1.0:  # the ratio scipy designs with (5e-324 Hz: 0)
            raise ArgumentError(
                f"<lowpass_hz> {cutoff_hz:g} Hz must lie in (0, {nyquist:g}) Hz, below half the "
                f"sampling rate of {self.rate_hz:g} Hz"
            )
        if isinstance(order, bool) or not isinstance(order, int) or order < 1:
            raise ArgumentError(f"<order> must be a whole number >= 1, got {order!r}")
        sos = signal.butter(order, cutoff_hz, btype="low", fs=self.rate_hz, output="sos")
        padding = 3 * (2 * len(sos) + 1)  # sosfiltfilt's default padlen for this design
        if self.samples <= padding:
            raise ArgumentError(
                f"{self.source}: {self.samples} samples are too few for a order-{order} filter "
                f"(it pads {padding} samples at each end); record more or leave the filter out"
            )
        value = signal.sosfiltfilt(sos, self.value)
        cop, what = self.cop_m, ""
        if cop is not None and np.all(np.isfinite(cop)):
            cop, what = signal.sosfiltfilt(sos, cop, axis=0), " and its centre of pressure"
        elif cop is not None:  # undefined without load: a filter would spread the gaps
            what = " (the centre of pressure, undefined in places, unfiltered)"
        line = (
            f"low-pass{what}: order-{order} Butterworth, cut-off {cutoff_hz:g} Hz, run forwards "
            f"and backwards (scipy.signal.sosfiltfilt: zero lag, -6 dB at {cutoff_hz:g} Hz) at "
            f"{self.rate_hz:g} Hz"
        )
        return self.with_step(line, value=value, cop_m=cop)

    def shifted(self, time_zero_s: float) -> Measurement:
        """The trace with `time_zero_s` (in its own clock) as t = 0, the samples before it
        dropped: the model's t = 0 is the start of the push."""
        keep = self.time_s >= time_zero_s
        if np.count_nonzero(keep) < 2:
            raise ArgumentError(
                f"<time_zero_s> {time_zero_s:g} s leaves fewer than 2 samples (the trace ends at "
                f"{self.time_s[-1]:g} s)"
            )
        line = f"time shifted: t = 0 at {time_zero_s:g} s of the file ({np.count_nonzero(~keep)} "
        line += "earlier samples dropped)"
        return self.with_step(line, **self._subset(keep, time_zero_s))

    def window(self, start_s: float, end_s: float) -> Measurement:
        """The samples with start_s <= t <= end_s [s]; refused if fewer than 2 remain."""
        keep = (self.time_s >= start_s) & (self.time_s <= end_s)
        if np.count_nonzero(keep) < 2:
            raise ArgumentError(
                f"<window_s> [{start_s:g}, {end_s:g}] s holds fewer than 2 samples of the trace "
                f"({self.time_s[0]:g} to {self.time_s[-1]:g} s)"
            )
        return self.with_step(f"window: {start_s:g} to {end_s:g} s", **self._subset(keep, 0.0))

    def _subset(self, keep: np.ndarray, shift: float) -> dict:
        return {
            "time_s": self.time_s[keep] - shift,
            "value": self.value[keep],
            "cop_m": None if self.cop_m is None else self.cop_m[keep],
            "extra": {k: v[keep] for k, v in self.extra.items()},
        }

    def resampled(self, times_s: np.ndarray, scheme: str = "linear") -> Measurement:
        """The trace at `times_s` [s], inside its span, by `scheme`: "linear" (straight lines
        between samples) or "cubic" (a natural cubic spline); never extrapolated."""
        times = np.asarray(times_s, dtype=float)
        if scheme not in RESAMPLING:
            raise ArgumentError(f"unknown <scheme> {scheme!r}; choose one of linear, cubic")
        if times.size and (times.min() < self.time_s[0] or times.max() > self.time_s[-1]):
            raise ArgumentError(
                f"resampling at {times.min():g} to {times.max():g} s reaches outside the trace "
                f"({self.time_s[0]:g} to {self.time_s[-1]:g} s); it is never extrapolated"
            )
        value, cop = self._interpolate(times, scheme)
        line = f"resampled ({scheme}) at {times.size} times, {times[0]:g} to {times[-1]:g} s"
        return self.with_step(line, time_s=times, value=value, cop_m=cop, extra={})

    def _interpolate(self, times: np.ndarray,
                     scheme: str) -> tuple[np.ndarray, np.ndarray | None]:
        if scheme == "cubic":
            from scipy.interpolate import CubicSpline

            value = CubicSpline(self.time_s, self.value, bc_type="natural")(times)
            cop = None
            if self.cop_m is not None:
                cop = CubicSpline(self.time_s, self.cop_m, axis=0, bc_type="natural")(times)
            return value, cop
        value = np.interp(times, self.time_s, self.value)
        cop = None
        if self.cop_m is not None:
            cop = np.column_stack([np.interp(times, self.time_s, c) for c in self.cop_m.T])
        return value, cop

    def provenance(self) -> dict:
        """Where the trace came from and what was done to it (JSON-ready)."""
        return {
            "source": self.source,
            "column": self.column,
            "name": self.name,
            "unit": self.unit,
            "samples": self.samples,
            "start_s": float(self.time_s[0]),
            "end_s": float(self.time_s[-1]),
            "rate_hz": self.rate_hz,
            "uniform": self.uniform,
            "centre_of_pressure": self.cop_m is not None,
            "history": list(self.history),
        }


def check_finite(source: str, column: str, values: np.ndarray) -> None:
    """Refuse NaN or infinite values, naming the column and the first sample."""
    bad = ~np.isfinite(values)
    if np.any(bad):
        rows = bad.reshape(len(values), -1)
        first = int(np.flatnonzero(rows.any(axis=1))[0])
        value = float(values.reshape(len(values), -1)[first][int(np.argmax(rows[first]))])
        raise ArgumentError(
            f"{source}: {column} holds {value!r} at sample {first + 1}; every value must be a "
            "finite number (remove or fill the gap)"
        )


def check_magnitude(source: str, column: str, dimension: str | None,
                    values: np.ndarray) -> None:
    """Refuse a value beyond `MAX_MAGNITUDE` of its dimension (SI), naming the sample: no
    recording of a leg holds it, and its squares leave the doubles' range in a fit."""
    limit = MAX_MAGNITUDE.get(dimension or "")
    if limit is None or values.size == 0:
        return
    flat = np.abs(values.reshape(len(values), -1)).max(axis=1)
    if flat.max() > limit:
        first = int(np.argmax(flat > limit))
        raise ArgumentError(
            f"{source}: {column} holds {float(flat[first]):.4g} {SI_UNITS[dimension or '']} at "
            f"sample {first + 1}, beyond the {limit:.3g} {SI_UNITS[dimension or '']} any "
            "recording of a leg holds (a factor 1e9 of its scale); check the column's unit"
        )


def check_vertical_sign(m: Measurement, flip_sign: bool) -> Measurement:
    """A force trace positive upward: refused when its mean is negative unless `flip_sign`,
    which multiplies it by -1; `flip_sign` on a trace that is not a force is refused."""
    if m.dimension != "force":
        if flip_sign:
            raise ArgumentError(f"<flip_sign> applies to a force; {m.name} is a {m.dimension}")
        return m
    mean = float(np.mean(m.value))
    if flip_sign:
        return m.with_step(f"sign flipped (the mean was {mean:.6g} N)", value=-m.value)
    if mean < 0.0:
        raise ArgumentError(
            f"{m.source}: {m.column or m.name} has a negative mean ({mean:.4g} N); the vertical "
            "force is read positive upward (the plate pushing on the foot): pass <flip_sign> if "
            "the plate reports the force on itself"
        )
    return m


def from_arrays(time_s: object, value: object, name: str, source: str = "arrays",
                flip_sign: bool = False) -> Measurement:
    """A Measurement from arrays: `name` carries the unit (``vertical_force_kN``), converted
    to SI; the sign rule of `check_vertical_sign` applies to forces."""
    parts = split_unit(name)
    if parts is None:
        raise ArgumentError(
            f"<name> {name!r} ends with no unit; name it like vertical_force_N "
            f"(units: {', '.join(UNITS)})"
        )
    quantity, unit = parts
    values = np.asarray(value, dtype=float)
    check_finite(source, name, values)
    values, si, line = to_si(name, unit, values)
    m = Measurement(np.asarray(time_s, dtype=float), values, quantity, si, source, name,
                    (line,) if line else ())
    return check_vertical_sign(m, flip_sign)
