"""Deviation rows: one engine output's largest departure from a reference, with its tolerance;
the functions that make them sample by sample or from summary entries, and their table."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.results import Result

# (tolerance relative to the reference's peak, absolute tolerance): one of them None
Tolerance = tuple[float | None, float | None]
Tolerances = Mapping[str, Tolerance]

# MuJoCo's paper-scenario tolerances against the bond graph, by column: (relative to the
# reference's peak, absolute); `compare` holds MuJoCo to them, `compare_opensim_hill` OpenSim.
MUJOCO_TOLERANCES: dict[str, Tolerance] = {
    "tendon_force_N": (5e-3, None),
    "tendon_elongation_m": (5e-3, None),
    "tendon_velocity_m_per_s": (5e-2, None),
    "tendon_power_W": (5e-2, None),
    "toe_reaction_force_N": (2e-2, None),
    "toe_moment_Nm": (2e-2, None),
    "body_height_m": (None, 1e-4),
    "foot_angle_rad": (None, 1e-5),
}

@dataclass(frozen=True)
class Deviation:
    """One engine output's maximal deviation from its reference, with its tolerance."""

    engine: str
    reference: str
    column: str
    max_abs: float
    scale: float  # the reference's peak |value|, or 1 for absolute tolerances
    tolerance: float  # in units of `scale`
    absolute: bool = False  # the tolerance is in the output's own units, not of its peak

    @property
    def relative(self) -> float:
        """max_abs / scale: the deviation relative to the reference's peak (or absolute)."""
        return self.max_abs / self.scale

    @property
    def passed(self) -> bool:
        """Whether the relative deviation is within the tolerance."""
        return bool(self.relative <= self.tolerance)


def relative_tolerance(tolerances: Tolerances, column: str) -> float:
    """The tolerance of ``column`` relative to the reference's peak (a relative one)."""
    relative = tolerances[column][0]
    if relative is None:
        raise KeyError(f"{column} is held to an absolute tolerance")
    return relative


def deviations(result: Result, reference: Result, engine: str, reference_name: str,
               tolerances: Tolerances) -> list[Deviation]:
    """Largest deviation of each column, sample by sample on the shared time grid."""
    t_a, t_b = result.timeseries["time_s"], reference.timeseries["time_s"]
    n = min(len(t_a), len(t_b))
    # The engines run on one grid; in the free scenario one may stop a sample earlier at take-off.
    if abs(len(t_a) - len(t_b)) > 1 or not np.allclose(t_a[:n], t_b[:n], rtol=0, atol=1e-9):
        raise RunFailure(
            f"{engine} and {reference_name} were sampled at different times "
            f"({len(t_a)} and {len(t_b)} samples); they cannot be compared sample by sample"
        )
    rows = []
    for column, (rel, abs_tol) in tolerances.items():
        a, b = result.timeseries[column][:n], reference.timeseries[column][:n]
        max_abs = float(np.max(np.abs(a - b)))
        if rel is not None:
            rows.append(
                Deviation(engine, reference_name, column, max_abs, float(np.max(np.abs(b))), rel)
            )
        else:
            rows.append(Deviation(engine, reference_name, column, max_abs, 1.0,
                                  float(abs_tol or 0.0), True))
    return rows


def summary_deviations(result: Result, reference: Result, engine: str, reference_name: str,
                       tolerances: Tolerances) -> list[Deviation]:
    """Rows for scalar summary entries (a take-off time, a jump height)."""
    rows = []
    for key, (rel, abs_tol) in tolerances.items():
        a, b = result.summary.get(key), reference.summary.get(key)
        if a is None or b is None:  # e.g. no take-off in one engine: fails visibly
            rows.append(Deviation(engine, reference_name, key, float("inf"), 1.0, 0.0))
            continue
        max_abs = abs(float(a) - float(b))
        if rel is not None:
            rows.append(Deviation(engine, reference_name, key, max_abs, abs(float(b)), rel))
        else:
            rows.append(Deviation(engine, reference_name, key, max_abs, 1.0,
                                  float(abs_tol or 0.0), True))
    return rows


def every(result: Result, k: int) -> Result:
    """The result with every k-th sample of its time series (the same object for k = 1)."""
    if k == 1:
        return result
    ts = {name: np.asarray(col)[::k] for name, col in result.timeseries.items()}
    return Result(summary=result.summary, timeseries=ts, extras=result.extras, plan=result.plan)


def format_rows(rows: Sequence[Deviation]) -> str:
    """The deviation rows as a printable table."""
    vs = max([10] + [len(r.reference) for r in rows])
    lines = [
        f"{'engine':9} {'vs':{vs}} {'output':24} {'max |dev|':>12} {'of peak':>10} "
        f"{'tolerance':>10}  result"
    ]
    for r in rows:
        unit = "abs" if r.absolute else "of peak"
        verdict = "reported" if r.tolerance == float("inf") else ("ok" if r.passed else "FAIL")
        lines.append(
            f"{r.engine:9} {r.reference:{vs}} {r.column:24} {r.max_abs:12.4g} "
            f"{r.relative:10.3g} {r.tolerance:10.3g}  {verdict} ({unit})"
        )
    return "\n".join(lines)


# The deviations as the report prints them: two significant digits, the digits every machine
# the lock supports reproduces (a third varies with the CPU: OpenSim's error-controlled steps
# gave a peak-force deviation of 0.005474 N on one and 0.005473 N on another), against a
# tolerance that needs no more; one below ROUND_OFF (of the peak, or in SI units for an
# absolute row) is the doubles' round-off, whose digits differ between machines, and is shown
# as that bound.
DEVIATION_DIGITS = 2
ROUND_OFF = 1e-12


def deviation_cells(r: Deviation) -> tuple[str, str]:
    """(max abs deviation, relative) of a deviation row as the report prints them."""
    if r.relative < ROUND_OFF:
        bound = f"< {ROUND_OFF:g}"
        return (bound if r.absolute else "round-off"), bound
    return f"{r.max_abs:.{DEVIATION_DIGITS}g}", f"{r.relative:.{DEVIATION_DIGITS}g}"
