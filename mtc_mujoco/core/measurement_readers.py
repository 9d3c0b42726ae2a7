"""Reading a measured trace (a force plate's vertical force, or any column with a unit) from
CSV, OpenSim .mot/.sto or C3D into a `Measurement`, in SI units.

* CSV: a header row (read by `measurement_headers.parse_header`, units in `measurement.UNITS`),
  then one row per sample; the time is the first time column, the value the one vertical force,
  else `column`. Every problem of the headers is refused in one message.
* OpenSim .mot/.sto: labels with a unit of `UNITS`, else OpenSim's external-load convention
  (``<name>_v[xyz]`` a force, ``<name>_p[xyz]`` a point, ``<name>_torque_[xyz]`` a moment);
  without `column` the one ``*_vy`` label (Y is up), its ``_px``/``_pz`` the centre of pressure.
* C3D (through ezc3d): force platform `platform` (1-based), its Fz and centre of pressure by the
  platform's type (undefined where |Fz| < COP_MIN_FORCE_N).

Then the sign rule (`measurement.check_vertical_sign`), the low-pass filter and the time shift
(`time_zero_s`, the file's time that is the model's t = 0). The formats: the docs' fit tutorial.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.input_files import check_input, csv_rows, read_input_text
from mtc_mujoco.core.measurement import (
    UNITS,
    Measurement,
    check_finite,
    check_vertical_sign,
    split_unit,
    to_si,
)
from mtc_mujoco.core.measurement_c3d import COP_MIN_FORCE_N, read_c3d
from mtc_mujoco.core.measurement_headers import is_time, parse_header

__all__ = ["COP_MIN_FORCE_N", "SUFFIXES", "read_measurement"]

SUFFIXES = {".csv": "csv", ".mot": "storage", ".sto": "storage", ".c3d": "c3d"}
# OpenSim's external-load column suffixes -> unit
STORAGE_CONVENTION = {"_vx": "N", "_vy": "N", "_vz": "N", "_px": "m", "_py": "m", "_pz": "m",
                      "_torque_x": "Nm", "_torque_y": "Nm", "_torque_z": "Nm"}


def read_measurement(
    path: str | os.PathLike,
    column: str | None = None,
    *,
    platform: int = 1,
    flip_sign: bool = False,
    lowpass_hz: float | None = None,
    order: int = 4,
    time_zero_s: float | None = None,
    weights_column: str | None = None,
) -> Measurement:
    """A trace from a CSV, .mot/.sto or C3D file (by its suffix), in SI units.

    column: the column to read (CSV, .mot/.sto; default: the only value column, or the one
    ``*_vy`` force of a .mot); platform: the C3D force platform, 1-based; flip_sign: multiply a
    force by -1 (a trace with a negative mean is refused without it); lowpass_hz: the zero-lag
    Butterworth cut-off [Hz] of `order` (None: unfiltered); time_zero_s: the file's time [s]
    that is the model's t = 0 (earlier samples dropped); weights_column: a column of per-sample
    weights (>= 0; CSV, .mot/.sto), kept in ``extra["weight"]``.

    Returns a Measurement; ArgumentError (one line) for a bad file or choice.
    """
    path = Path(path)
    kind = SUFFIXES.get(path.suffix.lower())
    if kind is None:
        raise ArgumentError(
            f"<data> {path}: unknown file type {path.suffix!r}; give a .csv, .mot, .sto or .c3d"
        )
    check_input(path, "<data>")  # a regular file within the limit, before any reader opens it
    if kind == "c3d":
        if column is not None or weights_column is not None:
            raise ArgumentError("a C3D's force is chosen with <platform>, not <column> or weights")
        m = read_c3d(path, platform)
    else:
        labels, table = (read_csv_table if kind == "csv" else read_storage_table)(path)
        m = measurement_from_table(path, labels, table, column, kind, weights_column)
    m = check_vertical_sign(m, flip_sign)
    if lowpass_hz is not None:
        m = m.lowpass(float(lowpass_hz), order)
    if time_zero_s is not None:
        m = m.shifted(float(time_zero_s))
    return m


def _numbers(path: Path, labels: list[str], rows: list[list[str]],
             lines: list[int]) -> np.ndarray:
    """The table's cells as floats; a row of another length or a cell that is not a number is
    refused naming its line and column (empty cells and NaN are refused later, as not finite)."""
    if not rows:
        raise ArgumentError(f"{path}: no rows after the header")
    try:  # the common case at once; the loop below only to name a bad cell
        table = np.array(rows, dtype=float)
        if table.shape == (len(rows), len(labels)):
            return table
    except ValueError:
        pass
    table = np.empty((len(rows), len(labels)))
    for i, row in enumerate(rows):
        if len(row) != len(labels):
            raise ArgumentError(
                f"{path}: line {lines[i]} has {len(row)} cells, the header {len(labels)}"
            )
        for j, cell in enumerate(row):
            try:
                table[i, j] = float(cell) if cell.strip() else np.nan
            except ValueError:
                raise ArgumentError(
                    f"{path}: line {lines[i]}, column {labels[j]!r}: {cell!r} is not a "
                    "number"
                ) from None
    return table


def read_csv_table(path: Path) -> tuple[list[str], np.ndarray]:
    """A CSV's header and its rows as numbers."""
    numbered = csv_rows(read_input_text(path, "<data>"), str(path))
    if not numbered:
        raise ArgumentError(f"{path} is empty; it needs a header row, e.g. time_s,vertical_force_N")
    rows = [row for _, row in numbered]
    labels = [label.strip() for label in rows[0]]
    return labels, _numbers(path, labels, rows[1:], [line for line, _ in numbered[1:]])


