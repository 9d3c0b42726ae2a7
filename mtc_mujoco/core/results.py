"""One result type for every engine: a time series, a summary derived from it, and their files.

`Result` is one run (its plan, summary, time series and engine extras); `BatchRow` one row of a
batch (a sweep's variant): its plan and either its summary or the error that ended it. The
summary's keys, units and meanings are `mtc_mujoco.core.schema.SUMMARY_SCHEMA`; `load` reads a
run folder that `Result.write` made back into a Result.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.errors import ArgumentError, MtcError
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.core.schema import SCHEMA
from mtc_mujoco.core.storage_files import (
    EXTERNAL_LOADS_FILE,
    GRF_FILE,
    external_loads_text,
    grf_text,
    mot_text,
    sto_text,
)

if TYPE_CHECKING:  # pandas is imported on use
    import pandas as pd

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
    """One run: `summary` (peaks, take-off, parameters; SI-named keys, `schema.SUMMARY_SCHEMA`),
    `timeseries` (columns of equal length, `TIMESERIES_COLUMNS` first, then engine extras),
    engine `extras` (objects not written: MuJoCo's qpos at t_k, the bond graph, the OpenSim
    model) and the `plan` that made it (written into summary.json, so `load` can repeat it)."""

    summary: dict
    timeseries: dict[str, np.ndarray]
    extras: dict = field(default_factory=dict)
    plan: RunPlan | None = None

    def __getstate__(self) -> dict:
        """The state that pickles and deep-copies: every extra that pickles (MuJoCo's qpos
        arrays); an extra that does not (the bond graph, the OpenSim model, which hold compiled
        functions and C++ objects) is left out, so a copy's `extras` lacks only those."""
        import pickle

        state = dict(self.__dict__)
        extras = {}
        for key, value in self.extras.items():
            try:
                pickle.dumps(value)
            except Exception:  # noqa: BLE001 - whatever an object's pickling raises
                continue
            extras[key] = value
        state["extras"] = extras
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def summary_frame(self) -> pd.DataFrame:
        """The summary as a pandas DataFrame: one row per key (parameters excluded) with its
        value, unit and meaning from the schema."""
        import pandas as pd

        rows = []
        for key, value in self.summary.items():
            if key == "parameters":
                continue
            entry = SCHEMA.get(key)
            rows.append({"key": key, "value": value, "unit": entry.unit if entry else "",
                         "meaning": entry.meaning if entry else ""})
        return pd.DataFrame(rows).set_index("key")

    def to_dataframe(self) -> pd.DataFrame:
        """The time series as a pandas DataFrame, one column per quantity, named with its SI
        unit (time_s, tendon_force_N, tendon_elongation_m, ...), in timeseries.csv's order."""
        import pandas as pd

        columns = list(TIMESERIES_COLUMNS) + [
            c for c in self.timeseries if c not in TIMESERIES_COLUMNS
        ]
        return pd.DataFrame({c: np.asarray(self.timeseries[c], dtype=float) for c in columns})

    def write(
        self, out_dir: str | os.PathLike, formats: tuple[str, ...] = ("csv",), force: bool = True
    ) -> Path:
        """Write summary.json (with the versions that made it, under `provenance`), the time
        series in `formats` (FORMATS: timeseries.csv; OpenSim's timeseries.sto, coordinates.mot
        and the force plate as grf.mot with its external_loads.xml, `core.storage_files`) and,
        for a run under a drive table, that table (drive.csv, so that
        `load` repeats the run) into `out_dir` as one output set (`transactions.OutputSet`, owner
        "simulate"): all are complete before any is renamed, and a result written there before
        in other formats loses the files these formats do not have. `force=False` refuses a
        folder that already holds one of the files.

        The result is checked again (`check_result`) on exactly what is written."""
        from mtc_mujoco.core.transactions import write_set

        texts = self.files(formats)
        return write_set(out_dir, texts, force, owner="simulate")

    def files(self, formats: tuple[str, ...] = ("csv",)) -> dict[str, str]:
        """The texts `write` writes, by file name (the result checked first)."""
        from mtc_mujoco.core.drive import EQUATION_ONE, TableDrive
        from mtc_mujoco.core.drive_files import drive_csv_text
        from mtc_mujoco.core.invariants import check_result

        if isinstance(formats, str):
            formats = (formats,)
        unknown = [f for f in formats if f not in FORMATS["both"]]
        if unknown or not formats:
            raise ArgumentError(
                f"<formats> {unknown[0] if unknown else '()'!r} is not a time-series format; "
                f"use any of {', '.join(FORMATS['both'])}"
            )
        drive = self.plan.drive if self.plan is not None else EQUATION_ONE
        check_result(self.summary, self.timeseries, drive=drive)
        summary = dict(self.summary)
        if self.plan is not None:
            summary["plan"] = self.plan.to_dict()
        summary["provenance"] = provenance()
        texts = {"summary.json": json_text(summary)}
        if "csv" in formats:
            texts["timeseries.csv"] = _csv_text(self.timeseries)
        if "sto" in formats:
            texts["timeseries.sto"] = sto_text(self.timeseries, _columns(self.timeseries))
            texts["coordinates.mot"] = mot_text(self.timeseries, self.summary["parameters"])
            texts[GRF_FILE] = grf_text(self.timeseries)
            texts[EXTERNAL_LOADS_FILE] = external_loads_text()
        if isinstance(drive, TableDrive):
            texts[DRIVE_FILE] = drive_csv_text(drive)
        return texts


