"""The metrics of a force-plate jump, as jump-analysis tools report them: `jump_metrics`.

From the events of `core.jump_events` (quiet stance, onset, take-off, landing) and the body's
velocity v(t) (the impulse-momentum integral of (F - W) / m from the quiet stance's start, m =
W / g): the take-off velocity and jump height v_to^2 / (2 g) (at the take-off sample, or at the
one before it, jumpmetrics' "last-contact"); the net impulse J and its jump height
(J / m)^2 / (2 g); the flight time T and g T^2 / 8; the peak force; the rate of force
development (jumpmetrics' "slope" and "instantaneous peak" RFD); the peak power F v; the time to
take-off and a counter-movement's depth. Each definition: the docs' jump-metrics tutorial.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.jump_events import JumpEvents, body_kinematics, find_jump_events
from mtc_mujoco.core.jump_options import JumpOptions
from mtc_mujoco.core.measurement import Measurement

# (field, label, unit, format) of the printed table, in its order
TABLE = (
    ("body_weight_N", "body weight", "N", "{:.2f}"),
    ("body_mass_kg", "body mass", "kg", "{:.3f}"),
    ("noise_N", "quiet stance noise (SD)", "N", "{:.3f}"),
    ("takeoff_velocity_m_per_s", "take-off velocity", "m/s", "{:.4f}"),
    ("jump_height_m", "jump height (take-off velocity)", "m", "{:.4f}"),
    ("net_impulse_N_s", "net impulse, onset to take-off", "N s", "{:.3f}"),
    ("jump_height_impulse_m", "jump height (net impulse)", "m", "{:.4f}"),
    ("flight_time_s", "flight time", "s", "{:.4f}"),
    ("jump_height_flight_time_m", "jump height (flight time)", "m", "{:.4f}"),
    ("peak_force_N", "peak force", "N", "{:.2f}"),
    ("rfd_N_per_s", "rate of force development (mean)", "N/s", "{:.1f}"),
    ("peak_rfd_N_per_s", "rate of force development (peak)", "N/s", "{:.1f}"),
    ("peak_power_W", "peak power", "W", "{:.1f}"),
    ("time_to_takeoff_s", "time to take-off", "s", "{:.4f}"),
    ("countermovement_depth_m", "counter-movement depth", "m", "{:.4f}"),
)


@dataclass(frozen=True)
class JumpMetrics:
    """A jump's metrics (see the module's docstring), its events and the rules that found them.

    The fields ending with a unit are the metrics; flight_time_s and jump_height_flight_time_m
    are None without a landing, countermovement_depth_m for a squat jump. source, column and
    history: the trace read and what was done to it since its file.
    """

    events: JumpEvents
    options: JumpOptions
    source: str
    column: str
    history: tuple[str, ...]
    body_weight_N: float
    body_mass_kg: float
    noise_N: float
    takeoff_velocity_m_per_s: float
    jump_height_m: float
    net_impulse_N_s: float
    jump_height_impulse_m: float
    flight_time_s: float | None
    jump_height_flight_time_m: float | None
    peak_force_N: float
    rfd_N_per_s: float
    peak_rfd_N_per_s: float
    peak_power_W: float
    time_to_takeoff_s: float
    countermovement_depth_m: float | None

    @property
    def window_s(self) -> tuple[float, float]:
        """The movement's span in the file's clock: onset to take-off [s]."""
        return self.events.onset.time_s, self.events.takeoff.time_s

    def metrics(self) -> dict[str, float | None]:
        """The metrics by name (with their units), in the table's order."""
        return {name: getattr(self, name) for name, *_ in TABLE}

    def as_dict(self) -> dict[str, object]:
        """What jump_metrics.json holds: the trace, the rules, the events, the metrics."""
        from mtc_mujoco.core.provenance import provenance

        return {"source": self.source, "column": self.column, "history": list(self.history),
                "options": self.options.as_dict(), "events": self.events.as_dict(),
                "metrics": self.metrics(), "provenance": provenance()}

    def to_json(self) -> str:
        """jump_metrics.json's text (no NaN: an absent metric is null)."""
        import json

        return json.dumps(self.as_dict(), indent=2, allow_nan=False) + "\n"

    def table(self) -> str:
        """The metrics as printable lines: the events' times, then quantity, value, unit."""
        e = self.events
        landing = "none" if e.landing is None else f"{e.landing.time_s:.4f} s"
        lines = [f"{self.source}: {e.kind} jump, {e.rate_hz:g} Hz; quiet stance "
                 f"{e.quiet_start.time_s:.4f} to {e.quiet_end.time_s:.4f} s, onset "
                 f"{e.onset.time_s:.4f} s, take-off {e.takeoff.time_s:.4f} s, landing {landing}",
                 f"{'quantity':36} {'value':>12}  unit"]
        for name, label, unit, fmt in TABLE:
            value = getattr(self, name)
            lines.append(f"{label:36} {'-' if value is None else fmt.format(value):>12}  {unit}")
        return "\n".join(lines)


