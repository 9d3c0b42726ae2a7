"""The sweep CSV's layout: its columns, its cells (floats written with ``repr`` so they read
back bit for bit) and reading an exported `sweep.csv` back for people and tests. The rows
themselves live in the sweep's database (`mtc_mujoco.studies.sweep.store`); used by
`mtc_mujoco.studies.sweep.run` (which re-exports the public names).
"""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.input_files import read_input_text
from mtc_mujoco.core.parameters import CHOICE_FIELDS
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.core.schema import STRING_KEYS, summary_keys

CSV_NAME = "sweep.csv"
CONFIG_NAME = "sweep.json"
ERROR_COLUMN = "error"  # empty, or the one line that refused or ended the variant's run
STRING_COLUMNS = frozenset({ERROR_COLUMN, *STRING_KEYS, *CHOICE_FIELDS})

Row = dict[str, Any]  # a sweep row read back: numbers as floats, empty cells as None


def columns_for(param_names: Sequence[str], engine: str, scenario: str) -> list[str]:
    """The sweep CSV's columns: the swept fields, error, then every summary key `simulate`
    reports for this engine and scenario (`schema.summary_keys`, in its order)."""
    return [*param_names, ERROR_COLUMN, *summary_keys(engine, scenario)]


# --------------------------------------------------------------------------------------------
# The CSV
# --------------------------------------------------------------------------------------------
def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return float.__repr__(value)  # round-trips exactly (a numpy float64 the same way)
    return str(value)


def parse_cell(column: str, text: str) -> float | str | None:
    """A cell's text as its value: None for an empty cell, text in a string column, else a
    float (a cell that is no number stays text)."""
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


def read_sweep_csv(path: str | os.PathLike) -> list[Row]:
    """Rows of a sweep CSV with numbers as floats and empty cells as None; a row with more or
    fewer cells than the header, or an unreadable file, raises DamagedSweepFile naming the
    line and the fix."""
    rows: list[Row] = []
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
        rows.append({k: parse_cell(k, v) for k, v in row.items()})


def csv_rows(grid: Sequence[dict[str, Any]], indices: Iterable[int],
             results: Sequence[BatchRow], columns: Sequence[str]) -> list[list[str]]:
    """CSV rows (cells as text) of the variants ``indices`` of ``grid`` from their BatchRows."""
    known = set(columns)
    rows = []
    text = float.__repr__  # `_cell`'s, written out in the loop below
    for i, result in zip(indices, results, strict=True):
        row = dict(grid[i])
        if result.error is not None:
            row[ERROR_COLUMN] = result.error
        else:
            summary = result.summary or {}
            if not known.issuperset(summary):
                unknown = set(summary) - known
                raise RunFailure(f"the sweep's columns lack the summary keys {sorted(unknown)}")
            row.update(summary)
        get = row.get
        rows.append(["" if (v := get(c)) is None else text(v) if isinstance(v, float) else str(v)
                     for c in columns])
    return rows


def prepare_out(out: Path) -> None:
    """Check the sweep folder and make it (rows are appended and resumed by design)."""
    check_output_dir(out, [], force=True)
    out.mkdir(parents=True, exist_ok=True)
