"""The muscle's drive: what the muscle is given over a run, followed alike by every engine.

* `EquationOneDrive` (`EQUATION_ONE`, the default): the paper's Eq. 1, the contractile force
  F(t) = C + A sin(omega t) of the Parameters' three constants; for the Hill muscle, the
  activation a(t) derived from that force (`muscle_law.HillMuscle.derived_activation`).
* `TableDrive`: a time series of one kind (`KINDS`): ``muscle_force_N`` (the Eq. 1 muscle's
  contractile force, a tension), ``activation_1`` or ``excitation_1`` (the Hill muscle's, in
  [0, 1]; an excitation passes through the activation dynamics from the holding activation).

One interpolation per kind, the same in every engine (`drive_kinds.DriveKind.interpolation`): a
force table's natural cubic spline, whose derivative is F'(t) wherever an engine needs the
force's rate; a bounded table's PCHIP, never outside [0, 1]. A table is never extrapolated: a
run's window must lie inside its span (`TableDrive.check_window`). Why these schemes and how well
the engines follow them: the docs' drive tutorial. A held excitation (``held=True``) is read as
the last sample at or before t, piecewise constant (the optimal jump's search), its dynamics
integrated in pieces between the samples.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.drive_kinds import KINDS, check_range, check_samples
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.run_options import exact_text

if TYPE_CHECKING:
    from mtc_mujoco.core.muscle_law import TimeFunction
    from mtc_mujoco.core.parameters import Parameters


class Drive:
    """What every drive answers; the engines ask nothing else of it. ``params`` is the run's
    `Parameters` (Eq. 1 reads its constants; a table ignores them, the Hill muscle's start
    reads its fields)."""

    kind: str = "muscle_force_N"
    is_table: bool = False

    def force_N(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """The contractile force F(t) [N] (a tension) at times ``t`` [s]."""
        raise NotImplementedError

    def force_rate_N_per_s(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """dF/dt [N/s] at times ``t`` [s]."""
        raise NotImplementedError

    def hill_control(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """The Hill muscle's control at times ``t`` [s]: the activation a(t), which with
        hill_activation "dynamics" is the excitation of the activation dynamics."""
        raise NotImplementedError

    def activation_function(self, params: Parameters, t_final_s: float) -> TimeFunction:
        """a(t) the Hill muscle's contractile element takes on [0, t_final_s]."""
        raise NotImplementedError

    def start_force_N(self, params: Parameters) -> float:
        """The tension [N] the muscle-tendon unit carries at t = 0 (isometric start)."""
        raise NotImplementedError

    def start_elongation_m(self, params: Parameters) -> Real:
        """The tendon stretch x0 [m] carrying the start force, g(x0) = F(0)."""
        from mtc_mujoco.core.tendon_law import tendon_law

        return tendon_law(params).elongation(self.start_force_N(params))

    def muscle_rest_length_m(self, params: Parameters) -> Real:
        """The muscle's length at t = 0 in the MuJoCo geometry: shank - slack - x0 [m]."""
        return (params.shank_length_m - params.tendon_slack_length_m
                - self.start_elongation_m(params))

    def force_range_N(self, params: Parameters) -> tuple[float, float]:
        """The smallest and largest contractile force [N] over the drive (MuJoCo's ctrlrange)."""
        raise NotImplementedError

    def peak_force_N(self, params: Parameters) -> float:
        """The largest tension [N] the drive asks of the unit (the stiffest tendon state)."""
        raise NotImplementedError

    def default_duration_s(self, params: Parameters, timestep_s: float) -> float:
        """The window [s] when none is given."""
        raise NotImplementedError

    def check_window(self, duration_s: float, last_sample_s: float) -> None:
        """Refuse a run over ``duration_s`` [s], sampled 0 .. ``last_sample_s``, whose samples
        leave the drive's span."""

    def to_dict(self) -> dict | None:
        """The drive as summary.json's plan holds it (None: Eq. 1, whose constants are the
        parameters')."""
        return None

    def settings(self) -> dict | None:
        """What identifies the drive in a sweep's settings (None: Eq. 1, the default)."""
        return None


