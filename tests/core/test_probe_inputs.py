"""A hostile probe of input files: every file a command reads goes through one reader, which
refuses in one line, within a second, a FIFO, a device, a folder, an oversized file, text that
is not UTF-8 and a CSV cell Python's csv module cannot hold; readers refuse content that is
cut short or out of any leg's range."""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

import mtc_mujoco
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.input_files import MAX_INPUT_BYTES

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from recordings import write_c3d, write_csv  # noqa: E402

RANGE = "--range"  # the option that gives a fitted range, spelled once here


def _hostile(tmp_path: Path, kind: str, suffix: str) -> Path:
    """An input path of ``kind`` with the given suffix."""
    path = tmp_path / f"input{suffix}"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "dev_zero":
        path.symlink_to("/dev/zero")
    elif kind == "folder":
        path.mkdir()
    elif kind == "oversized":  # sparse: its size is stated without a byte written
        with open(path, "wb") as handle:
            handle.truncate(MAX_INPUT_BYTES + 1)
    elif kind == "not_utf8":
        path.write_bytes(b"time_s,muscle_force_N\n0,1300\n0.1,1300\xff\n")
    return path


KINDS = {"fifo": "FIFO", "dev_zero": "character device", "folder": "folder",
         "oversized": "more than the 256 MiB", "not_utf8": "is not UTF-8 text"}


def _refused_fast(capsys, argv: list[str], message: str, code: int = 2) -> None:
    # The refusal comes from a stat and an open, not from reading: a FIFO read would block
    # for ever, so an alarm turns a hang into a failure (not a timing: 60 s is no budget).
    def hung(signum, frame):
        raise AssertionError(f"{argv[0]} blocked reading its input")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(60)
    try:
        assert main(argv) == code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines


def _commands(path: Path, tmp_path: Path) -> dict[str, list[str]]:
    out = str(tmp_path / "out")
    return {
        "simulate --drive": ["simulate", "--engine", "analytic", "--drive", str(path)],
        "render --drive": ["render", "--drive", str(path), "--out", out + ".mp4"],
        "fit --data": ["fit", "--data", str(path), "--output", "toe_reaction_force_N",
                       RANGE, "force_amplitude_N=1000:1600", "--out", out],
        "estimate --data": ["estimate", "--data", str(path), "--out", out],
    }


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("command", ["simulate --drive", "render --drive", "fit --data",
                                     "estimate --data"])
def test_a_hostile_input_file_is_refused_in_one_line_without_reading_it(tmp_path, capsys, kind,
                                                                     command):
    path = _hostile(tmp_path, kind, ".csv")
    _refused_fast(capsys, _commands(path, tmp_path)[command], KINDS[kind])
    assert not (tmp_path / "out").exists() and not (tmp_path / "out.mp4").exists()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("suffix", [".csv", ".sto", ".mot", ".c3d"])
def test_the_api_readers_refuse_a_hostile_input_file(tmp_path, kind, suffix):
    path = _hostile(tmp_path, kind, suffix)
    if kind == "not_utf8" and suffix == ".c3d":
        pytest.skip("a C3D is binary")
    with pytest.raises(ArgumentError, match=KINDS[kind]):
        mtc_mujoco.read_measurement(path)
    if suffix != ".c3d":
        with pytest.raises(ArgumentError, match=KINDS[kind]):
            mtc_mujoco.read_drive(path)


@pytest.mark.parametrize("kind", ["fifo", "dev_zero", "oversized"])
def test_load_refuses_a_hostile_run_file(tmp_path, kind):
    out = tmp_path / "run"
    mtc_mujoco.simulate(engine="analytic", timestep_s=1e-3).write(out)
    (out / "timeseries.csv").unlink()
    os.replace(_hostile(tmp_path, kind, ".csv"), out / "timeseries.csv")
    with pytest.raises(ArgumentError, match=KINDS[kind]):
        mtc_mujoco.load(out)