@dataclass
class BatchRow:
    """One row of a batch: the plan it ran and its summary (parameters excluded), or the error
    text that ended it (summary None); `timeseries` and `arrays` (qpos at t_k) when asked for."""

    plan: RunPlan
    summary: dict | None = None
    error: str | None = None
    timeseries: dict | None = None
    arrays: dict | None = None
    # the error's message with its <argument> marks, for a caller that names them its own way
    error_template: str | None = None

    @classmethod
    def failed(cls, plan: RunPlan, template: str) -> BatchRow:
        """The row of a run that failed with the message ``template`` (<argument> marks are
        rendered as the API's names in ``error``, kept in ``error_template``)."""
        return cls(plan, error=MtcError(template).render(), error_template=template)

    @property
    def ok(self) -> bool:
        """Whether the run gave a summary."""
        return self.error is None


def load(run_dir: str | os.PathLike) -> Result:
    """The run a folder holds (written by `Result.write` or `mtc-mujoco simulate --out`): its
    summary.json (with the plan and parameters), timeseries.csv and, for a run under a drive
    table, drive.csv (checked against the sha256 the plan records), as a Result; its plan
    repeats the run (`run_plan(load(dir).plan)`).

    The files are read as one set (`transactions.read_set_files`: a swap stopped part-way is
    finished first, a set replaced while read is read again), each through the input reader,
    and every value of the plan is checked as `make_plan` checks a caller's
    (`RunPlan.from_dict`). Raises ArgumentError naming the missing, unreadable or damaged file
    and what to do."""
    from mtc_mujoco.core.transactions import read_set_files

    folder = Path(run_dir)
    summary_path, series_path = folder / "summary.json", folder / "timeseries.csv"
    if not (summary_path.exists() or summary_path.is_symlink()):
        raise ArgumentError(
            f"{summary_path} is missing; give a folder a run was written to (Result.write, or "
            "mtc-mujoco simulate into a folder)"
        )
    if not (series_path.exists() or series_path.is_symlink()):
        raise ArgumentError(
            f"{series_path} is missing; write the run with its CSV time series to load it"
        )
    names = ["summary.json", "timeseries.csv"]
    files = read_set_files(folder, names, "the run file")
    summary = _summary_record(files["summary.json"], summary_path)
    plan_dict = summary.pop("plan", None)
    drive = None
    if isinstance(plan_dict, dict) and "drive" in plan_dict:
        from mtc_mujoco.core.drive_files import read_run_drive

        files = read_set_files(folder, [*names, DRIVE_FILE], "the run file")
        summary = _summary_record(files["summary.json"], summary_path)
        plan_dict = summary.pop("plan", None)
        drive = read_run_drive(folder, plan_dict["drive"], files[DRIVE_FILE])
    summary.pop("provenance", None)
    source = f"{summary_path}'s plan"
    plan = (RunPlan.from_dict(plan_dict, summary["parameters"], drive, source)
            if plan_dict is not None else None)
    timeseries = parse_timeseries(files["timeseries.csv"], series_path)
    return Result(summary=summary, timeseries=timeseries, plan=plan)


def _summary_record(data: bytes, path: Path) -> dict:
    """summary.json's object, of the shape `Result.write` gives it (refused otherwise)."""
    from mtc_mujoco.core.input_files import decode_text, parse_json

    summary = parse_json(decode_text(data, path, "the run file"), path, "the run file")
    if not isinstance(summary, dict) or not isinstance(summary.get("parameters"), dict):
        raise ArgumentError(
            f"{path} is not a run's summary (an object with its parameters); give a folder a "
            "run was written to"
        )
    return summary


RESULT_FILES = ["summary.json", "timeseries.csv"]
DRIVE_FILE = "drive.csv"  # a drive table's samples beside summary.json (`core.drive`)
# --format choices -> the files they write besides summary.json
FORMAT_FILES = {
    "csv": ["timeseries.csv"],
    "sto": ["timeseries.sto", "coordinates.mot", GRF_FILE, EXTERNAL_LOADS_FILE],
}
FORMATS = {"csv": ("csv",), "sto": ("sto",), "both": ("csv", "sto")}


