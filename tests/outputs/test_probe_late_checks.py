"""A hostile probe of late checks: what a command cannot write is refused before its work (a
folder at a sweep plot's name, a file system without room for the main job), and an upper-case
clip suffix is honoured."""

from __future__ import annotations

import subprocess
import time

import pytest

import mtc_mujoco
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.transactions import OutputSet

GRID = "--grid"  # the option that sweeps a field, spelled once here


def test_a_folder_at_a_sweep_plot_s_name_is_refused_before_the_sweep(tmp_path, capsys):
    out = tmp_path / "s"
    (out / "sweep_tendon_force_peak_N.png").mkdir(parents=True)
    assert main(["sweep", "--engine", "analytic", GRID, "force_amplitude_N=1000,1200",
                 "--out", str(out)]) == 2
    assert "sweep_tendon_force_peak_N.png is a folder where a result file goes" in (
        capsys.readouterr().err)
    assert sorted(p.name for p in out.iterdir()) == ["sweep_tendon_force_peak_N.png"]  # no run
    with pytest.raises(ArgumentError, match="is a folder where a result file goes"):
        mtc_mujoco.sweep("paper", "analytic", [("force_amplitude_N", [1000.0, 1200.0])], out)


@pytest.fixture
def small_mount(tmp_path):
    """A 1 MiB file system (tmpfs), where mounting is allowed (root in a container)."""
    folder = tmp_path / "small"
    folder.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "none", str(folder)],
                          capture_output=True)
    if done.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    yield folder
    subprocess.run(["umount", str(folder)], check=False)


def test_a_file_system_without_room_for_the_main_job_is_refused_before_its_runs(
        small_mount, capsys):
    start = time.perf_counter()
    assert main(["reproduce", "--out", str(small_mount)]) == 2
    line = capsys.readouterr().err.strip()
    assert "has 1 MiB free, less than the 16 MiB the command writes there" in line
    assert time.perf_counter() - start < 60  # no run: the main job takes minutes
    assert list(small_mount.iterdir()) == []
    with pytest.raises(ArgumentError, match="has 1 MiB free"):
        OutputSet(small_mount, ["a.bin"], size_bytes=2**20)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["c.GIF", "c.Mp4"])
def test_an_upper_case_clip_suffix_is_honoured(tmp_path, capsys, name):
    out = tmp_path / name
    assert main(["render", "--out", str(out), "--size", "160x120", "--fps", "10"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]
    head = out.read_bytes()[:12]
    assert head.startswith(b"GIF89a") if name.endswith("GIF") else b"ftyp" in head
