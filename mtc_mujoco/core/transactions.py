"""Output sets as transactions: every command that writes declares its files before any work.

    outputs = OutputSet(folder, names, force, owner="report")   # checked now, nothing written
    ...the work...
    with outputs as staging:                                    # a folder inside `folder`
        ...write each name under staging...
    # here every file of the set is in place, or (on an exception) none is

The set is checked at declaration (`files.check_output_dir`), written into a staging folder inside
`folder` and swapped in by renames listed first in a journal (`JOURNAL`), so a swap stopped
part-way, even by SIGKILL, is rolled forward by the next `OutputSet` on that folder. A set with an
`owner` records its files with their sha256 in the manifest (`MANIFEST`) and removes only its own
unchanged ones. One writer per folder (`folder_lock`); a reader (`read_set_files`) never mixes two
sets; SIGTERM inside the block raises `Terminated`. The guarantees in full: the docs' errors page.
"""

from __future__ import annotations

import os
import shutil
import signal
import tempfile
import threading
import time
from pathlib import Path
from types import TracebackType

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.folder_lock import FolderBusy, FolderLock
from mtc_mujoco.core.input_files import MAX_INPUT_BYTES, read_input_file
from mtc_mujoco.core.set_records import (
    BOOKKEEPING,
    JOURNAL,
    MANIFEST,
    STAGING_PREFIX,
    journal_text,
    manifest_text,
    read_journal,
    read_manifest_record,
    removable,
    sha256_of,
)

__all__ = ["BOOKKEEPING", "JOURNAL", "MANIFEST", "STAGING_PREFIX", "OutputSet", "Terminated",
           "read_manifest", "read_set_files", "recover", "write_set"]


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
        size_bytes: float = 0.0,
    ) -> None:
        self.folder = Path(folder)
        self.names = [Path(name).as_posix() for name in names]
        self.force = force
        self.owner = owner
        self._lock = FolderLock(self.folder)
        # before anything is touched; `size_bytes`: the files' estimated size, checked against
        # the room left on the folder's file system
        check_output_dir(self.folder, self.names, force, size_bytes)
        if self.folder.is_dir():
            self._lock.acquire()  # a second writer is refused before its work
            self._check_records(self.folder)
        self._staging: Path | None = None
        self._created: list[Path] = []
        self._deferred: list[int] | None = None
        self._handlers: dict[int, object] = {}

    def _check_records(self, folder: Path) -> None:
        """Finish a stopped swap, check the manifest, and the files again on what remains."""
        read_manifest_record(folder)  # a damaged one is refused before the work
        if recover(folder):
            check_output_dir(folder, self.names, self.force)  # on the set the swap finished

    def __enter__(self) -> Path:
        real = Path(os.path.realpath(self.folder))
        missing = real
        while not missing.exists():
            self._created.append(missing)
            missing = missing.parent
        real.mkdir(parents=True, exist_ok=True)
        self._real = real
        try:
            self._lock.acquire()
            self._check_records(real)
            check_output_dir(real, self.names, self.force)  # a file written meanwhile
        except BaseException:
            self._remove_created()
            self._lock.release()
            raise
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
                self._deferred = []  # a SIGTERM or SIGINT now waits for the swap
                self._commit()
                committed = True
        finally:
            try:
                if (self._real / JOURNAL).exists():
                    recover(self._real)  # the swap was stopped by an error: finish it
            finally:
                shutil.rmtree(self._staging, ignore_errors=True)
                if not committed:
                    self._remove_created()
                deferred = self._deferred
                self._restore_handler()
                self._lock.release()
        if deferred:
            raise Terminated if signal.SIGTERM in deferred else KeyboardInterrupt

    def _remove_created(self) -> None:
        for folder in self._created:  # deepest first; only what this set made
            try:
                folder.rmdir()
            except OSError:
                break

    # ------------------------------------------------------------------ the swap

    def _commit(self) -> None:
        assert self._staging is not None
        staged = _files_under(self._staging)
        undeclared = sorted(set(staged) - set(self.names))
        if undeclared:  # every file is checked before the work; one that was not is a bug
            raise RunFailure(f"{undeclared[0]} was written but not declared; nothing replaced")
        install = list(staged)
        remove: dict[str, str] = {}
        if self.owner is not None:
            owners, digests = read_manifest_record(self._real)
            others = {name for owner, files in owners.items() if owner != self.owner
                      for name in files}
            for name in owners.get(self.owner, []):
                digest = digests.get(name)
                if name in staged or name in others or digest is None:
                    continue
                if removable(self._real, name, digest):  # still what this owner wrote
                    remove[name] = digest
            owners[self.owner] = sorted(staged)
            digests.update({name: sha256_of(self._staging / name) for name in staged
                            if not (self._staging / name).is_symlink()})
            text = manifest_text(owners, digests)
            (self._staging / MANIFEST).write_text(text, encoding="utf-8")
            install.append(MANIFEST)
        # Written inside the staging folder, then renamed: the journal is whole or absent.
        pending = self._staging / (JOURNAL + ".pending")
        pending.write_text(journal_text(self._staging.name, install, remove), encoding="utf-8")
        os.replace(pending, self._real / JOURNAL)
        journal = read_journal(self._real)
        assert journal is not None
        _roll_forward(self._real, journal)

    # ------------------------------------------------------------------ SIGTERM, SIGINT

    def _install_handler(self) -> None:
        """SIGTERM raises `Terminated` in the block; SIGTERM and SIGINT during the swap wait
        for it (then `Terminated` or KeyboardInterrupt), so no swap stops part-way."""
        if threading.current_thread() is not threading.main_thread():
            return  # signals reach the main thread only
        self._handlers = {}
        for signum in (signal.SIGTERM, signal.SIGINT):
            previous = signal.getsignal(signum)
            if previous in (signal.SIG_IGN, None):
                continue
            self._handlers[signum] = previous
            signal.signal(signum, self._on_signal)

    def _on_signal(self, signum: int, frame: object) -> None:
        if self._deferred is not None:
            self._deferred.append(signum)
            return
        previous = self._handlers.get(signum)
        if signum == signal.SIGINT and callable(previous):
            previous(signum, frame)  # Python's own: KeyboardInterrupt
        raise KeyboardInterrupt if signum == signal.SIGINT else Terminated

    def _restore_handler(self) -> None:
        for signum, previous in getattr(self, "_handlers", {}).items():
            signal.signal(signum, previous)
        self._handlers = {}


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
    """The folder's manifest: each owner's files (relative paths); empty if there is none.
    A damaged manifest is refused (`set_records.DamagedRecord`)."""
    return read_manifest_record(Path(folder))[0]


