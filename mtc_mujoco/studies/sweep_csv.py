"""The sweep CSV and its folder: columns, cells, appending whole rows, resuming.

A sweep folder holds `sweep.csv` (one row per variant, floats written with ``repr`` so they read
back bit for bit) and `sweep.json` (the settings that made it; a folder holding another sweep's is
refused). Every batch is appended with one `os.write` and an `fsync`, so a killed sweep leaves
only whole rows; a torn last line, should a write ever be cut short, is dropped on resuming.
Used by `mtc_mujoco.studies.sweep` (which re-exports the public names).
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.geometry import FREE_SUMMARY_KEYS
from mtc_mujoco.core.parameters import CHOICE_FIELDS
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.core.schema import SUMMARY_KEYS

CSV_NAME = "sweep.csv"
CONFIG_NAME = "sweep.json"
# Summary keys, in the order `simulate(...)` builds them (tests/test_sweep.py holds them to it).
HEADER_KEYS = ("scenario", "engine", "pivot", "tendon_law", "timestep_s")

MUJOCO_KEYS = ("integrator", "constraint_violation_max_mm", "stability_limit_timestep_s")
OPENSIM_KEYS = (
    "integrator",
    "integrator_accuracy",
    "opensim_version",
    "constraint_violation_max_mm",
)
FREE_KEYS = FREE_SUMMARY_KEYS  # the jump summary, defined once beside the take-off rule
STRING_COLUMNS = frozenset(
    {"error", "scenario", "engine", "pivot", "integrator", "takeoff_reason", *CHOICE_FIELDS}
    | {"opensim_version"}
)


def columns_for(param_names: list[str], engine: str, scenario: str) -> list[str]:
    """The sweep CSV's columns: the swept fields, error, then every summary key `simulate`
    reports for this engine and scenario (in its order)."""
    cols = [*param_names, "error", *HEADER_KEYS, *SUMMARY_KEYS]
    if engine == "mujoco":
        cols += MUJOCO_KEYS
        if scenario == "free":
            cols += FREE_KEYS
    elif engine == "opensim":
        cols += OPENSIM_KEYS + (FREE_KEYS if scenario == "free" else ())
    elif engine == "bondgraph" and scenario == "free":
        cols += (*FREE_KEYS, "loop_drift_max_m")  # the free graph's own check of its geometry
    return cols


# --------------------------------------------------------------------------------------------
# The CSV
# --------------------------------------------------------------------------------------------
def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return float.__repr__(value)  # round-trips exactly (a numpy float64 the same way)
    return str(value)


def _parse_cell(column: str, text: str):
    if text == "":
        return None
    if column in STRING_COLUMNS:
        return text
    try:
        return float(text)
    except ValueError:
        return text


class DamagedSweepFile(RunFailure):
    """A sweep CSV that cannot be read as one (a run-time fault: exit 1)."""


def read_sweep_csv(path: str | os.PathLike) -> list[dict]:
    """Rows of a sweep CSV with numbers as floats and empty cells as None; a row with more or
    fewer cells than the header, or an unreadable file, raises DamagedSweepFile naming the
    line and the fix."""
    rows = []
    try:
        with open(path, newline="") as handle:
            reader = csv.DictReader(handle)
            for row in reader:
                if None in row or None in row.values():  # too many or too few cells
                    cells = sum(v is not None for k, v in row.items() if k is not None)
                    cells += len(row.get(None) or ())
                    raise DamagedSweepFile(
                        f"{path} line {reader.line_num} has {cells} cells where the header "
                        f"has {len(reader.fieldnames)}; it is damaged: delete that line (or "
                        "the file) to resume, or choose another --out"
                    )
                rows.append({k: _parse_cell(k, v) for k, v in row.items()})
    except (csv.Error, UnicodeDecodeError) as error:
        raise DamagedSweepFile(
            f"{path} cannot be read as a sweep CSV ({error}); delete it or choose another --out"
        ) from None
    return rows


def _repair_tail(path: Path) -> bool:
    """Cut a torn last line (no newline) off; True when something was cut."""
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return False
    keep = data.rfind(b"\n") + 1
    with open(path, "r+b") as handle:
        handle.truncate(keep)
        handle.flush()
        os.fsync(handle.fileno())
    return True


def _append(path: Path, rows: list[list[str]], header: list[str] | None = None) -> None:
    """Append rows with one write and an fsync: a killed process leaves whole rows only. The
    `header` goes first when the file is new, so a sweep that fails before its first row
    leaves no header-only file."""
    if header is not None and (not path.exists() or path.stat().st_size == 0):
        rows = [header, *rows]
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows)
    data = buffer.getvalue().encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        view = memoryview(data)
        while view:
            written = os.write(fd, view)
            view = view[written:]
        os.fsync(fd)
    finally:
        os.close(fd)


def _variant_key(values: dict, names: list[str]) -> tuple:
    return tuple(values[n] if n in CHOICE_FIELDS else float(values[n]) for n in names)


def open_csv(csv_path: Path, columns: list[str]) -> list[str]:
    """Check a resumed CSV's header (after cutting a torn last line); returns the notes for the
    user (the cut, if any)."""
    notes = []
    if csv_path.exists() and csv_path.stat().st_size:
        if _repair_tail(csv_path):
            notes.append(f"dropped a torn last line of {csv_path}")
        try:
            with open(csv_path, newline="") as handle:
                header = next(csv.reader(handle), None)
        except (csv.Error, UnicodeDecodeError) as error:
            raise DamagedSweepFile(
                f"{csv_path} cannot be read as a sweep CSV ({error}); delete it or choose "
                "another --out"
            ) from None
        if header != columns:
            raise ArgumentError(
                f"{csv_path} has other columns than this sweep; use another --out or delete it"
            )
    # A new CSV gets its header with the first batch's rows (`_append(..., header=)`), so a
    # sweep that fails before its first row leaves no header-only file.
    return notes


def todo_indices(csv_path: Path, grid: list[dict], names: list[str]) -> list[int]:
    """Indices of the variants of `grid` that have no row in the CSV yet."""
    finished = set()
    if csv_path.exists() and csv_path.stat().st_size:
        finished = {_variant_key(row, names) for row in read_sweep_csv(csv_path)}
    return [i for i, values in enumerate(grid) if _variant_key(values, names) not in finished]


def _rows(grid, indices, results, columns) -> list[list[str]]:
    """CSV rows (cells as text) of the variants ``indices`` of ``grid`` from their BatchRows."""
    known = set(columns)
    rows = []
    for i, result in zip(indices, results, strict=True):
        row = dict(grid[i])
        if result.error is not None:
            row["error"] = result.error
        else:
            if not known.issuperset(result.summary):
                unknown = set(result.summary) - known
                raise RuntimeError(f"sweep columns lack the summary keys {unknown}")
            row.update(result.summary)
        get = row.get
        rows.append([_cell(get(c)) for c in columns])
    return rows


def _prepare_out(out: Path) -> None:
    check_output_dir(out, [], force=True)  # rows are appended and resumed by design
    out.mkdir(parents=True, exist_ok=True)


def _check_config(out: Path, config: dict) -> None:
    """Refuse to resume a sweep made with other settings; write the sidecar for a new one, with
    the versions that made it under `provenance` (not compared: a resumed sweep keeps the
    versions it was started with)."""
    path = out / CONFIG_NAME
    if path.exists():
        try:
            old = json.loads(path.read_text())
            old.pop("provenance", None)
        except (OSError, json.JSONDecodeError, AttributeError):
            old = None
        if old != config:
            raise ArgumentError(
                f"{out} holds a sweep with other settings ({path.name}: {old}); use another "
                "--out or delete that folder to start afresh"
            )
    else:
        record = {**config, "provenance": provenance()}
        path.write_text(json.dumps(record, indent=2) + "\n")
