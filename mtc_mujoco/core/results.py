"""One result type for every engine: a time series, a summary derived from it, and their files."""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mtc_mujoco.core.files import write_files
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.core.storage_files import mot_text, sto_text

# The output schema shared by every engine (timeseries.csv columns, in order).
TIMESERIES_COLUMNS = (
    "time_s",
    "muscle_force_N",
    "tendon_force_N",
    "tendon_elongation_m",
    "tendon_velocity_m_per_s",
    "tendon_power_W",
    "toe_reaction_force_N",
    "toe_moment_Nm",
    "body_height_m",
    "foot_angle_rad",
)


@dataclass
class Result:
    """One run: `summary` (peaks, take-off, parameters; SI-named keys), `timeseries` (columns
    of equal length, `TIMESERIES_COLUMNS` first, then engine extras) and engine `extras`."""

    summary: dict
    timeseries: dict[str, np.ndarray]
    extras: dict = field(default_factory=dict)  # engine-specific objects (not written)

    def to_dataframe(self):
        """The time series as a pandas DataFrame, one column per quantity, named with its SI
        unit (time_s, tendon_force_N, tendon_elongation_m, ...), in timeseries.csv's order."""
        import pandas as pd

        columns = list(TIMESERIES_COLUMNS) + [
            c for c in self.timeseries if c not in TIMESERIES_COLUMNS
        ]
        return pd.DataFrame({c: np.asarray(self.timeseries[c], dtype=float) for c in columns})

    def write(self, out_dir: str | os.PathLike, formats: tuple[str, ...] = ("csv",)) -> Path:
        """Write summary.json (with the versions that made it, under `provenance`) and the time
        series in `formats` (FORMATS: timeseries.csv; OpenSim's timeseries.sto and
        coordinates.mot); all are complete before any is renamed.

        The result is checked again (`check_result`) on exactly what is written."""
        from mtc_mujoco.core.invariants import check_result

        check_result(self.summary, self.timeseries)
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        summary = {**self.summary, "provenance": provenance()}
        texts = {"summary.json": json.dumps(summary, indent=2, allow_nan=False) + "\n"}
        if "csv" in formats:
            texts["timeseries.csv"] = _csv_text(self.timeseries)
        if "sto" in formats:
            l1 = self.summary["parameters"]["toe_to_ankle_m"]
            texts["timeseries.sto"] = sto_text(self.timeseries, _columns(self.timeseries))
            texts["coordinates.mot"] = mot_text(self.timeseries, l1)
        write_files(out, texts)
        return out


RESULT_FILES = ["summary.json", "timeseries.csv"]
# --format choices -> the files they write besides summary.json
FORMAT_FILES = {"csv": ["timeseries.csv"], "sto": ["timeseries.sto", "coordinates.mot"]}
FORMATS = {"csv": ("csv",), "sto": ("sto",), "both": ("csv", "sto")}


def result_files(formats: tuple[str, ...]) -> list[str]:
    """The files `Result.write(out, formats)` writes."""
    return ["summary.json"] + [name for f in formats for name in FORMAT_FILES[f]]


def peak_time(t: np.ndarray, y: np.ndarray) -> float:
    """Time of the maximum, refined by a parabola through the three samples around it."""
    i = int(np.argmax(y))
    if 0 < i < len(y) - 1:
        y0, y1, y2 = y[i - 1], y[i], y[i + 1]
        denom = y0 - 2.0 * y1 + y2
        if denom < 0.0:
            shift = 0.5 * (y0 - y2) / denom
            return float(t[i] + shift * (t[i + 1] - t[i - 1]) / 2.0)
    return float(t[i])


# The summary keys every engine reports after its header, in `summarize`'s order.
SUMMARY_KEYS = (
    "duration_s",
    "tendon_force_peak_N",
    "tendon_force_peak_time_s",
    "tendon_elongation_peak_mm",
    "tendon_velocity_max_m_per_s",
    "tendon_velocity_min_m_per_s",
    "tendon_power_max_W",
    "tendon_power_min_W",
    "tendon_energy_stored_J",
    "toe_reaction_force_peak_N",
    "toe_moment_peak_Nm",
)


def _trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    """``np.trapezoid(y, t)`` for 1-D arrays: its own operations in its order (the same bits),
    without its general-case bookkeeping."""
    return float(np.add.reduce((t[1:] - t[:-1]) * (y[1:] + y[:-1]) / 2.0))


def summarize(ts: dict[str, np.ndarray], **header) -> dict:
    """The summary keys of the schema, computed from a time series."""
    t = ts["time_s"]
    force = ts["tendon_force_N"]
    velocity = ts["tendon_velocity_m_per_s"]
    power = ts["tendon_power_W"]
    summary = dict(header)
    summary.update(
        {
            "duration_s": float(t[-1] - t[0]),
            "tendon_force_peak_N": float(np.max(force)),
            "tendon_force_peak_time_s": peak_time(t, force),
            "tendon_elongation_peak_mm": float(np.max(ts["tendon_elongation_m"]) * 1e3),
            "tendon_velocity_max_m_per_s": float(np.max(velocity)),
            "tendon_velocity_min_m_per_s": float(np.min(velocity)),
            "tendon_power_max_W": float(np.max(power)),
            "tendon_power_min_W": float(np.min(power)),
            # Work done on the tendon while it lengthens: the integral of the positive power.
            "tendon_energy_stored_J": _trapezoid(np.maximum(power, 0.0), t),
            "toe_reaction_force_peak_N": float(np.max(ts["toe_reaction_force_N"])),
            "toe_moment_peak_Nm": float(np.max(ts["toe_moment_Nm"])),
        }
    )
    check_finite(summary, ts)
    return summary


def check_finite(summary: dict, ts: dict[str, np.ndarray]) -> None:
    """Refuse to hand out NaN or infinite numbers as if they were results."""
    for name, column in ts.items():
        # A sum is finite only if every term is (or it overflowed: then the exact test below
        # finds nothing), and costs a third of isfinite + all on these short columns.
        if math.isfinite(np.add.reduce(column, axis=None)):
            continue
        if not np.all(np.isfinite(column)):
            raise FloatingPointError(f"non-finite values in {name}; the run diverged")
    for name, value in summary.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise FloatingPointError(f"non-finite summary value {name}; the run diverged")


def _columns(ts: dict[str, np.ndarray]) -> list[str]:
    return list(TIMESERIES_COLUMNS) + [c for c in ts if c not in TIMESERIES_COLUMNS]


def _csv_text(ts: dict[str, np.ndarray]) -> str:
    columns = _columns(ts)
    rows = np.column_stack([np.asarray(ts[c], dtype=float) for c in columns])
    lines = [",".join(columns)]
    lines += [",".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def read_timeseries(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a timeseries CSV written by a run: column name -> array of values (SI units)."""
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    return {name: data[:, i] for i, name in enumerate(header)}
