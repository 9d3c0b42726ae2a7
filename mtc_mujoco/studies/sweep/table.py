"""The sweep CSV's layout: its columns, its cells (floats written with ``repr`` so they read
back bit for bit) and reading an exported `sweep.csv` back for people and tests. The rows
themselves live in the sweep's database (`mtc_mujoco.studies.sweep.store`); used by
`mtc_mujoco.studies.sweep.run` (which re-exports the public names).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.geometry import FREE_SUMMARY_KEYS
from mtc_mujoco.core.input_files import read_input_text
from mtc_mujoco.core.parameters import CHOICE_FIELDS
from mtc_mujoco.core.schema import SUMMARY_KEYS

CSV_NAME = "sweep.csv"
CONFIG_NAME = "sweep.json"
# Summary keys, in the order `simulate(...)` builds them (tests/studies/sweep/test_sweep.py holds
# them to it).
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
        text = read_input_text(path, "the sweep table")
    except ArgumentError as error:
        raise DamagedSweepFile(error.template) from None
    reader = csv.DictReader(text.splitlines())
    fix = "the sweep's sweep.sqlite holds its rows (a rerun of the sweep exports them again)"
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return rows
        except csv.Error as error:
            raise DamagedSweepFile(
                f"{path} line {reader.reader.line_num} cannot be read as CSV ({error}); {fix}"
            ) from None
        if None in row or None in row.values():  # too many or too few cells
            cells = sum(v is not None for k, v in row.items() if k is not None)
            cells += len(row.get(None) or ())
            raise DamagedSweepFile(
                f"{path} line {reader.line_num} has {cells} cells where the header has "
                f"{len(reader.fieldnames or ())}; {fix}"
            )
        rows.append({k: _parse_cell(k, v) for k, v in row.items()})


def _variant_key(values: dict, names: list[str]) -> tuple:
    return tuple(values[n] if n in CHOICE_FIELDS else float(values[n]) for n in names)


def _rows(grid, indices, results, columns) -> list[list[str]]:
    """CSV rows (cells as text) of the variants ``indices`` of ``grid`` from their BatchRows."""
    known = set(columns)
    rows = []
    text = float.__repr__  # `_cell`'s, written out in the loop below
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
        rows.append(["" if (v := get(c)) is None else text(v) if isinstance(v, float) else str(v)
                     for c in columns])
    return rows


def _prepare_out(out: Path) -> None:
    check_output_dir(out, [], force=True)  # rows are appended and resumed by design
    out.mkdir(parents=True, exist_ok=True)
