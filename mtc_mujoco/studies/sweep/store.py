"""A sweep's store: one SQLite database per sweep folder, the CSV exported from it.

`sweep.sqlite` holds the sweep's settings (what `sweep.json` shows, with the versions that
started it) and one row per variant under a unique key (the engine, the scenario, the run
settings and the swept values normalised: numbers as the ``repr`` of their float, choices as
their names). Each finished batch's rows go in with one transaction, so a killed sweep keeps
every batch it finished and no part of one; a resumed sweep reads which variants are done from
the database alone.

`sweep.csv` is a copy for people and pandas, exported from the database (a temporary file
renamed into place, never half-written) when a sweep opens, after batches (at most about once
a second while it runs) and when it ends. It is never read back: a CSV that differs from the
database (edited by hand, saved by a spreadsheet) is kept beside it under another name and
rewritten. A folder of the older layout (`sweep.csv` and `sweep.json`, no database) is
imported once, its rows checked cell by cell.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sqlite3
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import json_text, replacing
from mtc_mujoco.core.input_files import (
    check_input,
    read_input_bytes,
    read_input_json,
    read_input_text,
)
from mtc_mujoco.core.parameters import CHOICE_FIELDS
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.studies.sweep.keys import store_key
from mtc_mujoco.studies.sweep.table import (
    CONFIG_NAME,
    CSV_NAME,
    STRING_COLUMNS,
    DamagedSweepFile,
    Row,
    parse_cell,
)

STORE_NAME = "sweep.sqlite"
# A database of ten million rows stays below it; a larger file is no sweep of the package's.
MAX_STORE_BYTES = 16 * 2**30
EXPORT_INTERVAL_S = 1.0  # while a sweep runs, the CSV is rewritten at most this often


def _quote(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


def _aside(path: Path, tag: str) -> Path:
    """Rename `path` to an unused name with `tag` (sweep.csv -> sweep.TAG.csv); the new path."""
    for n in range(1, 10_000):
        suffix = "" if n == 1 else f"-{n}"
        target = path.with_name(f"{path.stem}.{tag}{suffix}{path.suffix}")
        if not target.exists():
            os.replace(path, target)
            return target
    raise RunFailure(f"no free name beside {path} to keep it under; move some files away")


def _first_other_line(found: bytes | None, export: bytes) -> int:
    """The first line number at which ``found`` is not ``export`` (1 for no readable file)."""
    if found is None:
        return 1
    ours = export.split(b"\n")
    for number, line in enumerate(found.split(b"\n"), start=1):
        if number > len(ours) or line != ours[number - 1]:
            return number
    return len(ours)


def _csv_text(columns: Sequence[str] | None, rows: Iterable[Sequence[str | None]]) -> bytes:
    """The CSV lines of ``rows`` (None cells empty), under a header of ``columns`` (None: no
    header; the lines of rows added to an export)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    if columns is not None:
        writer.writerow(columns)
    writer.writerows(["" if c is None else c for c in row] for row in rows)
    return buffer.getvalue().encode()