def result_files(formats: tuple[str, ...], table: bool = False) -> list[str]:
    """The files `Result.write(out, formats)` writes (``table``: the run is under a drive
    table, written beside them as drive.csv)."""
    files = ["summary.json"] + [name for f in formats for name in FORMAT_FILES[f]]
    return files + [DRIVE_FILE] if table else files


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


def _trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    """``np.trapezoid(y, t)`` for 1-D arrays: its own operations in its order (the same bits),
    without its general-case bookkeeping."""
    return float(np.add.reduce((t[1:] - t[:-1]) * (y[1:] + y[:-1]) / 2.0))


def summarize(ts: dict[str, np.ndarray], **header: object) -> dict:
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
    from mtc_mujoco.core.input_files import read_input_bytes

    return parse_timeseries(read_input_bytes(path, "the run file"), Path(path))


def parse_timeseries(data: bytes, path: Path) -> dict[str, np.ndarray]:
    """A run's timeseries.csv (its bytes) as columns; refused naming the line of a row that is
    not one finite number per column, or a header without time_s."""
    from mtc_mujoco.core.input_files import csv_rows, decode_text

    rows = csv_rows(decode_text(data, path, "the run file"), str(path))
    header = [name.strip() for name in rows[0][1]] if rows else []
    if "time_s" not in header or len(set(header)) != len(header) or len(rows) < 2:
        raise ArgumentError(
            f"{path} is not a run's time series (a header with time_s, then its rows); write "
            "the run again"
        )
    data_rows = np.empty((len(rows) - 1, len(header)))
    for i, (line, cells) in enumerate(rows[1:]):
        try:
            if len(cells) != len(header):
                raise ValueError
            data_rows[i] = [float(cell) for cell in cells]
        except ValueError:
            raise ArgumentError(
                f"{path}: line {line} is not {len(header)} numbers; write the run again"
            ) from None
    if not np.all(np.isfinite(data_rows)):
        raise ArgumentError(f"{path} holds a value that is not finite; write the run again")
    return {name: data_rows[:, i] for i, name in enumerate(header)}


def ankle_pivot_estimates(params: Parameters, ts: dict[str, np.ndarray]) -> dict:
    """The tendon force read off the toe force at its peak, as the paper's section 2.4 does.

    A rigid plate balanced about the ankle gives T = R l1 / (l2 - l1) = 3 R. Reading the lever the
    other way round, T = R (l2 - l1) / l1 = R / 3, is nine times smaller: (l1 / (l2 - l1))^2 = 9,
    close to the paper's factor of 8.5 between its 350 N and the experiment's 3081 N.
    """
    i = int(np.argmax(ts["toe_reaction_force_N"]))
    balance, inverted = ankle_pivot_readings_N(params, float(ts["toe_reaction_force_N"][i]))
    l1, heel_arm = params.toe_to_ankle_m, params.heel_arm_about_ankle_m
    return {
        "toe_force_peak_time_s": float(ts["time_s"][i]),
        "tendon_force_at_toe_force_peak_N": float(ts["tendon_force_N"][i]),
        "tendon_force_from_toe_force_N": float(balance),
        "tendon_force_from_toe_force_inverted_lever_N": float(inverted),
        "inverted_lever_factor": (l1 / heel_arm) ** 2,
    }


def ankle_pivot_readings_N(params: Parameters, toe_force_N: Real) -> tuple[Real, Real]:
    """The two ankle-pivot readings of a toe force R [N] (a number or an array): the rigid
    balance about the ankle, T = R l1 / (l2 - l1), and the lever read the other way round,
    T = R (l2 - l1) / l1 (`ankle_pivot_estimates`)."""
    l1, heel_arm = params.toe_to_ankle_m, params.heel_arm_about_ankle_m
    return toe_force_N * l1 / heel_arm, toe_force_N * heel_arm / l1


def build_result(plan: RunPlan, ts: dict[str, np.ndarray], entries: dict,
                 extras: dict | None = None, summary: dict | None = None) -> Result:
    """A run's Result from its time series and engine entries: the summary's header (from the
    plan), the schema's common keys (`summarize`; or ``summary``, an engine's own, already
    built the same way), the ankle-pivot reading when the plan's pivot is the ankle, the
    engine's entries and the parameters."""
    if summary is None:
        summary = summarize(
            ts,
            scenario=plan.scenario,
            engine=plan.engine,
            pivot=plan.pivot,
            tendon_law=plan.params.tendon_law,
            timestep_s=plan.timestep_s,
        )
    else:
        summary = dict(summary)
    if plan.pivot == "ankle":
        summary.update(ankle_pivot_estimates(plan.params, ts))
    summary.update(entries)
    summary["parameters"] = plan.params.as_dict()
    return Result(summary=summary, timeseries=ts, extras=extras or {}, plan=plan)
