"""Output sets as transactions: every command that writes declares its files before any work.

    outputs = OutputSet(folder, names, force, owner="report")   # checked now, nothing written
    ...the work...
    with outputs as staging:                                    # a folder inside `folder`
        ...write each name under staging...
    # here every file of the set is in place, or (on an exception) none is

- Checked at declaration: `folder` can be written, no name's place is a folder, and no file of
  the set exists unless `force` (`files.check_output_dir`).
- Written into a staging folder *inside* `folder` (same file system, so a mount point or a
  read-only parent works) and swapped in by renames. Several renames are not one atomic step, so
  a journal (`JOURNAL`, in `folder`) lists them first; a swap stopped part-way, even by SIGKILL,
  is rolled forward by the next `OutputSet` on that folder, and a staging folder left without a
  journal (a killed process's) is removed: either way one whole set remains.
- A set with an `owner` records its files in the folder's manifest (`MANIFEST`). The next set of
  the same owner replaces those files and removes the ones it no longer writes (another
  `--format`); a file no set owns is never removed.
- SIGTERM inside the block raises `Terminated`, so the staging folder is removed as for Ctrl-C or
  a failure, and the earlier set stays as it was. A SIGTERM during the swap itself waits for it.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path
from types import TracebackType

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.files import check_output_dir, json_text

MANIFEST = ".mtc_mujoco-outputs.json"
JOURNAL = ".mtc_mujoco-swap.json"
STAGING_PREFIX = ".mtc_mujoco-staging-"
BOOKKEEPING = (MANIFEST, JOURNAL)


class Terminated(SystemExit):
    """SIGTERM arrived while an output set was being written (exit status 143, as the signal's
    own default would give)."""

    def __init__(self) -> None:
        super().__init__(128 + signal.SIGTERM)


class OutputSet:
    """The files `names` (paths relative to `folder`) as one set: checked when made, written
    through the staging folder `with` yields, swapped in together when the block ends."""

    def __init__(
        self,
        folder: str | os.PathLike,
        names: list[str],
        force: bool = False,
        owner: str | None = None,
    ) -> None:
        self.folder = Path(folder)
        self.names = [Path(name).as_posix() for name in names]
        self.force = force
        self.owner = owner
        check_output_dir(self.folder, self.names, force)  # before anything is touched
        if self.folder.is_dir() and recover(self.folder):
            check_output_dir(self.folder, self.names, force)  # on the set the swap finished
        self._staging: Path | None = None
        self._created: list[Path] = []
        self._deferred: list[int] | None = None
        self._handler: object = None

    def __enter__(self) -> Path:
        real = Path(os.path.realpath(self.folder))
        missing = real
        while not missing.exists():
            self._created.append(missing)
            missing = missing.parent
        real.mkdir(parents=True, exist_ok=True)
        recover(real)
        self._real = real
        self._staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{os.getpid()}-", dir=real))
        self._install_handler()
        return self._staging

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        assert self._staging is not None
        committed = False
        try:
            if exc_type is None:
                self._deferred = []  # a SIGTERM now waits for the swap
                self._commit()
                committed = True
        finally:
            if (self._real / JOURNAL).exists():
                recover(self._real)  # the swap was stopped by an error: finish it
            shutil.rmtree(self._staging, ignore_errors=True)
            if not committed:
                for folder in self._created:  # deepest first; only what this set made
                    try:
                        folder.rmdir()
                    except OSError:
                        break
            deferred = self._deferred
            self._restore_handler()
        if deferred:
            raise Terminated

    # ------------------------------------------------------------------ the swap

    def _commit(self) -> None:
        assert self._staging is not None
        staged = _files_under(self._staging)
        undeclared = sorted(set(staged) - set(self.names))
        if undeclared:  # every file is checked before the work; one that was not is a bug
            raise RunFailure(f"{undeclared[0]} was written but not declared; nothing replaced")
        install = list(staged)
        remove: list[str] = []
        if self.owner is not None:
            manifest = read_manifest(self._real)
            others = {
                name for owner, files in manifest.items() if owner != self.owner for name in files
            }
            remove = [
                name
                for name in manifest.get(self.owner, [])
                if name not in staged and name not in others
            ]
            manifest[self.owner] = sorted(staged)
            text = json_text({"owners": dict(sorted(manifest.items()))})
            (self._staging / MANIFEST).write_text(text, encoding="utf-8")
            install.append(MANIFEST)
        journal = {"staging": self._staging.name, "install": install, "remove": remove}
        # Written inside the staging folder, then renamed: the journal is whole or absent.
        pending = self._staging / (JOURNAL + ".pending")
        pending.write_text(json_text(journal), encoding="utf-8")
        os.replace(pending, self._real / JOURNAL)
        _roll_forward(self._real, journal)

    # ------------------------------------------------------------------ SIGTERM

    def _install_handler(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return  # signals reach the main thread only
        previous = signal.getsignal(signal.SIGTERM)
        if previous == signal.SIG_IGN:
            return
        self._handler = previous

        def on_sigterm(signum: int, frame: object) -> None:
            if self._deferred is not None:
                self._deferred.append(signum)
                return
            raise Terminated

        signal.signal(signal.SIGTERM, on_sigterm)

    def _restore_handler(self) -> None:
        if self._handler is not None:
            signal.signal(signal.SIGTERM, self._handler)  # type: ignore[arg-type]
            self._handler = None


def write_set(
    folder: str | os.PathLike,
    texts: dict[str, str],
    force: bool = False,
    owner: str | None = None,
) -> Path:
    """Write each text to `folder/name` (UTF-8) as one set; returns the folder."""
    with OutputSet(folder, list(texts), force, owner) as staging:
        for name, text in texts.items():
            (staging / name).parent.mkdir(parents=True, exist_ok=True)
            (staging / name).write_text(text, encoding="utf-8")
    return Path(folder)


def read_manifest(folder: Path) -> dict[str, list[str]]:
    """The folder's manifest: each owner's files (relative paths); empty if there is none."""
    try:
        data = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        owners = data["owners"]
        return {str(k): [str(n) for n in v] for k, v in owners.items()}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return {}


def recover(folder: str | os.PathLike) -> bool:
    """Finish what an earlier, stopped set left in `folder`: a swap with a journal is rolled
    forward; a staging folder without one (its process gone) is removed. Returns whether there
    was a swap to finish."""
    folder = Path(folder)
    journal_path = folder / JOURNAL
    rolled = journal_path.exists()
    if rolled:
        try:
            journal = json.loads(journal_path.read_text(encoding="utf-8"))
        except ValueError:
            journal_path.unlink()  # cannot happen (renamed in whole); nothing to roll
        else:
            _roll_forward(folder, journal)
    try:
        entries = list(folder.iterdir())
    except OSError:
        return rolled
    for entry in entries:
        if entry.name.startswith(STAGING_PREFIX) and not _alive(entry.name):
            shutil.rmtree(entry, ignore_errors=True)
    return rolled


def _roll_forward(folder: Path, journal: dict) -> None:
    """Do the journal's renames (each one skipped if it is done), then drop staging and journal."""
    staging = folder / journal["staging"]
    for name in journal["install"]:
        source, target = staging / name, folder / name
        if source.exists() or source.is_symlink():
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source, target)
    for name in journal["remove"]:
        (folder / name).unlink(missing_ok=True)
        parent = (folder / name).parent
        while parent != folder:  # folders the removed file leaves empty
            try:
                parent.rmdir()
            except OSError:
                break
            parent = parent.parent
    shutil.rmtree(staging, ignore_errors=True)
    (folder / JOURNAL).unlink(missing_ok=True)


def _files_under(root: Path) -> list[str]:
    """Every file (or link) under root, as sorted paths relative to it."""
    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        base = Path(dirpath)
        links = [d for d in dirnames if (base / d).is_symlink()]
        for name in [*filenames, *links]:
            found.append((base / name).relative_to(root).as_posix())
    return sorted(found)


def _alive(staging_name: str) -> bool:
    """Whether the process whose id a staging folder's name holds is still running."""
    try:
        pid = int(staging_name[len(STAGING_PREFIX) :].split("-", 1)[0])
    except ValueError:
        return False
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