def read_storage_table(path: Path) -> tuple[list[str], np.ndarray]:
    """An OpenSim .mot/.sto's labels and rows: the header up to ``endheader``, then labels."""
    lines = read_input_text(path, "<data>").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise ArgumentError(f"{path}: no 'endheader' line; an OpenSim .mot/.sto has one")
    body = [(i + 1, line) for i, line in enumerate(lines[end + 1 :], start=end + 1)
            if line.strip()]
    if not body:
        raise ArgumentError(f"{path}: no column labels after 'endheader'")
    split = (lambda s: s.split("\t")) if "\t" in body[0][1] else (lambda s: s.split())
    labels = [label.strip() for label in split(body[0][1])]
    rows = [[cell for cell in split(line.strip())] for _, line in body[1:]]
    return labels, _numbers(path, labels, rows, [line for line, _ in body[1:]])


def _time_label(labels: list[str], kind: str) -> str | None:
    """The time column's header: a .mot/.sto's first label, a CSV's first time header."""
    if kind == "storage":
        return labels[0] if labels[0].lower() == "time" else None
    return next((label for label in labels if is_time(label)), None)


def _column_unit(label: str, kind: str) -> tuple[str, str]:
    """(quantity, unit) of a value column: its header (`measurement_headers.parse_header`),
    else (.mot/.sto) OpenSim's suffix convention."""
    try:
        return parse_header(label)
    except ArgumentError:
        if kind == "storage":
            for suffix, unit in STORAGE_CONVENTION.items():
                if label.endswith(suffix):
                    return label, unit
        raise


def _candidates(labels: list[str], column: str | None, kind: str, others: set[str],
                time_label: str | None) -> list[str]:
    """The value columns in question: ``column``, or every column but time and ``others``."""
    if column is not None:
        return [column] if column in labels else []
    if kind == "storage":
        vertical = [label for label in labels if label.endswith("_vy")]
        if len(vertical) == 1:
            return vertical
    return [label for label in labels if label != time_label and label not in others
            and not (kind == "csv" and is_time(label))]


def _check_headers(path: Path, labels: list[str], column: str | None, kind: str,
                   candidates: list[str], time_label: str | None) -> None:
    """Every problem of the headers in question, in one message: no time column, a missing
    --column, a value column without a unit or with an unknown one."""
    problems = []
    if time_label is None:
        problems.append(
            f"the first label is {labels[0]!r}, not time" if kind == "storage" else
            "no time column; name one time_s, time_ms, Time or Time (s), got "
            f"{', '.join(labels[:6])}")
    if column is not None and column not in labels:
        problems.append(f"no column {column!r}; it has {', '.join(labels)}")
    for label in candidates:
        try:
            _column_unit(label, kind)
        except ArgumentError as error:
            problems.append(str(error))
    if problems:
        raise ArgumentError(f"{path}: " + "; ".join(problems))


