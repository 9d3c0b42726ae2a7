"""Output folders: refuse what cannot be written before any work, never overwrite by surprise."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def check_output_dir(out: str | os.PathLike, names: list[str], force: bool = False) -> Path:
    """Check that the files `names` can be written into folder `out`; create nothing.

    Raises ValueError (a usage error) naming the problem and the fix: `out` is a file, a file in
    it already exists (without force), or no file can be created there.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file; name a folder")
    if not force:
        existing = [name for name in names if (out / name).exists()]
        if existing:
            raise ValueError(
                f"{out / existing[0]} already exists; pass --force to overwrite it or choose "
                "another --out"
            )
    ancestor = out
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ValueError(f"--out {out} lies under the file {ancestor}; choose another folder")
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as error:
        raise ValueError(
            f"--out {out} cannot be written ({error.strerror}); choose a writable folder"
        ) from None
    return out


def check_output_file(path: str | os.PathLike, suffixes: tuple[str, ...], force: bool) -> Path:
    """The same checks for one output file with one of the allowed suffixes."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise ValueError(f"--out {path} has an unknown extension; use one of {', '.join(suffixes)}")
    check_output_dir(path.parent, [path.name], force)
    return path