class SweepStore:
    """The open database of one sweep folder (`open_store`); `append` a batch, `close` at the
    end (the last export)."""

    def __init__(self, out: Path, connection: sqlite3.Connection, columns: list[str]) -> None:
        self.out, self.db, self.columns = out, connection, columns
        self.path = out / STORE_NAME
        self.csv_path = out / CSV_NAME
        self.notes: list[str] = []
        self._exported = -math.inf
        self._dirty = False
        # The export's text so far: the database's rows read once (at the first export), then
        # each appended batch's lines, so that an export does not read and format every row
        # again (the text is the same: the cells go in as the text they are written as).
        self._text: list[bytes] | None = None
        self._rows = 0

    def _query(self, sql: str, args: Sequence[Any] = ()) -> list[Any]:
        try:
            return self.db.execute(sql, args).fetchall()
        except sqlite3.DatabaseError as error:
            raise _damaged(self.path, error) from None

    def done_keys(self) -> set[str]:
        """The keys of the variants that have a row."""
        return {key for (key,) in self._query("SELECT variant FROM rows")}

    def cells(self) -> list[tuple[str | None, ...]]:
        """Every row's cells as text (None for an empty one), in the order written."""
        cols = ", ".join(_quote(c) for c in self.columns)
        return self._query(f"SELECT {cols} FROM rows ORDER BY rowid")

    def results(self) -> list[Row]:
        """Every row with numbers as floats and empty cells as None, in the order written."""
        return [
            {c: parse_cell(c, v or "") for c, v in zip(self.columns, row, strict=True)}
            for row in self.cells()
        ]

    def append(self, keys: list[str], rows: list[list[str]]) -> None:
        """One batch's rows in one transaction; the CSV follows at most once a second."""
        try:
            _insert(self.db, self.columns, keys, rows)
        except sqlite3.DatabaseError as error:
            raise _damaged(self.path, error) from None
        if self._text is not None:
            self._text.append(_csv_text(None, rows))
            self._rows += len(rows)
        self._dirty = True
        if time.monotonic() - self._exported >= EXPORT_INTERVAL_S:
            self.export()

    def export(self) -> None:
        """Rewrite sweep.csv from the database (temporary file, fsync, rename)."""
        if self._text is None:
            rows = self.cells()
            self._text, self._rows = [_csv_text(self.columns, rows)], len(rows)
        if not self._rows and not self.csv_path.exists():
            return  # no header-only CSV for a sweep that has no row yet
        data = b"".join(self._text)
        self._text = [data]
        with replacing(self.csv_path) as (tmp,):
            with open(tmp, "wb") as handle:
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
        self._exported, self._dirty = time.monotonic(), False

    def keep_edited_csv(self) -> None:
        """A sweep.csv that is not the database's export is kept aside, with a note naming its
        first line the database lacks; one that is an earlier export (the database's rows up
        to a batch: what a sweep killed before its export leaves) is rewritten, and said so."""
        if not (self.csv_path.exists() or self.csv_path.is_symlink()):
            return
        export = _csv_text(self.columns, self.cells())
        try:
            found = read_input_bytes(self.csv_path, "the sweep's export")
        except ArgumentError:
            found = None  # no readable file (a folder, a FIFO): kept aside as it is
        if found == export:
            return
        if found is not None and found.endswith(b"\n") and export.startswith(found):
            missing = export.count(b"\n") - found.count(b"\n")
            self.notes.append(
                f"{self.csv_path} lagged {self.path.name} by {missing} row(s) (its sweep "
                "stopped before exporting them); it is rewritten from the database"
            )
            return
        line = _first_other_line(found, export)
        kept = _aside(self.csv_path, "edited")
        self.notes.append(
            f"{self.csv_path} line {line} is not the export of {self.path.name} (edited?); "
            f"the file is kept as {kept.name} and rewritten from the database, which holds "
            "every row the sweep ran"
        )

    def close(self) -> None:
        """Export what the last batches added and close the database."""
        try:
            if self._dirty:
                self.export()
        finally:
            self.db.close()


def _insert(connection: sqlite3.Connection, columns: Sequence[str], keys: Sequence[str],
            rows: Sequence[Sequence[str]]) -> None:
    cols = ", ".join(["variant", *(_quote(c) for c in columns)])
    marks = ", ".join("?" * (len(columns) + 1))
    with connection:  # one transaction: all the rows or none
        connection.executemany(
            f"INSERT INTO rows ({cols}) VALUES ({marks})",
            [[key, *row] for key, row in zip(keys, rows, strict=True)],
        )


def _damaged(path: Path, error: Exception) -> DamagedSweepFile:
    return DamagedSweepFile(
        f"{path} cannot be read as a sweep database ({error}); rename it (e.g. to "
        f"{path.name}.damaged) to rebuild the sweep from {CSV_NAME} and {CONFIG_NAME}, or "
        "choose another <out>"
    )


def _connect(path: Path) -> sqlite3.Connection:
    if path.exists() or path.is_symlink():
        check_input(path, "the sweep's database", MAX_STORE_BYTES)
    connection = sqlite3.connect(path)
    connection.execute("PRAGMA synchronous = FULL")
    return connection


