"""A sweep killed mid-run (SIGKILL or SIGTERM to its main process alone) leaves no worker behind
and no lock: its resume starts at once and completes the grid; Ctrl-C ends it at once even with
its workers stuck. Real sweeps in real processes."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import mtc_mujoco
from mtc_mujoco.studies.sweep import run as sweep

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="reads /proc; the death signal is Linux's"
)

VARIANTS = 40  # free bond-graph runs, ~0.15 s each on two workers: several seconds in all
ROOT = Path(mtc_mujoco.__file__).resolve().parents[1]


def _command(out: Path) -> list[str]:
    return [
        sys.executable, "-m", "mtc_mujoco", "sweep", "--scenario", "free", "--engine",
        "bondgraph", "--grid", f"body_mass_kg=30:60:{VARIANTS}", "--threads", "2",
        "--batch", "1", "--plot", "tendon_force_peak_N", "--out", str(out),
    ]


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "disable"}


def _rows(out: Path) -> int:
    path = out / sweep.CSV_NAME
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def _survivors(pid: int, out: Path, children_only: bool = False) -> list[int]:
    """Processes whose parent is `pid` or (unless `children_only`) whose command line names the
    sweep folder."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(
                errors="replace"
            )
        except (OSError, IndexError, ValueError):
            continue  # gone meanwhile
        if ppid == pid or (not children_only and str(out) in cmdline):
            found.append(int(entry.name))
    return found


def _started(out: Path) -> subprocess.Popen:
    """The sweep in its own process group (so that the cleanup can end it all), SIGINT as a
    terminal gives it even from a background run, once its first row is written."""
    proc = subprocess.Popen(
        _command(out), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60.0
    while _rows(out) < 1:
        if proc.poll() is not None or time.monotonic() >= deadline:
            _end(proc)
            raise AssertionError(f"no row within 60 s (exit {proc.returncode})")
        time.sleep(0.05)
    return proc


def _end(proc: subprocess.Popen) -> None:
    """Whatever is left of a test's sweep: its own process group."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=10)
    if proc.stderr is not None:
        proc.stderr.close()


# Both in the slow suite (two sweeps in processes of their own each, ~20 s of both cores);
# the quick one keeps Ctrl-C's test below, which kills a sweep's workers as well
@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM])
def test_a_killed_sweep_leaves_no_worker_and_no_lock(tmp_path, signum):
    out = tmp_path / "sweep"
    proc = _started(out)
    try:
        assert _rows(out) < VARIANTS, "the sweep ended before it could be killed"
        assert len(_survivors(proc.pid, out, children_only=True)) >= 2  # its workers, found
        os.kill(proc.pid, signum)  # the main process alone, not its group
        proc.wait(timeout=10)
        # within 5 s, every worker of the killed sweep has ended
        deadline = time.monotonic() + 5.0
        while _survivors(proc.pid, out) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _survivors(proc.pid, out) == []
        # the resume, at once: not refused, and it completes the grid
        resumed = subprocess.run(
            _command(out), env=_env(), capture_output=True, text=True, timeout=120
        )
        assert resumed.returncode == 0, resumed.stderr
        assert "another sweep" not in resumed.stderr
        rows = sweep.read_sweep_csv(out / sweep.CSV_NAME)
        masses = [float(row["body_mass_kg"]) for row in rows]
        assert len(masses) == VARIANTS and len(set(masses)) == VARIANTS  # exact: whole rows
    finally:
        _end(proc)


def test_ctrl_c_ends_a_sweep_at_once_even_with_its_workers_stuck(tmp_path):
    """A worker that never returns its batch (here: stopped) does not hold the sweep: Ctrl-C
    to the group, as a terminal sends it, kills the workers and exits 130 within seconds."""
    out = tmp_path / "sweep"
    proc = _started(out)
    try:
        workers = _survivors(proc.pid, out, children_only=True)
        assert len(workers) >= 2
        for pid in workers:
            os.kill(pid, signal.SIGSTOP)
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(timeout=20) == 130  # 20 s: a wait for the stuck batches never ends
        assert "interrupted" in proc.stderr.read().decode()
        deadline = time.monotonic() + 5.0
        while _survivors(proc.pid, out) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _survivors(proc.pid, out) == []
    finally:
        _end(proc)
