"""A hostile probe of Ctrl-C: at any point of optimize, fit, sweep or reproduce the command
exits 130 and the earlier output set is whole (a sweep keeps the rows it finished). A process
boundary is the point here: each command runs as a user's would, and SIGINT reaches its
process group as a terminal's Ctrl-C does."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mtc_mujoco.core.interrupts import interrupts_kept
from mtc_mujoco.core.run_options import module_available
from mtc_mujoco.core.transactions import write_set

RANGE, GRID = "--range", "--grid"  # a fit's range and a sweep's values, spelled once here


def test_an_interrupt_a_library_swallowed_still_ends_the_block():
    # SIGINT as a terminal gives it, even where the suite runs in the background (SIG_IGN)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _swallowed_interrupt_ends_the_block()
    finally:
        signal.signal(signal.SIGINT, previous)


def _swallowed_interrupt_ends_the_block():
    with pytest.raises(KeyboardInterrupt), interrupts_kept():
        try:  # what CasADi does with the KeyboardInterrupt its callback raised
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    with interrupts_kept():  # and nothing when none came
        pass


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _earlier_set(out: Path, owner: str, names: list[str]) -> dict[str, bytes]:
    write_set(out, {name: f"the earlier {name}\n" for name in names}, owner=owner)
    (out / "notes.txt").write_text("the user's notes")
    return _snapshot(out)


def _loaded(pid: int, library: str) -> bool:
    """Whether the process or one of its group's has mapped a library whose name holds
    `library` (a solver that has started)."""
    group = subprocess.run(["pgrep", "-g", str(pid)], capture_output=True, text=True).stdout
    for member in {pid, *map(int, group.split())}:
        try:
            if library in Path(f"/proc/{member}/maps").read_text():
                return True
        except OSError:
            continue
    return False


def _interrupted(argv: list[str], ready, after_s: float = 0.5, limit_s: float = 600) -> int:
    """Run `mtc-mujoco argv`, send SIGINT to its process group `after_s` after `ready(proc,
    stderr lines)` holds, and return its exit status."""
    import threading

    # SIGINT as a terminal gives it, even where this test runs in the background (where the
    # shell leaves SIGINT ignored, and a child would inherit that)
    proc = subprocess.Popen([sys.executable, "-m", "mtc_mujoco", *argv],
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    start = time.monotonic()
    while not ready(proc, list(lines)):
        assert proc.poll() is None, ("finished before the interrupt", lines)
        assert time.monotonic() - start < limit_s, lines
        time.sleep(0.05)
    time.sleep(after_s)
    os.killpg(proc.pid, signal.SIGINT)
    status = proc.wait(timeout=120)
    reader.join(timeout=10)
    assert any("interrupted" in line for line in lines), lines
    return status


@pytest.mark.slow
def test_ctrl_c_during_an_ipopt_solve_exits_130_and_keeps_the_earlier_set(tmp_path):
    if not module_available("casadi"):
        pytest.skip("needs casadi")
    out = tmp_path / "o"
    before = _earlier_set(out, "optimize", ["optimal.json", "optimal_timeseries.csv",
                                            "optimal.png"])
    argv = ["optimize", "--mesh", "20", "--no-replay", "--no-clip", "--out", str(out),
            "--force"]
    assert _interrupted(argv, lambda proc, _: _loaded(proc.pid, "ipopt")) == 130
    assert _snapshot(out) == before


@pytest.mark.slow
def test_ctrl_c_during_a_fit_exits_130_and_keeps_the_earlier_set(tmp_path):
    import mtc_mujoco

    run = mtc_mujoco.simulate(engine="analytic", timestep_s=1e-3)
    data = tmp_path / "trace.csv"
    data.write_text("time_s,tendon_force_N\n" + "".join(
        f"{float(t)!r},{float(f)!r}\n" for t, f in zip(run.timeseries["time_s"],
                                                       run.timeseries["tendon_force_N"],
                                                       strict=True)))
    out = tmp_path / "o"
    before = _earlier_set(out, "fit", ["fit.json", "fit_timeseries.csv", "fit.png"])
    argv = ["fit", "--engine", "bondgraph", "--starts", "20000", "--data", str(data),
            "--output", "tendon_force_N", RANGE, "force_amplitude_N=500:1300",
            RANGE, "force_offset_N=1300:1500", "--out", str(out), "--force"]
    started = time.monotonic()  # its global pass of 20,001 runs takes minutes: well inside it
    assert _interrupted(argv, lambda proc, lines: time.monotonic() - started > 8.0) == 130
    assert _snapshot(out) == before


@pytest.mark.slow
def test_ctrl_c_during_a_sweep_exits_130_and_keeps_its_finished_rows(tmp_path):
    out = tmp_path / "s"
    argv = ["sweep", "--engine", "bondgraph", GRID, "force_amplitude_N=500:1300:400",
            "--out", str(out)]
    assert _interrupted(argv, lambda proc, _: (out / "sweep.sqlite").exists(), 3.0) == 130
    import mtc_mujoco

    # a resumed sweep finds only whole rows: every finished variant once, the rest run
    report = mtc_mujoco.sweep("paper", "bondgraph",
                              [("force_amplitude_N", list(__import__("numpy").linspace(
                                  500, 1300, 400)))], out, plots=())
    assert report.skipped + report.ran == 400 and report.failed == 0


@pytest.mark.slow
def test_ctrl_c_during_reproduce_exits_130_and_keeps_the_earlier_set(tmp_path):
    from mtc_mujoco.outputs.reproduce import output_files

    out = tmp_path / "r"
    before = _earlier_set(out, "reproduce", output_files()[:4])
    argv = ["reproduce", "--out", str(out), "--force"]
    ready = lambda proc, lines: any("[reproduce 2/" in line for line in lines)  # noqa: E731
    assert _interrupted(argv, ready) == 130
    assert _snapshot(out) == before


@pytest.mark.slow
def test_ctrl_c_while_a_solver_runs_in_its_own_process_ends_that_process(tmp_path):
    # casadi beside opensim runs in a spawned process (`core.isolation`); an interrupt of the
    # command ends it at once instead of leaving it to finish its solve
    if not (module_available("casadi") and module_available("opensim")):
        pytest.skip("needs casadi and opensim (not imported here: they cannot share a process)")
    code = (
        "import opensim, time\n"
        "from mtc_mujoco.core.isolation import run_apart\n"
        "print('ready', flush=True)\n"
        "run_apart('casadi', time.sleep, 300)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(5.0)  # the worker spawned and sleeping
    os.kill(proc.pid, signal.SIGINT)  # the command alone (`kill -INT`): its worker must end too
    start = time.monotonic()
    assert proc.wait(timeout=60) != 0
    assert time.monotonic() - start < 30  # not the worker's 300 s
