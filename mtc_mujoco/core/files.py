"""Files: output folders checked before any work, and atomic writes of single files.

A command's outputs are one set (`transactions.OutputSet`, which runs these checks when the set
is declared); within it, and for a file written on its own, `replacing` writes through a
temporary name beside the target and a rename, so no file is ever seen half-written.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from mtc_mujoco.core.input_files import size_text
from mtc_mujoco.core.validation import ArgumentError


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


@contextlib.contextmanager
def replacing(*targets: str | os.PathLike) -> Iterator[list[Path]]:
    """Yield one temporary path beside each target (same suffix); when the block ends without
    an exception rename them all into place, else remove them. Returns nothing; the targets are
    either all new or all untouched (up to the renames themselves, which are atomic one by one).
    """
    paths = [Path(t) for t in targets]
    temporaries: list[Path] = []
    try:
        mode = 0o666 & ~_umask()
        for target in paths:
            fd, tmp = tempfile.mkstemp(
                prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent
            )
            os.close(fd)
            os.chmod(tmp, mode)  # mkstemp makes 0600; results are ordinary files
            temporaries.append(Path(tmp))
        yield list(temporaries)
        for temporary, target in zip(temporaries, paths, strict=True):
            os.replace(temporary, target)
    finally:
        for temporary in temporaries:
            temporary.unlink(missing_ok=True)


def write_files(out: str | os.PathLike, texts: dict[str, str]) -> None:
    """Write each text to `out/name` (UTF-8), all renamed into place together (`out` is made
    if it is missing)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(texts)
    with replacing(*(out / name for name in names)) as temporaries:
        for tmp, name in zip(temporaries, names, strict=True):
            tmp.write_text(texts[name], encoding="utf-8")


def atomic_write(path: str | os.PathLike, text: str) -> None:
    """Write one text file through a temporary name and a rename."""
    path = Path(path)
    write_files(path.parent, {path.name: text})


def check_output_dir(out: str | os.PathLike, names: list[str], force: bool = False,
                     size_bytes: float = 0.0) -> Path:
    """Check that every file in `names` (paths relative to `out`) can be written; create nothing.

    Raises ArgumentError (a usage error) naming the problem and the fix: `out` is a file or a
    broken symbolic link, a result file's place is taken by a folder (or a folder's by a file),
    a file already exists (without force), a name is too long for the file system, nothing
    can be created there, or its file system has less room than twice ``size_bytes`` (the
    files' estimated size: the new set and its staging copy while the earlier set remains).
    """
    out = Path(out)
    _check_name_lengths(out, names)  # first: a stat of a too-long name fails itself
    check_not_system(out)
    if out.is_symlink() and not out.exists():
        raise ArgumentError(
            f"<out> {out} is a broken or looping symbolic link; remove it or name another folder"
        )
    if out.exists() and not out.is_dir():
        raise ArgumentError(f"<out> {out} is a file; name a folder")
    ancestor = out
    while not ancestor.exists() and not ancestor.is_symlink():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ArgumentError(f"<out> {out} lies under the file {ancestor}; choose another folder")
    existing = []
    for name in names:
        target = out / name
        for folder in reversed(Path(name).parents[:-1]):  # folders between out and the file
            if (out / folder).exists() and not (out / folder).is_dir():
                raise ArgumentError(
                    f"{out / folder} is a file where a folder of results goes; remove it or "
                    "choose another <out>"
                )
        if target.is_dir():
            raise ArgumentError(
                f"{target} is a folder where a result file goes; remove it or choose another <out>"
            )
        if target.exists() or target.is_symlink():
            existing.append(target)
    if existing and not force:
        raise ArgumentError(
            f"{existing[0]} already exists; pass <force> to overwrite it or choose another <out>"
        )
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as error:
        raise ArgumentError(
            f"<out> {out} cannot be written ({error.strerror}); choose a writable folder"
        ) from None
    free = shutil.disk_usage(ancestor).free
    if free < 2 * size_bytes:
        raise ArgumentError(
            f"<out> {out} has {size_text(free)} free, less than the {size_text(2 * size_bytes)} "
            "the command writes there (its files, staged beside the earlier ones); free some "
            "space or choose another <out>"
        )
    return out


# Folders no command writes into, even as root: the file system's root, /run and /usr
# themselves, anything in the system's own trees (its configuration, programs, libraries and
# the kernel's virtual file systems), and the package's own folder (its source) with anything
# in it.
SYSTEM_FOLDERS = ("/", "/run", "/usr")
SYSTEM_TREES = ("/bin", "/boot", "/dev", "/etc", "/lib", "/lib32", "/lib64", "/proc", "/sbin",
                "/sys")
PACKAGE_DIR = Path(__file__).resolve().parents[1]


def check_not_system(out: Path) -> None:
    """Refuse an output folder that resolves (links followed) to a system folder, into a
    system tree, or into the package's own folder (ArgumentError, one line)."""
    real = Path(os.path.realpath(out))
    text = real.as_posix()
    inside = [v for v in SYSTEM_TREES if text == v or text.startswith(v + "/")]
    if text in SYSTEM_FOLDERS or inside:
        where = f" (it resolves to {real})" if real != out.absolute() else ""
        raise ArgumentError(
            f"<out> {out} is a system folder{where}; the package writes only into folders of "
            "your own: choose another <out>"
        )
    if real == PACKAGE_DIR or PACKAGE_DIR in real.parents:
        raise ArgumentError(
            f"<out> {out} lies in the package's own folder {PACKAGE_DIR}; choose another <out>"
        )


def _check_name_lengths(out: Path, names: list[str]) -> None:
    """Every path component within the file system's limit, the temporary names included (a
    temporary name is the target's with a dot, eight random characters and a dot added)."""
    try:
        limit = os.pathconf(".", "PC_NAME_MAX")  # 255 bytes on Linux's file systems
    except (OSError, ValueError):
        limit = 255
    parts = list(out.parts) + [part for name in names for part in Path(name).parts]
    parts += [f".{Path(name).stem}.12345678{Path(name).suffix}" for name in names]
    too_long = [part for part in parts if len(os.fsencode(part)) > limit]
    if too_long:
        raise ArgumentError(
            f"<out> {out}: the name {too_long[0][:40]}... is longer than the file system's "
            f"{limit} bytes; choose a shorter <out>"
        )


def check_output_file(path: str | os.PathLike, suffixes: tuple[str, ...], force: bool) -> Path:
    """The same checks for one output file with one of the allowed suffixes."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise ArgumentError(
            f"<out> {path} has an unknown extension; use one of {', '.join(suffixes)}"
        )
    check_output_dir(path.parent, [path.name], force)
    return path


def json_value(value: Any) -> Any:
    """``value`` as JSON holds it: mappings and sequences (numpy arrays too) element by element,
    numpy scalars as Python numbers, and a float that is not finite as None (JSON has no NaN;
    a result that must be finite is refused by its own checks before it is written)."""
    if isinstance(value, dict):
        return {key: json_value(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_value(item) for item in value]
    if hasattr(value, "tolist") and callable(value.tolist):  # numpy arrays and scalars
        return json_value(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(value: Any) -> str:
    """The package's one JSON writer: ``value`` (`json_value`) indented by 2, keys in their
    order, ASCII, a final newline. Every JSON file the package writes is this text."""
    return json.dumps(json_value(value), indent=2, allow_nan=False) + "\n"
