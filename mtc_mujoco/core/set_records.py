"""The records an output set keeps in its folder, read back only after they are checked.

- The manifest (`MANIFEST`): each owner's files and the sha256 of each as it was written. A
  file is removed by a later set of its owner only while its content is still that digest,
  which proves the package wrote it; a file edited or replaced since is the user's, and kept.
- The journal (`JOURNAL`): a swap's renames (`install`), its removals (`remove`, each with the
  digest it must still have) and its staging folder (`staging`), written before the first
  rename so that a swap stopped part-way is finished by the next set.

Both are read through `read_manifest` and `read_journal`, which refuse in one line (and before
anything is touched) a record that is not of the package's shape, or that names a path outside
its folder: an absolute path, ``..``, a path through a link, or a staging folder that is not
one. Nothing a record names is removed unless it passes these checks.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path, PurePosixPath

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.input_files import parse_json, read_input_text

MANIFEST = ".mtc_mujoco-outputs.json"
JOURNAL = ".mtc_mujoco-swap.json"
STAGING_PREFIX = ".mtc_mujoco-staging-"
BOOKKEEPING = (MANIFEST, JOURNAL)
RECORD_LIMIT_BYTES = 16 * 2**20  # a manifest of a million names stays below it


class DamagedRecord(ArgumentError):
    """A manifest or journal that is not of the package's shape, or names a path outside its
    folder (refused; nothing it names is touched)."""


def sha256_of(path: Path) -> str:
    """The sha256 of a file's content, in hex."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _refuse(path: Path, why: str) -> DamagedRecord:
    kind = "swap journal" if path.name == JOURNAL else "manifest of output files"
    return DamagedRecord(
        f"{path} is not a {kind} the package wrote ({why}); nothing was touched: delete it "
        "if no mtc-mujoco command is writing there (files it names are then left alone), or "
        "choose another <out>"
    )


def check_name(folder: Path, name: object, record: Path) -> str:
    """``name`` if it is a relative path inside ``folder`` (no ``..``, not absolute, no part
    of it a link out of the folder); else the record is refused."""
    if not isinstance(name, str) or not name or "\x00" in name or "\\" in name:
        raise _refuse(record, f"the name {name!r} is not a relative path")
    pure = PurePosixPath(name)
    if pure.is_absolute() or any(part in ("", ".", "..") for part in name.split("/")):
        raise _refuse(record, f"{name!r} lies outside {folder}")
    if pure.parts[0] in BOOKKEEPING or pure.parts[0].startswith(STAGING_PREFIX):
        raise _refuse(record, f"{name!r} is one of the set's own records")
    real = os.path.realpath(folder)
    parent = os.path.realpath(folder / pure.parent)
    if os.path.commonpath([real, parent]) != real:
        raise _refuse(record, f"{name!r} lies outside {folder} (through a link)")
    return pure.as_posix()


def _read_record(path: Path) -> object:
    try:
        return parse_json(read_input_text(path, "record", RECORD_LIMIT_BYTES), path, "record")
    except ArgumentError:
        raise _refuse(path, "not a JSON text of at most 16 MiB") from None


def read_manifest_record(folder: Path) -> tuple[dict[str, list[str]], dict[str, str]]:
    """(each owner's files, the sha256 of each file as written) of ``folder``'s manifest;
    both empty when there is none. A manifest of another shape is refused (DamagedRecord)."""
    path = folder / MANIFEST
    if not (path.exists() or path.is_symlink()):
        return {}, {}
    data = _read_record(path)
    if not isinstance(data, dict) or not isinstance(data.get("owners"), dict):
        raise _refuse(path, "no object of owners")
    owners: dict[str, list[str]] = {}
    for owner, names in data["owners"].items():
        if not isinstance(names, list):
            raise _refuse(path, f"the files of {owner!r} are not a list")
        owners[owner] = [check_name(folder, name, path) for name in names]
    digests = data.get("sha256", {})  # absent in a manifest that predates the digests
    if not isinstance(digests, dict) or not all(
        isinstance(v, str) and len(v) == 64 for v in digests.values()
    ):
        raise _refuse(path, "its sha256 entries are not digests")
    return owners, {check_name(folder, k, path): v for k, v in digests.items()}


def manifest_text(owners: dict[str, list[str]], digests: dict[str, str]) -> str:
    """The manifest's JSON text."""
    kept = {name: digests[name] for files in owners.values() for name in files if name in digests}
    record = {"owners": {k: sorted(v) for k, v in sorted(owners.items())},
              "sha256": dict(sorted(kept.items()))}
    return json_text(record)


def read_journal(folder: Path) -> dict | None:
    """The journal of a swap stopped part-way in ``folder`` (None when there is none), with its
    staging folder a staging folder directly inside ``folder`` and every name inside it;
    refused (DamagedRecord) otherwise."""
    path = folder / JOURNAL
    if not (path.exists() or path.is_symlink()):
        return None
    data = _read_record(path)
    if not isinstance(data, dict) or set(data) != {"staging", "install", "remove"}:
        raise _refuse(path, "not an object of staging, install and remove")
    staging = data["staging"]
    if (not isinstance(staging, str) or "/" in staging or "\\" in staging
            or not staging.startswith(STAGING_PREFIX) or staging == STAGING_PREFIX):
        raise _refuse(path, f"its staging folder {staging!r} is not one of the package's")
    if (folder / staging).is_symlink():
        raise _refuse(path, f"its staging folder {staging!r} is a link")
    install, remove = data["install"], data["remove"]
    if isinstance(remove, list):  # an older journal's removals, without digests: none is proved
        remove = dict.fromkeys(remove, "")
    if not isinstance(install, list) or not isinstance(remove, dict):
        raise _refuse(path, "install is not a list of names or remove not an object of digests")
    names = [name if name == MANIFEST else check_name(folder, name, path) for name in install]
    digests = {check_name(folder, name, path): digest for name, digest in remove.items()}
    if not all(isinstance(d, str) and len(d) in (0, 64) for d in digests.values()):
        raise _refuse(path, "a removal's digest is not a sha256")
    return {"staging": staging, "install": names, "remove": digests}


def journal_text(staging: str, install: list[str], remove: dict[str, str]) -> str:
    """The journal's JSON text."""
    return json_text({"staging": staging, "install": install, "remove": remove})


def removable(folder: Path, name: str, digest: str) -> bool:
    """Whether ``folder/name`` is still the file the package wrote (a regular file, not a link,
    of that sha256): only then is it removed."""
    path = folder / name
    try:
        proved = bool(digest) and path.is_file() and not path.is_symlink()
        return proved and sha256_of(path) == digest
    except OSError:
        return False