def recover(folder: str | os.PathLike) -> bool:
    """Finish what an earlier, stopped set left in `folder`: a swap with a journal is rolled
    forward; a staging folder without one (its process gone) is removed. Returns whether there
    was a swap to finish. A damaged journal is refused (`set_records.DamagedRecord`) and
    nothing is touched."""
    folder = Path(folder)
    journal = read_journal(folder)
    if journal is not None:
        _roll_forward(folder, journal)
    try:
        entries = list(folder.iterdir())
    except OSError:
        return journal is not None
    for entry in entries:
        if (entry.name.startswith(STAGING_PREFIX) and entry.is_dir() and not entry.is_symlink()
                and not _alive(entry.name)):
            shutil.rmtree(entry, ignore_errors=True)
    return journal is not None


def _roll_forward(folder: Path, journal: dict) -> None:
    """Do the journal's renames (each one skipped if it is done) and its removals (each only
    while the file holds the digest it was written with), then drop staging and journal. The
    journal was checked (`set_records.read_journal`): every name lies inside `folder`."""
    staging = folder / journal["staging"]
    for name in journal["install"]:
        source, target = staging / name, folder / name
        if source.exists() or source.is_symlink():
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source, target)
    for name, digest in journal["remove"].items():
        if not removable(folder, name, digest):
            continue
        (folder / name).unlink(missing_ok=True)
        parent = (folder / name).parent
        while parent != folder:  # folders the removed file leaves empty
            try:
                parent.rmdir()
            except OSError:
                break
            parent = parent.parent
    if staging.is_dir() and not staging.is_symlink():
        shutil.rmtree(staging, ignore_errors=True)
    (folder / JOURNAL).unlink(missing_ok=True)


READ_ATTEMPTS = 50  # a swap takes milliseconds; a reader waits up to about READ_WAIT_S * this
READ_WAIT_S = 0.1


def read_set_files(folder: str | os.PathLike, names: list[str], what: str = "the run",
                   limit: int = MAX_INPUT_BYTES) -> dict[str, bytes]:
    """The bytes of ``names`` (relative to ``folder``) as one set: a swap stopped part-way
    there (in ``folder`` or a folder above it, whose set it belongs to) is finished first, and
    the files are read again if a swap replaced one of them meanwhile. Each file is read
    through `input_files` (a regular file within ``limit``). Raises RunFailure when the set
    keeps changing or its stopped swap cannot be finished here."""
    folder = Path(folder)
    for _ in range(READ_ATTEMPTS):
        if not _finish_stopped_swaps(folder):
            time.sleep(READ_WAIT_S)  # a writer is swapping: read its new set once it is done
            continue
        read = {name: read_input_file(folder / name, what, limit) for name in names}
        if _journal_above(folder) is None and all(
            _same_file(folder / name, status) for name, (_, status) in read.items()
        ):
            return {name: data for name, (data, _) in read.items()}
        time.sleep(READ_WAIT_S)
    raise RunFailure(
        f"{folder} is being rewritten by another command while it is read; read it once that "
        "command has finished"
    )


def _journal_above(folder: Path) -> Path | None:
    """The nearest of ``folder`` and the folders above it that holds a swap journal."""
    for candidate in (folder, *folder.resolve().parents):
        if (candidate / JOURNAL).exists() or (candidate / JOURNAL).is_symlink():
            return candidate
    return None


def _finish_stopped_swaps(folder: Path) -> bool:
    """Finish a stopped swap of the set ``folder`` belongs to; False while a writer holds
    that set's folder (its swap is under way)."""
    holder = _journal_above(folder)
    if holder is None:
        return True
    lock = FolderLock(holder)
    try:
        lock.acquire()
    except FolderBusy:
        return False
    try:
        recover(holder)
    except OSError as error:
        raise ArgumentError(
            f"{holder} holds a swap stopped part-way ({JOURNAL}) that cannot be finished here "
            f"({error.strerror}); rerun the command that wrote it, or copy the folder where "
            "you can write"
        ) from None
    finally:
        lock.release()
    return True


def _same_file(path: Path, status: os.stat_result) -> bool:
    """Whether ``path`` is still the file whose status was read (no swap replaced it)."""
    try:
        now = os.stat(path)
    except OSError:
        return False
    return (now.st_dev, now.st_ino, now.st_mtime_ns) == (
        status.st_dev, status.st_ino, status.st_mtime_ns)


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
