"""Ctrl-C that reaches the command whatever library it arrives in.

Python turns SIGINT into KeyboardInterrupt at the next bytecode; a library with its own loop
may catch that exception and carry on as if a step had failed (CasADi does, IPOPT then ends
the solve as "NonIpopt_Exception_Thrown", and the package would take it for a start that did
not converge). Inside `interrupts_kept` every SIGINT is also recorded, by a handler of this
module's and, where no event loop holds it, through the interpreter's wake-up descriptor
(`signal.set_wakeup_fd`, written by its C-level handler even when a library consumes the
signal before any Python handler runs); the block ends with KeyboardInterrupt if one came, in
place of whatever the library made of it: the command stops (exit 130 on the command line)
and no output set is swapped in.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator
from concurrent.futures import Executor
from types import FrameType


@contextlib.contextmanager
def interrupts_kept() -> Iterator[None]:
    """Run the block with SIGINT recorded; raise KeyboardInterrupt at its end if one came, even
    if a library inside caught it. A no-op outside the main thread (signals reach the main
    thread only) and where SIGINT is ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if previous in (signal.SIG_IGN, None):
        yield
        return
    came: list[int] = []

    def on_sigint(signum: int, frame: FrameType | None) -> None:
        came.append(signum)
        if callable(previous):
            previous(signum, frame)  # Python's own handler raises KeyboardInterrupt
        raise KeyboardInterrupt

    pipe = _wakeup_pipe()
    signal.signal(signal.SIGINT, on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if pipe is not None and _drained(pipe):
            came.append(signal.SIGINT)
        if came:
            raise KeyboardInterrupt  # in place of the library's own failure


def _wakeup_pipe() -> tuple[int, int] | None:
    """A pipe the interpreter's C-level handler writes each signal's number to, or None where
    a wake-up descriptor is in use (an event loop's)."""
    read, write = os.pipe()
    os.set_blocking(read, False)
    os.set_blocking(write, False)
    previous = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    if previous != -1:
        signal.set_wakeup_fd(previous)
        os.close(read)
        os.close(write)
        return None
    return read, write


def _drained(pipe: tuple[int, int]) -> bool:
    """Unset the wake-up descriptor, close the pipe; whether SIGINT was written to it."""
    signal.set_wakeup_fd(-1)
    read, write = pipe
    try:
        return signal.SIGINT in os.read(read, 4096)
    except BlockingIOError:
        return False
    finally:
        os.close(read)
        os.close(write)


@contextlib.contextmanager
def signals_noticed() -> Iterator[int | None]:
    """For the block, the read end of a pipe the interpreter's C-level handler writes the number
    of each signal with a Python handler to (`signal.set_wakeup_fd`): a loop that waits on it
    wakes at once, and `redeliver` raises what a lost handler's exception left unraised. None
    outside the main thread or where a wake-up descriptor is already in use (an event loop's)."""
    if threading.current_thread() is not threading.main_thread():
        yield None
        return
    pipe = _wakeup_pipe()
    if pipe is None:
        yield None
        return
    try:
        yield pipe[0]
    finally:
        _drained(pipe)


def redeliver(read: int | None) -> None:
    """Deliver again, here, SIGINT and SIGTERM if the `signals_noticed` pipe ``read`` holds
    them. The interpreter ignores an exception raised inside a fork's at-fork callback
    (logging's lock, taken by every process start), so a Ctrl-C that lands while a worker is
    started would be lost; a handler that raised where it should already ended the block, so a
    signal still in the pipe here is one whose exception went nowhere."""
    if read is None:
        return
    try:
        came = os.read(read, 4096)
    except BlockingIOError:
        return
    for signum in (signal.SIGINT, signal.SIGTERM):
        if signum in came:
            signal.raise_signal(signum)  # its handler runs in this frame: KeyboardInterrupt...


def ignore_interrupts() -> None:
    """A worker process's initializer: Ctrl-C is its parent's to handle (the parent ends its
    workers, `stop_workers`), so no worker dies of it inside a task or a queue's lock, which
    would break the pool (BrokenProcessPool) or leave its other workers waiting on the lock."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def stop_workers(pool: Executor) -> None:
    """End a process pool's workers at once and shut it down without waiting for their jobs.
    SIGKILL: a worker holds nothing to clean up (its results come back through the parent),
    and one stuck in a lock or running a handler-less C loop would outlast SIGTERM."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.kill()
    pool.shutdown(wait=False, cancel_futures=True)


@contextlib.contextmanager
def workers_stopped_on_interrupt(pool: Executor) -> Iterator[None]:
    """On Ctrl-C (or SIGTERM's exception) inside the block, `stop_workers` rather than wait
    for their jobs (a solve of minutes, a worker that will never return), then let the
    interrupt go on."""
    try:
        yield
    except (KeyboardInterrupt, SystemExit):
        stop_workers(pool)
        raise