def _create(path: Path, record: Mapping[str, Any], columns: Sequence[str]) -> sqlite3.Connection:
    connection = _connect(path)
    cols = ", ".join(f"{_quote(c)} TEXT" for c in columns)
    with connection:
        connection.execute("CREATE TABLE settings (name TEXT PRIMARY KEY, value TEXT NOT NULL)")
        connection.execute(f"CREATE TABLE rows (variant TEXT PRIMARY KEY NOT NULL, {cols})")
        connection.executemany(
            "INSERT INTO settings VALUES (?, ?)",
            [("record", json.dumps(record)), ("columns", json.dumps(columns))],
        )
    return connection


def _stored(path: Path) -> tuple[sqlite3.Connection, dict[str, Any], list[str]]:
    try:
        connection = _connect(path)
    except sqlite3.DatabaseError as error:
        raise _damaged(path, error) from None
    try:
        found = dict(connection.execute("SELECT name, value FROM settings").fetchall())
        return connection, json.loads(found["record"]), json.loads(found["columns"])
    except (sqlite3.DatabaseError, KeyError, ValueError, TypeError) as error:
        connection.close()
        raise _damaged(path, error) from None


def _settings(record: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in record.items() if k not in ("provenance", "store")}


def _write_json(out: Path, record: Mapping[str, Any]) -> None:
    with replacing(out / CONFIG_NAME) as (tmp,):
        tmp.write_text(json_text(record))


def open_store(out: Path, config: Mapping[str, Any], columns: list[str],
               names: Sequence[str]) -> SweepStore:
    """The folder's store for the sweep `config`: opened (a database of other settings or
    columns is refused), or made, importing a folder of the older layout once."""
    path = out / STORE_NAME
    if path.exists():
        connection, record, stored_columns = _stored(path)
        if _settings(record) != config or stored_columns != columns:
            connection.close()
            what = "settings" if _settings(record) != config else "columns"
            raise ArgumentError(
                f"{out} holds a sweep with other {what} ({path.name}: {_settings(record)}); "
                "use another <out> or delete that folder to start afresh"
            )
        store = SweepStore(out, connection, columns)
        store.keep_edited_csv()
    else:
        record = {**config, "provenance": provenance(), "store": STORE_NAME}
        imported, notes = _read_old(out, config, columns, names)
        fresh = path.with_name(f".{STORE_NAME}.new")
        fresh.unlink(missing_ok=True)
        connection = _create(fresh, record, columns)
        try:
            _insert(connection, columns, [key for key, _ in imported], [r for _, r in imported])
        finally:
            connection.close()
        os.replace(fresh, path)  # the database appears whole, with its imported rows
        store = SweepStore(out, _connect(path), columns)
        store.notes += notes
    try:
        shown = read_input_json(out / CONFIG_NAME, "the sweep's settings")
    except ArgumentError:  # missing or unreadable: written again from the database
        shown = None
    if shown != record:
        _write_json(out, record)  # the human-readable copy of the database's settings
    store.export()
    return store


def _read_old(out: Path, config: Mapping[str, Any], columns: list[str],
              names: Sequence[str]) -> tuple[list[tuple[str, list[str]]], list[str]]:
    """The rows of an older folder's sweep.csv that can be results of this sweep, as (key,
    cells); and the notes on what was left out (the CSV is then kept aside)."""
    csv_path = out / CSV_NAME
    if not csv_path.exists() or not csv_path.stat().st_size:
        return [], []
    refusal = _unimportable(out, csv_path, config)
    if refusal is not None:
        return [], [refusal]
    try:
        header, rows, bad, repeats = _old_rows(csv_path, config, columns, names)
    except (csv.Error, ArgumentError) as error:
        kept = _aside(csv_path, "unimported")
        return [], [f"{csv_path} could not be read ({error}); it is kept as {kept.name}"]
    if header != columns:
        kept = _aside(csv_path, "unimported")
        return [], [
            f"{csv_path}'s rows were not imported: its columns are not this sweep's (the file "
            f"is kept as {kept.name})"
        ]
    notes = []
    if bad or repeats:
        kept = _aside(csv_path, "unimported")
        lines = ", ".join(map(str, bad[:5])) + (" ..." if len(bad) > 5 else "")
        what = [f"line {lines} could not be read"] if bad else []
        what += [f"{repeats} repeated rows were left out"] if repeats else []
        notes.append(
            f"{csv_path}: {'; '.join(what)} (those variants run again; the file is kept as "
            f"{kept.name})"
        )
    return rows, notes


