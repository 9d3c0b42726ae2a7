"""Input files: the one reader through which every command reads every file it is given.

A drive table, a measured trace (CSV, .mot/.sto, C3D), a run folder's summary.json,
timeseries.csv and drive.csv, a fit's fit.json, a sweep's files: each is opened here, and
refused in one line unless it is a regular file of at most `MAX_INPUT_BYTES` (or the smaller
limit its reader states). A FIFO, a device (``/dev/zero``), a socket or a folder is refused when
opened, before a byte is read (the open does not wait for a FIFO's writer), and an oversized
file before it is read, so nothing a user names can hang a command or fill its memory. Text is
UTF-8 (a byte-order mark is dropped); a file that is not is refused naming the first bad byte.
"""

from __future__ import annotations

import csv
import json
import os
import stat
from pathlib import Path

from mtc_mujoco.core.errors import ArgumentError

# 256 MiB: a recording of 64 channels at 10 kHz for an hour as text is about 250 MiB, and the
# package's own files (a sweep's CSV of a million rows) stay below it.
MAX_INPUT_BYTES = 256 * 2**20
# JSON records the package writes (summary.json, fit.json, a sweep's settings) are kilobytes;
# nesting deeper than this is no record of the package's (and would exhaust Python's stack).
MAX_JSON_DEPTH = 64

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def size_text(size: float) -> str:
    """A byte count as it reads best: 312 bytes, 41.2 KiB, 300 MiB, 2.1 GiB."""
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if size >= scale:
            return f"{size / scale:.3g} {unit}"
    return f"{size:.0f} bytes"


def _open_checked(path: Path, what: str, limit: int) -> int:
    """A descriptor of ``path`` once it is known to be a regular file within ``limit`` bytes."""
    try:  # O_NONBLOCK: opening a FIFO returns at once instead of waiting for a writer
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ArgumentError(f"{what} {path} does not exist") from None
    except OSError as error:
        raise ArgumentError(
            f"{what} {path} cannot be opened ({error.strerror}); give a readable file"
        ) from None
    try:
        status = os.fstat(fd)
        for test, kind in _KINDS:
            if test(status.st_mode):
                raise ArgumentError(f"{what} {path} is {kind}, not a regular file; give a file")
        if status.st_size > limit:
            raise ArgumentError(
                f"{what} {path} is {size_text(status.st_size)}, more than the "
                f"{size_text(limit)} an input file may be here; give a smaller file"
            )
    except BaseException:
        os.close(fd)
        raise
    return fd


def check_input(path: str | os.PathLike, what: str, limit: int = MAX_INPUT_BYTES) -> Path:
    """Refuse ``path`` unless it is a regular file of at most ``limit`` bytes (for readers
    that open it by name themselves: ezc3d, sqlite3); returns it as a Path."""
    path = Path(path)
    os.close(_open_checked(path, what, limit))
    return path


def read_input_file(path: str | os.PathLike, what: str,
                    limit: int = MAX_INPUT_BYTES) -> tuple[bytes, os.stat_result]:
    """The bytes of the input file ``path`` and the status of the file they were read from
    (``what`` names it in a refusal: "<drive>")."""
    path = Path(path)
    fd = _open_checked(path, what, limit)
    try:
        status = os.fstat(fd)
        with os.fdopen(fd, "rb", closefd=False) as handle:
            data = handle.read(limit + 1)  # a file that grew since its size was read
    except OSError as error:
        raise ArgumentError(f"{what} {path} cannot be read ({error.strerror})") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise ArgumentError(
            f"{what} {path} holds more than the {size_text(limit)} an input file may be here; "
            "give a smaller file"
        )
    return data, status


def read_input_bytes(path: str | os.PathLike, what: str, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of the input file ``path`` (``what`` names it in a refusal: "<drive>")."""
    return read_input_file(path, what, limit)[0]


def decode_text(data: bytes, path: str | os.PathLike, what: str) -> str:
    """UTF-8 text of ``data`` (a byte-order mark dropped); refused naming the first byte that
    is not UTF-8, and the fix."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise ArgumentError(
            f"{what} {path} is not UTF-8 text (byte 0x{data[error.start]:02x} on line {line}); "
            "save it as UTF-8"
        ) from None


def read_input_text(path: str | os.PathLike, what: str, limit: int = MAX_INPUT_BYTES) -> str:
    """The UTF-8 text of the input file ``path``."""
    return decode_text(read_input_bytes(path, what, limit), path, what)


def parse_json(text: str, path: str | os.PathLike, what: str) -> object:
    """The JSON value of ``text``; refused in one line if it is not JSON or nests deeper than
    MAX_JSON_DEPTH (no record of the package's does)."""
    depth = deepest = 0
    in_string = escaped = False
    for char in text:  # the nesting, counted before the parser recurses into it
        if in_string:
            escaped = not escaped and char == "\\"
            in_string = escaped or char != '"'
        elif char == '"':
            in_string = True
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    if deepest > MAX_JSON_DEPTH:
        raise ArgumentError(
            f"{what} {path} nests {deepest} levels deep, more than any record of the package's "
            f"({MAX_JSON_DEPTH}); give a file the package wrote"
        )
    try:
        return json.loads(text)
    except ValueError as error:
        raise ArgumentError(f"{what} {path} is not JSON ({error})") from None


def read_input_json(path: str | os.PathLike, what: str, limit: int = MAX_INPUT_BYTES) -> object:
    """The JSON value of the input file ``path``."""
    return parse_json(read_input_text(path, what, limit), path, what)


def csv_rows(text: str, name: str) -> list[tuple[int, list[str]]]:
    """(line number, cells) of each non-empty row of a CSV text; a row that Python's csv module
    refuses (a cell over its field limit, a NUL byte) is refused naming its line."""
    reader = csv.reader(text.splitlines())
    rows: list[tuple[int, list[str]]] = []
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return rows
        except csv.Error as error:
            raise ArgumentError(
                f"{name}: line {reader.line_num} cannot be read as CSV ({error}); each cell "
                "holds one number"
            ) from None
        if row and any(cell.strip() for cell in row):
            rows.append((reader.line_num, row))
