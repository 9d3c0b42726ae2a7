"""A sweep folder has one writer, a refused batch names its own variant, and a sweep that fails
before its first row leaves no CSV behind (the store itself: test_sweep_store.py)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from mtc_mujoco.cli import main
from mtc_mujoco.studies.sweep import run as sweep
from mtc_mujoco.studies.sweep.workers import one_writer

# Takes the lock the way a sweep does, says so, and holds it until killed.
HOLD = (
    "import fcntl, os, sys, time; fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT);"
    "fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB); print('held', flush=True); time.sleep(60)"
)
GRID = ["--engine", "analytic", "--grid", "body_mass_kg=40,50,60"]


def test_a_second_writer_is_refused_in_one_line(tmp_path, capsys):
    out = tmp_path / "sweep"
    out.mkdir()
    # A real lock held by another process, as a running sweep holds it (a POSIX record lock).
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out / sweep.LOCK_NAME)], stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        assert main(["sweep", *GRID, "--out", str(out)]) == 1
    finally:
        holder.kill()
        holder.wait()
        if holder.stdout is not None:
            holder.stdout.close()
    errors = [line for line in capsys.readouterr().err.splitlines() if "error:" in line]
    assert len(errors) == 1 and "another sweep is writing into" in errors[0]
    assert not (out / sweep.CSV_NAME).exists()  # nothing appended
    assert main(["sweep", *GRID, "--out", str(out)]) == 0  # the lock is gone with its holder
    assert len(sweep.read_sweep_csv(out / sweep.CSV_NAME)) == 3


def test_a_second_writer_in_the_same_process_is_refused(tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    with one_writer(out):
        with pytest.raises(RuntimeError, match="another sweep is writing into"):
            with one_writer(out):
                pass
    with one_writer(out):  # released when the first writer is done
        pass


def test_a_refused_variant_is_named_before_any_work(tmp_path, capsys):
    # The second variant's tendon is too stiff for the given step (its stability bound is far
    # below 2 ms): every variant's plan is made before any run, so the refusal names variant 2
    # and nothing is written (no folder, no row).
    out = tmp_path / "sweep"
    args = ["sweep", "--engine", "mujoco", "--timestep", "0.002", "--batch", "1", "--threads", "1"]
    args += ["--grid", "tendon_quadratic_stiffness_N_per_m2=3.9e6,1e9", "--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "variant 2 of 2 (tendon_quadratic_stiffness_N_per_m2=1000000000.0)" in err, err
    assert "use a smaller --timestep" in err  # the command's own option
    assert not out.exists()


def test_a_sweep_failing_before_its_first_row_leaves_no_csv(tmp_path, capsys):
    out = tmp_path / "sweep"
    args = ["sweep", "--engine", "mujoco", "--timestep", "0.002", "--threads", "1"]
    args += ["--grid", "tendon_quadratic_stiffness_N_per_m2=1e9", "--out", str(out)]
    assert main(args) == 2
    assert "variant 1" in capsys.readouterr().err
    assert not (out / sweep.CSV_NAME).exists()
