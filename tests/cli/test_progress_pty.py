"""On a terminal, every long command shows progress within 2 s of its process starting, and
nothing under --quiet: the command runs in its own process with stderr on a pseudo-terminal
(what a user's shell gives it), stdout on a pipe (its results)."""

from __future__ import annotations

import fcntl
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import time

import pytest
from test_progress_commands import LONG

FIRST_PROGRESS_S = 2.0  # the bound: a long command is never silent longer than this
QUIET_WINDOW_S = 8.0  # how long a --quiet command is watched (or to its end, if sooner)


def _watch(argv: list[str], tmp, window_s: float, first_only: bool = False
           ) -> tuple[float | None, bytes, int | None]:
    """Start ``mtc-mujoco argv`` with stderr on a pseudo-terminal; (seconds to its first byte
    there or None, what it wrote there within ``window_s`` or to its first byte with
    ``first_only``, its exit status if it ended)."""
    master, slave = pty.openpty()
    # a terminal of 24 rows by 100 columns (a bare pseudo-terminal has none: bars need a width)
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    argv = [a.format(tmp=tmp) for a in argv]
    start = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "mtc_mujoco", *argv], cwd=tmp,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave,
                            start_new_session=True)
    os.close(slave)
    first, seen = None, b""
    try:
        while time.monotonic() - start < window_s and proc.poll() is None:
            ready, _, _ = select.select([master], [], [], 0.05)
            if ready:
                try:
                    chunk = os.read(master, 4096)
                except OSError:  # the terminal's other side closed: the process ended
                    break
                if chunk and first is None:
                    first = time.monotonic() - start
                seen += chunk
                if first is not None and first_only:
                    break
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)  # its workers too
        proc.wait(timeout=60)
        os.close(master)
    return first, seen, proc.returncode


@pytest.mark.slow  # one process per command (about 1 s each to its first line)
@pytest.mark.parametrize("command", sorted(LONG))
def test_progress_within_two_seconds_on_a_terminal(command, tmp_path):
    first, seen, _ = _watch(LONG[command], tmp_path, FIRST_PROGRESS_S, first_only=True)
    assert first is not None and first < FIRST_PROGRESS_S, (command, seen)
    assert command.encode() in seen  # the command's stage names it


@pytest.mark.slow  # each command watched for QUIET_WINDOW_S or to its end
@pytest.mark.parametrize("command", sorted(LONG))
def test_nothing_on_the_terminal_under_quiet(command, tmp_path):
    first, seen, status = _watch(["--quiet", *LONG[command]], tmp_path, QUIET_WINDOW_S)
    assert seen == b"", (command, seen)
    assert status in (None, 0, 1, -signal.SIGTERM, 128 + signal.SIGTERM), (command, status)