def _rfd(force: np.ndarray, rate_hz: float, start: int, peak: int) -> tuple[float, float]:
    """The mean and the largest central-difference slope [N/s] from ``start`` to ``peak``."""
    if peak <= start:
        return 0.0, 0.0
    mean = float((force[peak] - force[start]) * rate_hz / (peak - start))
    slope = np.gradient(force) * rate_hz
    return mean, float(np.max(slope[max(start, 1):max(peak, 2)]))


def metrics_from_events(m: Measurement, events: JumpEvents, options: JumpOptions) -> JumpMetrics:
    """The metrics of trace ``m`` given its events (the module's docstring)."""
    force, rate, g = m.value, m.rate_hz, options.gravity_m_per_s2
    quiet, start, takeoff = events.quiet_start.sample, events.onset.sample, events.takeoff.sample
    weight = float(np.mean(force[quiet:events.quiet_end.sample]))
    noise = float(np.std(force[quiet:events.quiet_end.sample]))
    mass = weight / g
    velocity, displacement = body_kinematics(force, rate, quiet, weight, g)
    end = takeoff if options.velocity_at == "takeoff" else takeoff - 1
    v_to = float(velocity[end])
    if v_to <= 0.0:
        raise ArgumentError(
            f"{m.source}: the impulse gives a take-off velocity of {v_to:.4g} m/s, not upward; "
            f"check the body weight ({weight:.6g} N from the quiet stance) and the force's sign")
    impulse = float(np.sum(0.5 * (force[start + 1:end + 1] + force[start:end]) - weight) / rate)
    flight = None if events.landing is None else events.landing.time_s - events.takeoff.time_s
    rfd_start = start if events.braking_start is None else events.braking_start.sample
    rfd, peak_rfd = _rfd(force, rate, rfd_start, events.peak_force.sample)
    depth = None
    if events.kind == "counter-movement":
        depth = float(-np.min(displacement[start:takeoff + 1]))
    power = force[start:takeoff + 1] * velocity[start:takeoff + 1]
    if not np.all(np.isfinite(power)) or not np.isfinite(impulse):
        raise ArgumentError(f"{m.source}: the metrics are not finite numbers; check "
                            f"<gravity_m_per_s2> ({g:g} m/s^2) and the trace")
    return JumpMetrics(
        events, options, m.source, m.column or m.name, m.history, weight, mass, noise, v_to,
        v_to**2 / (2.0 * g), impulse, (impulse / mass) ** 2 / (2.0 * g), flight,
        None if flight is None else g * flight**2 / 8.0,
        float(force[events.peak_force.sample]), rfd, peak_rfd, float(np.max(power)),
        events.takeoff.time_s - events.onset.time_s, depth)


def jump_metrics(data: str | os.PathLike | Measurement, column: str | None = None, *,
                 options: JumpOptions | None = None, platform: int = 1, flip_sign: bool = False,
                 lowpass_hz: float | None = None, **fields: object) -> JumpMetrics:
    """The jump metrics of a force-plate recording, a `JumpMetrics`.

    data: a file (.csv, .mot/.sto, .c3d: `read_measurement`, with ``column``, ``platform``,
    ``flip_sign`` and ``lowpass_hz``) or a `Measurement` of the vertical force; options: the
    rules (`JumpOptions`), or its fields as keywords (``onset_sd=10``). ArgumentError (one
    line) for a trace without quiet stance, onset or take-off.
    """
    mine, rest = JumpOptions.split(fields)
    if rest:
        raise ArgumentError(f"unknown argument {sorted(rest)[0]!r}; valid names: "
                            f"{', '.join(JumpOptions.field_names())}")
    options = JumpOptions.make(options, **mine)
    if isinstance(data, Measurement):
        if column is not None or flip_sign or lowpass_hz is not None:
            raise ArgumentError("<column>, <flip_sign> and <lowpass_hz> apply to a file; a "
                                "Measurement is already read")
        m = data
    else:
        from mtc_mujoco.core.measurement_readers import read_measurement

        m = read_measurement(data, column, platform=platform, flip_sign=flip_sign,
                             lowpass_hz=lowpass_hz)
    return metrics_from_events(m, find_jump_events(m, options), options)