def _unimportable(out: Path, csv_path: Path, config: Mapping[str, Any]) -> str | None:
    """Why an older folder's rows cannot be this sweep's (the CSV is then kept aside), or None;
    an older sweep of other settings is refused (ArgumentError)."""
    try:
        old = read_input_json(out / CONFIG_NAME, "the sweep's settings")
        old_settings = _settings(old)  # type: ignore[arg-type]
    except (ArgumentError, AttributeError, TypeError):
        old = None
    if not isinstance(old, dict):
        kept = _aside(csv_path, "unimported")
        return (
            f"{csv_path}'s rows were not imported: {CONFIG_NAME} is missing or unreadable, so "
            f"the settings that made them are unknown (the file is kept as {kept.name})"
        )
    if old_settings != config:
        raise ArgumentError(
            f"{out} holds a sweep with other settings ({CONFIG_NAME}: {old_settings}); use "
            "another <out> or delete that folder to start afresh"
        )
    swept = set(config.get("parameters") or ())
    fixed = set(config.get("base") or {})
    if "store" not in old and "body_mass_kg" in swept and "body_weight_N" not in swept | fixed:
        kept = _aside(csv_path, "unimported")
        return (
            f"{csv_path}'s rows were not imported: they sweep body_mass_kg from before the "
            f"weight followed the mass, so they run again (the file is kept as {kept.name})"
        )
    return None


def _old_rows(csv_path: Path, config: Mapping[str, Any], columns: list[str],
              names: Sequence[str]) -> tuple[list[str] | None, list[tuple[str, list[str]]],
                                             list[int], int]:
    """(header, rows as (key, cells), line numbers that could not be read, repeated rows) of an
    older sweep.csv; rows are read only under this sweep's header."""
    rows: list[tuple[str, list[str]]] = []
    bad: list[int] = []
    repeats = 0
    reader = csv.reader(read_input_text(csv_path, "the sweep's table").splitlines())
    header = next(reader, None)
    if header == columns:
        seen: set[str] = set()
        while True:
            try:
                cells = next(reader)
            except StopIteration:
                break
            except csv.Error:  # a cell the csv module cannot hold: that line, and on
                bad.append(reader.line_num)
                continue
            line = reader.line_num
            if not _whole(cells, columns, names):
                bad.append(line)
                continue
            key = store_key(config, dict(zip(columns, cells, strict=True)), names)
            if key in seen:
                repeats += 1
                continue
            seen.add(key)
            rows.append((key, cells))
    return header, rows, bad, repeats


def _whole(cells: list[str], columns: list[str], names: Sequence[str]) -> bool:
    """Whether a CSV row has the header's cells, its swept values and numbers all readable."""
    if len(cells) != len(columns):
        return False
    for column, text in zip(columns, cells, strict=True):
        if column in STRING_COLUMNS:
            if column in names and column in CHOICE_FIELDS and text not in CHOICE_FIELDS[column]:
                return False
            continue
        if text == "" and column not in names:
            continue
        try:
            value = float(text)
        except ValueError:
            return False
        if column in names and not math.isfinite(value):
            return False
    return True


def read_results(out: str | os.PathLike) -> list[Row]:
    """The rows of the sweep in folder `out`, read from its database (numbers as floats,
    empty cells as None), in the order they were written."""
    path = Path(out) / STORE_NAME
    if not path.exists():
        raise DamagedSweepFile(f"{out} holds no {STORE_NAME}; run the sweep into it first")
    connection, _, columns = _stored(path)
    try:
        return SweepStore(Path(out), connection, columns).results()
    finally:
        connection.close()