@dataclass(frozen=True)
class EquationOneDrive(Drive):
    """Eq. 1 of the paper, F(t) = C + A sin(omega t), from the Parameters' three constants (the
    same numbers, bit for bit, as `Parameters.muscle_force_N`)."""

    def force_N(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """Eq. 1 as a tension [N] at times ``t`` [s] (`Parameters.muscle_force_N`)."""
        return params.muscle_force_N(t)

    def force_rate_N_per_s(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """A omega cos(omega t) [N/s] (`Parameters.muscle_force_rate_N_per_s`)."""
        return params.muscle_force_rate_N_per_s(t)

    def hill_control(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """The activation derived from Eq. 1 (`HillMuscle.derived_activation`), or, where the
        mode is an excitation (`core.activation.EXCITATION_MODES`), its excitation u(t)."""
        from mtc_mujoco.core.activation import EXCITATION_MODES
        from mtc_mujoco.core.muscle_law import HillMuscle

        muscle = HillMuscle(params)
        if params.hill_activation in EXCITATION_MODES:
            return muscle.excitation()(t)
        return muscle.derived_activation(t)

    def activation_function(self, params: Parameters, t_final_s: float) -> TimeFunction:
        """`HillMuscle.activation_function`: derived from Eq. 1, or through the dynamics."""
        from mtc_mujoco.core.muscle_law import HillMuscle

        return HillMuscle(params).activation_function(t_final_s)

    def start_force_N(self, params: Parameters) -> float:
        """F(0) = C."""
        return params.force_offset_N

    def start_elongation_m(self, params: Parameters) -> Real:
        """`Parameters.initial_elongation_m`."""
        return params.initial_elongation_m

    def muscle_rest_length_m(self, params: Parameters) -> Real:
        """`Parameters.muscle_rest_length_m`."""
        return params.muscle_rest_length_m

    def force_range_N(self, params: Parameters) -> tuple[float, float]:
        """C - |A| to C + |A|."""
        offset, amplitude = params.force_offset_N, abs(params.force_amplitude_N)
        return offset - amplitude, offset + amplitude

    def peak_force_N(self, params: Parameters) -> float:
        """C + A."""
        return params.force_offset_N + params.force_amplitude_N

    def default_duration_s(self, params: Parameters, timestep_s: float) -> float:
        """pi / omega: from F(0) over the force's peak back to F(0)."""
        return params.half_period_s


EQUATION_ONE = EquationOneDrive()


@dataclass(frozen=True)
class TableDrive(Drive):
    """A drive read from samples: ``time_s`` [s] (strictly increasing) and ``values`` of
    ``kind`` (a `KINDS` name: ``muscle_force_N`` in N, ``activation_1`` dimensionless),
    interpolated by its kind's scheme, the natural cubic spline or PCHIP (see the module's
    docstring). ``source`` names
    where the samples came from (a file's name, "DataFrame", "arrays"), ``column`` the column
    read there; both are kept for provenance only. ``held``: an excitation held from each
    sample to the next (the module's docstring). Two tables of the same kind, reading and
    samples are equal (and hash equal) whatever their source: the identity is ``sha256``, of
    those and the samples' bytes."""

    time_s: np.ndarray = field(compare=False, repr=False)
    values: np.ndarray = field(compare=False, repr=False)
    kind: str = "muscle_force_N"
    source: str = field(default="arrays", compare=False)
    column: str | None = field(default=None, compare=False)
    held: bool = False
    sha256: str = field(init=False, default="")
    is_table = True

    def __post_init__(self) -> None:
        kind = KINDS.get(self.kind)
        if kind is None:
            raise ArgumentError(
                f"unknown drive kind {self.kind!r}; the kinds are {', '.join(KINDS)}"
            )
        if self.held and self.kind != "excitation_1":
            raise ArgumentError(
                f"a held table is an excitation_1 table only, got kind {self.kind}; hold an "
                "excitation or give the table without <held>"
            )
        t, v = check_samples(self.source, self.time_s, self.values)
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "values", v)
        digest = hashlib.sha256(self.kind.encode())
        if self.held:
            digest.update(b"held")
        digest.update(t.astype("<f8").tobytes())
        digest.update(v.astype("<f8").tobytes())
        object.__setattr__(self, "sha256", digest.hexdigest())
        check_range(self, kind)

    def __getstate__(self) -> dict:
        """The samples and names (the spline is rebuilt on use, not pickled)."""
        return {k: v for k, v in self.__dict__.items() if k != "_spline"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def __hash__(self) -> int:
        return hash((self.kind, self.sha256))

    @property
    def interpolation(self) -> str:
        """How the samples are read between them: "natural" or "pchip" (by the kind), or
        "held" (``held``)."""
        return "held" if self.held else KINDS[self.kind].interpolation

    @property
    def spline(self) -> Any:
        """The interpolant of the samples, not extrapolating: the natural cubic spline (scipy
        CubicSpline) or, for a bounded kind, PCHIP (scipy PchipInterpolator); both piecewise
        cubic polynomials (scipy PPoly)."""
        spline = self.__dict__.get("_spline")
        if spline is None:
            from scipy.interpolate import CubicSpline, PchipInterpolator

            if self.interpolation == "pchip":
                spline = PchipInterpolator(self.time_s, self.values, extrapolate=False)
            else:
                spline = CubicSpline(self.time_s, self.values, bc_type="natural",
                                     extrapolate=False)
            self.__dict__["_spline"] = spline
        return spline

    @property
    def span_s(self) -> tuple[float, float]:
        """The first and last sample times [s]."""
        return float(self.time_s[0]), float(self.time_s[-1])

    @property
    def label(self) -> str:
        """The table as a message names it: its source and column."""
        return f"{self.source}" + (f" (column {self.column})" if self.column else "")

    def value_range(self) -> tuple[float, float]:
        """The interpolant's smallest and largest value over its span: at the samples or where
        its derivative vanishes between them (a held table's: its samples')."""
        if self.held:
            return float(np.min(self.values)), float(np.max(self.values))
        spline = self.spline
        roots = spline.derivative().roots(extrapolate=False)
        roots = roots[np.isfinite(roots)] if len(roots) else roots
        points = np.concatenate([self.values, spline(roots)]) if len(roots) else self.values
        return float(np.min(points)), float(np.max(points))

    @property
    def rounding_s(self) -> float:
        """How far [s] a time may lie past the table's ends and count as on them: four units in
        the last place of its span's ends, the rounding of a grid time k dt (0.1 ms x 6000 is
        0.6000000000000001 s)."""
        first, last = self.span_s
        return 4.0 * float(np.spacing(max(abs(first), abs(last))))

    def _value(self, t: npt.ArrayLike, nu: int = 0) -> Real:
        t = np.asarray(t, dtype=float)
        first, last = self.span_s
        near = self.rounding_s
        # a grid time rounded past an end reads the end; any further out the spline gives NaN
        t = np.where((t > last) & (t <= last + near), last, t)
        t = np.where((t < first) & (t >= first - near), first, t)
        if self.held:  # the last sample at or before t (to the rounding of a grid time)
            index = np.searchsorted(self.time_s, t + near, side="right") - 1
            inside = (t >= first) & (t <= last) & (index >= 0)
            held = self.values[np.clip(index, 0, len(self.values) - 1)]
            out = np.where(inside, held if nu == 0 else 0.0, np.nan)
            return out[()] if np.ndim(out) == 0 else out
        out = self.spline(t, nu)
        return out[()] if np.ndim(out) == 0 else out

    def _require(self, kind: str) -> None:
        if self.kind != kind:
            raise ArgumentError(
                f"the drive table {self.label} holds {self.kind}, not {kind}; the muscle model "
                f"{KINDS[self.kind].muscle_model!r} takes it"
            )

    def force_N(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """The spline's force [N] at times ``t`` [s]."""
        self._require("muscle_force_N")
        return self._value(t)

    def force_rate_N_per_s(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """The spline's derivative [N/s] at times ``t`` [s]."""
        self._require("muscle_force_N")
        return self._value(t, 1)

    def hill_control(self, params: Parameters, t: npt.ArrayLike) -> Real:
        """The table's activation at times ``t`` [s], or its excitation u(t), floored at the
        minimum activation and capped at 1 (`activation.floored_excitation`)."""
        if self.kind == "excitation_1":
            from mtc_mujoco.core.activation import floored_excitation

            return floored_excitation(params, self._value(t))
        self._require("activation_1")
        return self._value(t)

    def activation_function(self, params: Parameters, t_final_s: float) -> TimeFunction:
        """The interpolant itself (an activation table), or the first-order activation dynamics of
        the excitation table's u(t) (`hill_control`) from the holding activation a0, integrated
        to ``t_final_s`` [s] plus `activation.DYNAMICS_MARGIN_S`, or to the table's end where
        that comes first (the module's docstring)."""
        if self.kind != "excitation_1":
            self._require("activation_1")
            return self._value
        from mtc_mujoco.core.activation import DYNAMICS_MARGIN_S, activation_dynamics
        from mtc_mujoco.core.muscle_law import HillMuscle

        last = self.span_s[1]
        if t_final_s > last + self.rounding_s:
            self.check_window(t_final_s, t_final_s)  # refuses it, naming the span
        end = max(min(t_final_s + DYNAMICS_MARGIN_S, last), t_final_s)
        jumps = tuple(float(t) for t in self.time_s[1:] if t < end) if self.held else ()
        return activation_dynamics(params, lambda t: self.hill_control(params, t), t_final_s,
                                   HillMuscle(params).holding_activation(), end_s=end,
                                   jumps=jumps)

    def start_force_N(self, params: Parameters) -> float:
        """F(0) of a force table; for an activation table the Hill muscle's isometric line
        force at a(0) and the start fibre length, cos(alpha) F_max (a(0) FL + FP); for an
        excitation table Eq. 1's C, held by the holding activation a0 (as the step
        excitation's start)."""
        if self.kind == "muscle_force_N":
            return float(self._value(0.0))
        if self.kind == "excitation_1":
            return EQUATION_ONE.start_force_N(params)
        from mtc_mujoco.core.muscle_law import HillMuscle

        muscle = HillMuscle(params)
        a0 = float(self._value(0.0))
        return float(muscle.line_force_N(a0, muscle.start_fibre_length_m, 0.0))

    def start_elongation_m(self, params: Parameters) -> Real:
        """The tendon stretch x0 [m] carrying the start force (an excitation table's: Eq. 1's
        `Parameters.initial_elongation_m`, the same bits)."""
        if self.kind == "excitation_1":
            return EQUATION_ONE.start_elongation_m(params)
        return super().start_elongation_m(params)

    def force_range_N(self, params: Parameters) -> tuple[float, float]:
        """The spline's smallest and largest force over the table [N]."""
        self._require("muscle_force_N")
        return self.value_range()

    def peak_force_N(self, params: Parameters) -> float:
        """The force table's largest value; an activation (or excitation) table's isometric
        line force at its largest value and the start fibre length [N] (the dynamics never
        take the activation past the larger of the excitation's largest value and a0, which
        holds the start force)."""
        low, high = self.value_range()
        if self.kind == "muscle_force_N":
            return high
        from mtc_mujoco.core.muscle_law import HillMuscle

        muscle = HillMuscle(params)
        peak = float(muscle.line_force_N(high, muscle.start_fibre_length_m, 0.0))
        return max(peak, self.start_force_N(params)) if self.kind == "excitation_1" else peak

    def default_duration_s(self, params: Parameters, timestep_s: float) -> float:
        """The table's end, if a whole number of steps reaches it (to `rounding_s`), else the
        largest multiple of the step inside it (at least one step)."""
        end = self.span_s[1]
        steps = max(1, round(end / timestep_s))
        if steps * timestep_s <= end + self.rounding_s:
            return end
        steps = max(1, math.floor(end / timestep_s))
        while steps > 1 and steps * timestep_s > end + self.rounding_s:
            steps -= 1
        return steps * timestep_s

    def check_start(self) -> None:
        """Refuse a table that starts after the run's start, t = 0."""
        first = self.span_s[0]
        if first > 0.0:
            raise ArgumentError(
                f"the drive table {self.label} starts at {exact_text(first)} s, after the run's "
                "start at 0 s (a table is never extrapolated); give samples from t = 0"
            )

    def check_window(self, duration_s: float, last_sample_s: float) -> None:
        """Refuse a run that starts before the table or whose last sample lies past its end."""
        self.check_start()
        first, last = self.span_s
        if last_sample_s <= last + self.rounding_s:
            return
        sample = "" if last_sample_s == duration_s else f", its last sample {last_sample_s:.7g} s"
        raise ArgumentError(
            f"the drive table {self.label} spans {exact_text(first)} to {exact_text(last)} s; "
            f"the run asks for {exact_text(duration_s)} s{sample} (a table is never "
            f"extrapolated); give <duration_s> of at most {exact_text(last)} s or a longer table"
        )

    def to_dict(self) -> dict:
        """The table as summary.json's plan names it (its samples are drive.csv beside it)."""
        first, last = self.span_s
        out = {
            "kind": self.kind,
            "source": self.source,
            "column": self.column,
            "span_s": [first, last],
            "samples": int(len(self.time_s)),
            "sha256": self.sha256,
            "file": DRIVE_FILE,
        }
        return out | ({"interpolation": "held"} if self.held else {})

    def settings(self) -> dict:
        """What identifies the table in a sweep's settings (its content, not its file name)."""
        first, last = self.span_s
        out = {"kind": self.kind, "samples": int(len(self.time_s)), "span_s": [first, last],
               "sha256": self.sha256}
        return out | ({"interpolation": "held"} if self.held else {})


# The table's samples in a run folder, beside summary.json.
DRIVE_FILE = "drive.csv"
