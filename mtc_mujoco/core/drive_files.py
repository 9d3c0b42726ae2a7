"""Drive tables in: CSV, OpenSim .sto / .mot, pandas and arrays, read into a `TableDrive`.

Column names carry their quantity and unit, ``<quantity>_<unit>`` (`COLUMN_UNITS`): the time
``time_s`` or ``time_ms``; the kinds ``muscle_force_N`` or ``muscle_force_kN``, ``activation_1``
and ``excitation_1``. The value column's name gives the table's kind; a column named otherwise
(an OpenSim column such as ``soleus_r``) needs the kind given (``drive_kind``); a known quantity
with an unknown unit is refused. A CSV has a header row (``drive_column`` picks one of several
value columns); an OpenSim .sto / .mot its header up to ``endheader`` and ``time`` in seconds; in
the API also a pandas DataFrame or Series, a mapping of column names to arrays, or a path. The
formats: the docs' drive tutorial.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.drive import DRIVE_FILE, EQUATION_ONE, Drive, TableDrive
from mtc_mujoco.core.drive_kinds import KINDS
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.input_files import csv_rows, decode_text, read_input_text

# quantity -> {unit in the column name: factor to the kind's SI unit}
COLUMN_UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "muscle_force": {"N": 1.0, "kN": 1e3},
    "activation": {"1": 1.0},
    "excitation": {"1": 1.0},
}
SUFFIXES = {".csv": "csv", ".sto": "sto", ".mot": "sto"}


def column_meaning(name: str) -> tuple[str, float] | None:
    """(quantity's SI column name, factor) of a column named ``<quantity>_<unit>``; None when
    the name is not of a known quantity. A known quantity in an unknown unit is refused."""
    quantity, sep, unit = name.strip().rpartition("_")
    units = COLUMN_UNITS.get(quantity) if sep else None
    if units is None:
        return None
    if unit not in units:
        raise ArgumentError(
            f"column {name!r}: unknown unit {unit!r} for {quantity}; write it in "
            f"{' or '.join(units)} ({', '.join(f'{quantity}_{u}' for u in units)})"
        )
    si = next(iter(units))  # the first unit listed is the SI one, factor 1
    return f"{quantity}_{si}", units[unit]


def _value_kind(name: str, kind: str | None, source: str) -> tuple[str, float]:
    """The kind of a value column and its factor to SI, from its name or the given kind."""
    if kind is not None and kind not in KINDS:
        raise ArgumentError(f"unknown <drive_kind> {kind!r}; the kinds are {', '.join(KINDS)}")
    meaning = column_meaning(name)
    if meaning is None:
        if kind is None:
            raise ArgumentError(
                f"{source}: column {name!r} is not a drive kind ({', '.join(KINDS)}, with its "
                "unit in the name); rename it or give <drive_kind>"
            )
        return kind, 1.0
    named, factor = meaning
    if named not in KINDS:
        raise ArgumentError(f"{source}: column {name!r} is a {named}, not a drive value column")
    if kind is not None and kind != named:
        raise ArgumentError(f"{source}: column {name!r} holds {named}, not <drive_kind> {kind}")
    return named, factor


def read_drive(source: object, drive_column: str | None = None,
               drive_kind: str | None = None) -> Drive:
    """The drive ``source`` describes (see the module's docstring): None is Eq. 1; a `Drive`
    is kept; a path is read as CSV (.csv) or OpenSim storage (.sto, .mot); a pandas DataFrame
    or Series, or a mapping of column names to arrays, is read as the CSV's columns.
    ``drive_column`` chooses the value column where there are several; ``drive_kind`` names
    the kind of a column whose name does not. Raises ArgumentError in one line naming the
    problem (a missing time column, time not increasing, NaN or inf, an unknown unit or kind,
    a wrong number of columns, a missing file)."""
    if source is None:
        if drive_column is not None or drive_kind is not None:
            raise ArgumentError("<drive_column> and <drive_kind> choose within a <drive>; give one")
        return EQUATION_ONE
    if isinstance(source, Drive):
        if drive_column is not None or drive_kind is not None:
            raise ArgumentError("<drive> is already a drive; drop <drive_column> and <drive_kind>")
        return source
    if isinstance(source, str | os.PathLike):
        return read_drive_file(source, drive_column, drive_kind)
    kind = type(source).__name__
    if kind == "Series":
        return _from_series(source, drive_kind)
    if kind == "DataFrame":
        frame: Any = source
        if frame.index.name is not None and column_meaning(str(frame.index.name)):
            frame = frame.reset_index()
        columns = {str(c): frame[c].to_numpy() for c in frame.columns}
        return from_columns(columns, "DataFrame", drive_column, drive_kind)
    if isinstance(source, Mapping):
        return from_columns(dict(source), "arrays", drive_column, drive_kind)
    raise ArgumentError(
        f"<drive> must be a file, a pandas DataFrame or Series, a mapping of columns "
        f"(time_s and one of {', '.join(KINDS)}) or a TableDrive, got {kind}"
    )


def _from_series(series: Any, drive_kind: str | None) -> TableDrive:
    name = str(series.name) if series.name is not None else ""
    kind, factor = _value_kind(name, drive_kind, "Series")
    index = str(series.index.name) if series.index.name is not None else "time_s"
    meaning = column_meaning(index)
    if meaning is None or meaning[0] != "time_s":
        raise ArgumentError(f"Series: its index {index!r} is not a time (name it time_s)")
    time = np.asarray(series.index, dtype=float) * meaning[1]
    return TableDrive(time, np.asarray(series.to_numpy(), dtype=float) * factor, kind,
                      "Series", name or None)


def from_columns(columns: Mapping[str, object], source: str, drive_column: str | None = None,
                 drive_kind: str | None = None) -> TableDrive:
    """A table from named columns: one time column and one value column (``drive_column``
    chooses it among several)."""
    factors = {name: meaning[1] for name in columns
               if (meaning := column_meaning(name)) is not None and meaning[0] == "time_s"}
    times = list(factors)
    if not times:
        raise ArgumentError(
            f"{source} has no time column (time_s or time_ms) among {', '.join(columns) or 'none'}"
        )
    if len(times) > 1:
        raise ArgumentError(f"{source} has two time columns ({', '.join(times)}); keep one")
    values = [name for name in columns if name != times[0]]
    if drive_column is not None:
        if drive_column not in values:
            raise ArgumentError(
                f"{source} has no column {drive_column!r} (<drive_column>); its value columns "
                f"are {', '.join(values) or 'none'}"
            )
        values = [drive_column]
    if len(values) != 1:
        raise ArgumentError(
            f"{source} holds {len(values)} value columns ({', '.join(values) or 'none'}) besides "
            "the time; a drive table has one (e.g. time_s,muscle_force_N), or choose it with "
            "<drive_column>"
        )
    kind, factor = _value_kind(values[0], drive_kind, source)
    time = _numbers(columns[times[0]], source, times[0]) * factors[times[0]]
    value = _numbers(columns[values[0]], source, values[0]) * factor
    return TableDrive(time, value, kind, source, values[0])


def _numbers(column: object, source: str, name: str) -> np.ndarray:
    try:
        return np.asarray(column, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentError(
            f"{source}: column {name!r} holds values that are not numbers") from None


def read_drive_file(path: str | os.PathLike, drive_column: str | None = None,
                    drive_kind: str | None = None) -> TableDrive:
    """A drive table from a .csv, .sto or .mot file (see the module's docstring); its source is
    the file's name."""
    path = Path(path)
    form = SUFFIXES.get(path.suffix.lower())
    if form is None:
        raise ArgumentError(
            f"<drive> {path.name}: unknown file type {path.suffix!r}; give a .csv, .sto or .mot"
        )
    return _table_of_text(read_input_text(path, "<drive>"), path, form, drive_column, drive_kind)


def _table_of_text(text: str, path: Path, form: str, drive_column: str | None,
                   drive_kind: str | None) -> TableDrive:
    if form == "csv":
        return _csv_table(text, path.name, drive_column, drive_kind)
    return _storage_table(text, path.name, drive_column, drive_kind)


def _csv_table(text: str, name: str, drive_column: str | None,
               drive_kind: str | None) -> TableDrive:
    """A drive table from a CSV: the time column and the one value column, or ``drive_column``
    among several (only the columns read need hold numbers)."""
    rows = csv_rows(text, name)
    if not rows:
        raise ArgumentError(f"{name} is empty; write a header time_s,<kind> and the samples")
    header = [cell.strip() for cell in rows[0][1]]
    if len(header) < 2:
        raise ArgumentError(
            f"{name} has {len(header)} column ({', '.join(header)}); a drive CSV has the time "
            "and a value column (e.g. time_s,muscle_force_N)"
        )
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise ArgumentError(f"{name}: line {line} has {len(row)} cells, not {len(header)}")
    lines = [line for line, _ in rows[1:]]
    columns: dict[str, object] = {}
    for j, label in enumerate(header):
        read = (drive_column is None or label == drive_column
                or (column_meaning(label) or ("",))[0] == "time_s")
        columns[label] = _cells(name, [row[j] for _, row in rows[1:]], lines) if read else None
    return from_columns(columns, name, drive_column, drive_kind)


def _cells(name: str, texts: list[str], lines: list[int]) -> np.ndarray:
    out = np.empty(len(texts))
    for i, text in enumerate(texts):
        try:
            out[i] = float(text)
        except ValueError:
            raise ArgumentError(
                f"{name}: line {lines[i]} holds {text.strip()!r}, not a number"
            ) from None
    return out


def _storage_table(text: str, name: str, drive_column: str | None,
                   drive_kind: str | None) -> TableDrive:
    lines = text.splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None or end + 1 >= len(lines):
        raise ArgumentError(
            f"{name} is not an OpenSim storage file: no 'endheader' line followed by the labels"
        )
    labels_line = lines[end + 1]
    labels = [x.strip() for x in (labels_line.split("\t") if "\t" in labels_line
                                  else labels_line.split())]
    if not labels or labels[0].lower() != "time":
        raise ArgumentError(
            f"{name} has no time column: its first label is {labels[0] if labels else 'none'!r}, "
            "not 'time' (seconds)"
        )
    numbered = [(i, line.split()) for i, line in enumerate(lines[end + 2:], start=end + 3)
                if line.strip()]
    rows = [row for _, row in numbered]
    at = [i for i, _ in numbered]
    for i, row in numbered:
        if len(row) != len(labels):
            raise ArgumentError(
                f"{name}: line {i} has {len(row)} values for {len(labels)} labels"
            )
    columns: dict[str, object] = {"time_s": _cells(name, [row[0] for row in rows], at)}
    for j, label in enumerate(labels[1:], start=1):
        if label in columns or column_meaning(label) == ("time_s", 1.0):
            raise ArgumentError(f"{name}: column {label!r} is given twice or is a second time")
        if drive_column is None or label == drive_column:
            columns[label] = _cells(name, [row[j] for row in rows], at)
    if drive_column is not None and drive_column not in columns:
        raise ArgumentError(
            f"{name} has no column {drive_column!r} (<drive_column>); its columns are "
            f"{', '.join(labels[1:]) or 'none'}"
        )
    return from_columns(columns, name, drive_column, drive_kind)


def drive_csv_text(table: TableDrive) -> str:
    """The table as a drive CSV (time_s and its kind; every float as its repr, so it reads
    back to the same samples and the same sha256)."""
    lines = [f"time_s,{table.kind}"]
    lines += [f"{float(t)!r},{float(v)!r}" for t, v in zip(table.time_s, table.values,
                                                            strict=True)]
    return "\n".join(lines) + "\n"


def read_run_drive(folder: Path, entry: object, data: bytes) -> TableDrive:
    """The table of a run folder (drive.csv, its bytes ``data``) that summary.json's plan
    names, checked against its recorded sha256 (its source and column as recorded)."""
    path = folder / DRIVE_FILE
    if not isinstance(entry, dict) or entry.get("file", DRIVE_FILE) != DRIVE_FILE:
        raise ArgumentError(
            f"{folder / 'summary.json'}'s plan names its drive table other than as "
            f"{DRIVE_FILE}; write the run again"
        )
    table = _table_of_text(decode_text(data, path, "the run file"), path, "csv", None, None)
    if table.kind != entry.get("kind") or table.sha256 != entry.get("sha256"):
        raise ArgumentError(
            f"{path} is not the drive table summary.json records (kind {entry.get('kind')}, "
            f"sha256 {str(entry.get('sha256'))[:12]}...); restore it or rerun"
        )
    return TableDrive(table.time_s, table.values, table.kind, entry.get("source") or path.name,
                      entry.get("column"))


__all__ = ["COLUMN_UNITS", "drive_csv_text", "from_columns", "read_drive", "read_drive_file",
           "read_run_drive"]