def _value_label(path: Path, candidates: list[str]) -> str:
    """The one value column; of several, the one vertical force (``Fz`` among ``Fx, Fy``)."""
    if len(candidates) == 1:
        return candidates[0]
    vertical = [c for c in candidates if parse_header(c)[0] == "vertical_force"]
    if len(vertical) == 1:
        return vertical[0]
    raise ArgumentError(
        f"{path} has {len(candidates)} value columns ({', '.join(candidates)}); choose one "
        "with <column>"
    )


def _cop_labels(labels: list[str], value_label: str, kind: str) -> list[str]:
    if kind == "storage":
        if value_label.endswith("_vy"):
            stem = value_label[:-3]
            found = [f"{stem}_px", f"{stem}_pz"]
            return found if all(c in labels for c in found) else []
        return []
    return [label for label in labels if label.startswith("cop_") and split_unit(label)]


def measurement_from_table(path: Path, labels: list[str], table: np.ndarray, column: str | None,
                           kind: str, weights_column: str | None = None) -> Measurement:
    """The Measurement of one column of a read table (CSV or .mot/.sto), in SI units; every
    problem of the headers read is refused in one message."""
    reserved = set(_cop_labels(labels, "", kind)) if kind == "csv" else set()
    if weights_column is not None:
        reserved.add(weights_column)
    time_label = _time_label(labels, kind)
    candidates = _candidates(labels, column, kind, reserved, time_label)
    _check_headers(path, labels, column, kind, candidates, time_label)
    assert time_label is not None
    j = labels.index(time_label)
    time = table[:, j] if kind == "storage" else to_si(
        time_label, parse_header(time_label)[1], table[:, j])[0]
    label = _value_label(path, candidates)
    cop_labels = [c for c in _cop_labels(labels, label, kind) if c != label]
    if len(cop_labels) not in (0, 2):
        raise ArgumentError(
            f"{path}: the centre of pressure is two columns cop_<axis>_<unit>, got "
            f"{', '.join(cop_labels)}"
        )
    quantity, unit = _column_unit(label, kind)
    values, si, line = to_si(label, unit, table[:, labels.index(label)])
    history = [f"read {label} ({unit}) from {path.name}"] + ([line] if line else [])
    cop, axes = None, ("x", "y")
    if cop_labels:
        cop = np.column_stack([_cop_metres(path, c, table[:, labels.index(c)], kind)
                               for c in cop_labels])
        first, second = (c.split("_")[1] if kind == "csv" else c[-1] for c in cop_labels)
        axes = (first, second)
        history.append(f"centre of pressure from {', '.join(cop_labels)}")
    extra = {}
    if weights_column is not None:
        extra["weight"] = _weights(path, labels, table, weights_column)
    check_finite(str(path), label, values)
    return Measurement(time, values, quantity, si, str(path), label, tuple(history), cop, axes,
                       extra)


def _cop_metres(path: Path, label: str, values: np.ndarray, kind: str) -> np.ndarray:
    _, unit = _column_unit(label, kind)
    if UNITS.get(unit, ("",))[0] != "length":
        raise ArgumentError(f"{path}: centre-of-pressure column {label!r} is not a length")
    if np.any(np.isinf(values)):
        raise ArgumentError(f"{path}: {label} holds an infinite value")
    return to_si(label, unit, values)[0]


def _weights(path: Path, labels: list[str], table: np.ndarray, name: str) -> np.ndarray:
    if name not in labels:
        raise ArgumentError(f"{path} has no weights column {name!r}; it has {', '.join(labels)}")
    weights = table[:, labels.index(name)]
    check_finite(str(path), name, weights)
    if np.any(weights < 0) or not np.any(weights > 0):
        raise ArgumentError(f"{path}: weights in {name!r} must be >= 0 and not all 0")
    return weights