def test_a_csv_cell_over_the_csv_field_limit_is_refused_naming_its_line(tmp_path, capsys):
    path = tmp_path / "drive.csv"
    path.write_text("time_s,muscle_force_N\n0,1300\n0.1," + "1" * 200_000 + "\n")
    _refused_fast(capsys, ["simulate", "--engine", "analytic", "--drive", str(path)],
                  "line 3 cannot be read as CSV (field larger than field limit")
    data = tmp_path / "plate.csv"
    data.write_text("time_s,vertical_force_N\n0,400\n0.1," + "4" * 200_000 + "\n")
    with pytest.raises(ArgumentError, match="line 3 cannot be read as CSV"):
        mtc_mujoco.read_measurement(data)


def test_a_c3d_cut_short_is_refused(tmp_path):
    pytest.importorskip("ezc3d")
    whole = write_c3d(tmp_path / "whole.c3d", 1000.0, 400.0 + np.arange(600.0))
    assert mtc_mujoco.read_measurement(whole).samples == 600
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(whole.read_bytes()[:3000])
    with pytest.raises(ArgumentError, match="holds 36 of the 600 frames its header states"):
        mtc_mujoco.read_measurement(cut)


def test_a_c3d_whose_used_platforms_exceed_its_type_list_is_refused(tmp_path, capsys):
    pytest.importorskip("ezc3d")
    import ezc3d

    path = write_c3d(tmp_path / "trial.c3d", 1000.0, 400.0 + np.arange(600.0))
    c3d = ezc3d.c3d(str(path))
    c3d["parameters"]["FORCE_PLATFORM"]["USED"]["value"] = np.array([3])
    c3d.write(str(path))
    args = ["fit", "--data", str(path), "--platform", "2", "--output", "toe_reaction_force_N",
            RANGE, "force_amplitude_N=1000:1600", "--out", str(tmp_path / "f")]
    _refused_fast(capsys, args, "FORCE_PLATFORM:USED is 3 but its TYPE lists 1 platform(s)")


def test_data_near_the_doubles_limit_is_refused_when_read(tmp_path, capsys):
    t = np.linspace(0.0, 0.5, 51)
    path = write_csv(tmp_path / "plate.csv", t, {"vertical_force_N": np.full(51, 1e303)})
    with pytest.raises(ArgumentError, match="beyond the 4e.11 N any recording of a leg holds"):
        mtc_mujoco.read_measurement(path)
    args = ["fit", "--data", str(path), "--output", "toe_reaction_force_N",
            RANGE, "force_amplitude_N=1000:1600", "--out", str(tmp_path / "f")]
    _refused_fast(capsys, args, "beyond the 4e+11 N")


def test_a_drive_table_near_the_doubles_limit_is_blamed_on_the_table(tmp_path, capsys):
    t = np.linspace(0.0, 0.5, 51)
    path = write_csv(tmp_path / "drive.csv", t, {"muscle_force_N": np.full(51, 1e303)})
    _refused_fast(capsys, ["simulate", "--engine", "analytic", "--drive", str(path)],
                  "muscle_force_N at t = 0 s is 1e+303, outside [0, 2.6e+12]")
    path = write_csv(tmp_path / "drive.csv", t, {"muscle_force_N": np.full(51, 1e11)})
    with pytest.raises(ArgumentError, match="starts at 1e.11 N, which stretches the tendon"):
        mtc_mujoco.simulate(engine="analytic", drive=path)


def test_a_nan_is_named_as_a_number_not_a_numpy_repr(tmp_path):
    path = tmp_path / "plate.csv"
    path.write_text("time_s,vertical_force_N\n0,400\n0.1,nan\n0.2,400\n")
    with pytest.raises(ArgumentError, match=r"holds nan at sample 2") as caught:
        mtc_mujoco.read_measurement(path)
    assert "np." not in str(caught.value)


def test_a_unit_the_package_does_not_know_is_named_as_a_unit(tmp_path):
    path = tmp_path / "plate.csv"
    path.write_text("time_s,vertical_force_lbs\n0,90\n0.1,90\n")
    with pytest.raises(ArgumentError, match=r"'lbs' is not a unit the package knows.*lbf"):
        mtc_mujoco.read_measurement(path)
