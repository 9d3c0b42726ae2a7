"""One writer per output folder: an exclusive lock on the folder itself, held by an output set
from its declaration (or, for a folder it makes, from its creation) until its swap is done.

The lock is ``flock`` on the folder's own descriptor: no lock file is left in the user's folder,
the lock ends with the process however it ends (a SIGKILL included), and a descriptor opened
close-on-exec is not passed to the programs a command starts. Sets of one process share the
lock of a folder (a study that writes its plots into the folder its sweep writes), so it is
counted per process; a second process is refused in one line (`FolderBusy`).
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

from mtc_mujoco.core.errors import RunFailure

_held: dict[tuple[int, int], list[int]] = {}  # (device, inode) -> [descriptor, holders]
_guard = threading.Lock()


class FolderBusy(RunFailure):
    """Another process is writing an output set into the folder."""


def _busy(folder: Path) -> FolderBusy:
    return FolderBusy(
        f"another mtc-mujoco command is writing into {folder}; wait for it to finish or "
        "choose another <out>"
    )


class FolderLock:
    """The exclusive writer's lock of one folder (`acquire`, `release`; counted per process)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._key: tuple[int, int] | None = None

    @property
    def held(self) -> bool:
        """Whether this lock holds its folder."""
        return self._key is not None

    def acquire(self) -> None:
        """Take the folder's lock; FolderBusy if another process holds it. A folder that cannot
        be opened for reading (no read right) is written without one."""
        import fcntl

        if self._key is not None:
            return
        try:
            fd = os.open(self.folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | os.O_CLOEXEC)
        except OSError:
            return
        status = os.fstat(fd)
        key = (status.st_dev, status.st_ino)
        with _guard:
            if key in _held:
                os.close(fd)
                _held[key][1] += 1
            else:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    os.close(fd)
                    raise _busy(self.folder) from None
                except OSError:  # a file system without locks: written without one
                    os.close(fd)
                    return
                _held[key] = [fd, 1]
            self._key = key

    def release(self) -> None:
        """Give the lock back (the folder's last holder in this process unlocks it)."""
        with _guard:
            key, self._key = self._key, None
            if key is None or key not in _held:
                return
            _held[key][1] -= 1
            if _held[key][1] == 0:
                os.close(_held.pop(key)[0])  # closing the descriptor ends the flock

    def __del__(self) -> None:
        self.release()
