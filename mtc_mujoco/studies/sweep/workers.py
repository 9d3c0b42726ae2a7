"""A sweep's worker processes and its folder's writer lock, both bound to the sweep's process.

Whatever ends the sweep's process (a return, an exception, SIGTERM, SIGKILL, the OOM killer)
ends its workers and releases its lock, so a killed sweep can be resumed at once:

- the lock is a POSIX record lock (``fcntl.lockf``), which belongs to the process that took it:
  forked workers do not inherit it, and the kernel drops it when that process ends;
- each worker asks the kernel to kill it when the process that forked it ends (Linux
  ``prctl(PR_SET_PDEATHSIG, SIGKILL)``), and ends itself at once should that process have
  ended before the request was made. Elsewhere (macOS, the BSDs) there is no such request: a
  worker there watches its parent and ends within about a second of its end, and holds no lock
  meanwhile;
- a worker ignores Ctrl-C, which is the sweep's to handle: on Ctrl-C or SIGTERM's exception the
  pool's exit kills its workers rather than wait for their batches (`core.interrupts`).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.interrupts import ignore_interrupts, stop_workers

LOCK_NAME = ".sweep.lock"  # held by the sweep writing into the folder
PR_SET_PDEATHSIG = 1  # linux/prctl.h
WATCH_S = 1.0  # where there is no death signal, how often a worker looks for its parent
# Worker processes per core at most: each holds its own models (about 135 MB with MuJoCo's), and
# beyond a few per core they only wait for one another and make the estimate, which divides by
# the workers, too small.
MAX_WORKERS_PER_CORE = 4


def max_workers() -> int:
    """The most worker processes a sweep (or a local Dask cluster) starts on this machine."""
    return MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)


def check_workers(name: str, workers: int) -> int:
    """``workers`` for ``<name>``: from 1 to `max_workers` (ArgumentError, one line)."""
    from mtc_mujoco.core.validation import check_count

    cores = os.cpu_count() or 1
    why = f"{MAX_WORKERS_PER_CORE} worker processes for each of the {cores} cores here"
    return check_count(name, workers, 1, max_workers(), why)

# POSIX record locks are per process: a second sweep of this process into a folder would not
# be refused by the kernel, so this process's held folders are kept here as well.
_held: set[tuple[int, int]] = set()
_held_guard = threading.Lock()


def _die_with_parent(parent_pid: int) -> None:
    """A worker's initializer: end this worker when the sweep's process ends; Ctrl-C left to
    that process."""
    ignore_interrupts()
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    else:  # no death signal: watch the parent instead
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()
    if os.getppid() != parent_pid:  # the parent ended before the request above was made
        os._exit(1)


def _watch_parent(parent_pid: int) -> None:
    """End this worker within a second of its parent's end (an orphan is re-parented)."""
    while os.getppid() == parent_pid:
        time.sleep(WATCH_S)
    os._exit(1)


class _Pool(ProcessPoolExecutor):
    """A process pool whose exit cancels the jobs not started, and on Ctrl-C or SIGTERM's
    exception kills its workers at once (`stop_workers`) rather than wait for their jobs."""

    def __exit__(self, kind: type[BaseException] | None, *rest: object) -> None:
        if kind is not None and not issubclass(kind, Exception):
            stop_workers(self)
        else:
            self.shutdown(wait=True, cancel_futures=True)


def executor(workers: int) -> ProcessPoolExecutor:
    """Worker processes, one per core, each ended with this process (see the module doc).

    Processes, not threads: MuJoCo's rollout releases the GIL, but a batch's Python side
    (Parameters, model writes, summaries) does not, and on threads it ran 12 % slower than on
    processes; the bond graph and the closed form are Python throughout.

    Forked where the platform can (the workers start with the parent's imports), spawned
    elsewhere. The death signal follows the thread that forked the worker: the pool forks its
    workers from the thread that submits the first batch, which stays in the sweep until the
    pool is shut down."""
    import multiprocessing

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    return _Pool(
        workers,
        mp_context=multiprocessing.get_context(method),
        initializer=_die_with_parent,
        initargs=(os.getpid(),),
    )


@contextlib.contextmanager
def one_writer(out: Path) -> Iterator[None]:
    """Hold an exclusive lock on `out` for the sweep: a second sweep into the same folder, from
    this process or another, is refused in one line instead of appending duplicate rows. The
    lock is a POSIX record lock on `out`/.sweep.lock, released when this process ends however
    it ends, and not inherited by the sweep's workers, so a killed sweep leaves no stale lock."""
    import fcntl

    fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    status = os.fstat(fd)
    key = (status.st_dev, status.st_ino)
    busy = RunFailure(
        f"another sweep is writing into {out}; wait for it to finish or choose another <out>"
    )
    with _held_guard:
        if key in _held:
            os.close(fd)
            raise busy
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # EAGAIN or EACCES: held by another process
            os.close(fd)
            raise busy from None
        _held.add(key)
    try:
        yield
    finally:
        with _held_guard:
            _held.discard(key)
            os.close(fd)  # closing any descriptor of the file releases this process's lock
