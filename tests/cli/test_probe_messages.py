"""A hostile probe of messages: each refusal names what is wrong and a fix the command has,
and a fault outside the package is not blamed on the values set."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mtc_mujoco
from mtc_mujoco.cli.failures import error_report
from mtc_mujoco.cli.main import main
from mtc_mujoco.engines.simulate import failed_run_message

RANGE = "--range"  # the option that gives a fitted range, spelled once here


def _one_line(capsys, argv: list[str], code: int = 2) -> str:
    assert main(argv) == code
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def _trace(path: Path, start_s: float, end_s: float) -> Path:
    t = np.arange(start_s, end_s, 0.01)
    path.write_text("time_s,tendon_force_N\n" + "".join(f"{float(v)!r},1300.0\n" for v in t))
    return path


FIT = ["fit", "--engine", "analytic", "--output", "tendon_force_N",
       RANGE, "force_amplitude_N=500:1300"]


def test_data_past_the_model_s_span_names_the_window_not_a_duration(tmp_path, capsys):
    line = _one_line(capsys, [*FIT, "--data", str(_trace(tmp_path / "d.csv", 0.0, 12.0)),
                              "--out", str(tmp_path / "f")])
    assert "the data runs to 11.99 s, beyond the model's 10 s" in line
    assert "--window" in line and "duration" not in line


def test_data_before_zero_names_no_window_it_was_not_given(tmp_path, capsys):
    line = _one_line(capsys, [*FIT, "--data", str(_trace(tmp_path / "d.csv", -0.1, 0.5)),
                              "--out", str(tmp_path / "f")])
    assert line.endswith("the data starts at -0.1 s, before the model's t = 0 (the start of the "
                         "push); give --time-zero or a --window from 0")


def test_a_target_flight_without_the_effort_goal_is_named_as_such(tmp_path, capsys):
    line = _one_line(capsys, ["optimize", "--target-jump-height", "0.1", "--out",
                              str(tmp_path / "o")])
    assert "--target-jump-height is the effort goal's flight, and the goal is jump_height" in line
    assert "must be > 0" not in line


@pytest.mark.parametrize("argv, message", [
    (["render", "--size", "8x8"], "--size 8x8 is below 16x16 pixels, too small to show the leg; "
                                  "use a larger --size"),
    (["report", "--clip-size", "8x8"], "use a larger --clip-size"),
])
def test_a_clip_too_small_is_told_to_grow(tmp_path, capsys, argv, message):
    line = _one_line(capsys, [*argv, "--out", str(tmp_path / ("c.mp4" if argv[0] == "render"
                                                              else "r"))])
    assert message in line and "smaller" not in line


def test_a_failed_run_of_default_numbers_names_a_fix():
    plan = mtc_mujoco.make_plan("free", "bondgraph", muscle_model="hill")
    text = failed_run_message(plan, RuntimeError("step size below the doubles' spacing"))
    assert "run muscle_model hill on another <engine>, or rerun with --debug and report it" in text
    plain = failed_run_message(mtc_mujoco.make_plan(), RuntimeError("x"))
    assert "rerun with --debug and report it" in plain


def test_a_fault_outside_the_package_is_not_blamed_on_the_values():
    def fail(error):
        try:
            raise error
        except Exception as raised:  # noqa: BLE001 - the error as the command line sees it
            return error_report(raised, {}, "simulate")

    code, line = fail(ImportError("libosimCommon.so: cannot open shared object file"))
    assert code == 1 and "no value you set causes that" in line and "far from" not in line
    with np.errstate(all="raise"):
        try:
            np.float64(1e308) * 10.0
        except FloatingPointError as raised:
            code, line = error_report(raised, {}, "simulate")
    assert code == 1 and "values far from their defaults" in line


def test_an_opensim_that_fails_to_import_is_named_in_one_line(tmp_path):
    # an OpenSim package found on the path whose libraries do not load (what a broken install
    # or a library of another version gives): a process boundary, since the module is found
    # on its own path
    shadow = tmp_path / "site" / "opensim"
    shadow.mkdir(parents=True)
    (shadow / "__init__.py").write_text(
        "raise ImportError('libosimCommon.so: cannot open shared object file')\n")
    env = {"PYTHONPATH": str(tmp_path / "site"), "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-m", "mtc_mujoco", "simulate", "--engine",
                           "opensim"], capture_output=True, text=True, env=env, timeout=300)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 1 and len(lines) == 1, lines
    assert "OpenSim is installed but fails to import (libosimCommon.so" in lines[0]
    assert "pip install --force-reinstall opensim" in lines[0]
