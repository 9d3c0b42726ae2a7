"""GL faults never break what does not draw; renderers refuse an unusable MUJOCO_GL in one line;
both headless backends render a real clip, each in its own process (MUJOCO_GL is read once, at
mujoco's first import)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from PIL import Image

from mtc_mujoco.outputs import gl


def cli(*args, env_gl: str | None, cwd=None):
    env = dict(os.environ)
    env.pop("MUJOCO_GL", None)
    if env_gl is not None:
        env["MUJOCO_GL"] = env_gl
    return subprocess.run(
        [sys.executable, "-m", "mtc_mujoco", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=300,
    )


@pytest.mark.parametrize("value", ["bogus", "disable"])
def test_help_works_whatever_mujoco_gl_holds(value):
    out = cli("--help", env_gl=value)
    assert out.returncode == 0, out.stderr
    assert "simulate" in out.stdout


def test_bond_graph_run_works_with_a_bogus_mujoco_gl(tmp_path):
    # A 1 ms sample keeps the bond graph's run short; its peak is still 2599.9 N.
    out = cli(
        "simulate",
        "--engine",
        "bondgraph",
        "--timestep",
        "0.001",
        "--out",
        str(tmp_path),
        env_gl="bogus",
    )
    assert out.returncode == 0, out.stderr
    assert "2599.9" in out.stdout
    assert "Traceback" not in out.stderr
    # The command line imports mujoco for every command (to quiet its warnings), and
    # `import mujoco` raises for an unknown MUJOCO_GL: nothing draws here, so it was unset.
    assert "ignoring MUJOCO_GL" in out.stderr


@pytest.mark.parametrize(
    ("value", "package"),
    [("bogus", "libosmesa6"), ("disable", "libegl1")],
)
def test_render_refuses_an_unusable_mujoco_gl_in_one_line(tmp_path, value, package):
    out = cli("render", "--out", str(tmp_path / "clip.gif"), env_gl=value)
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "MUJOCO_GL" in lines[0] and package in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_gl_fault_names_the_variable_and_the_package():
    assert gl.gl_fault("bogus").startswith("MUJOCO_GL='bogus' is not a GL backend")
    assert gl.gl_fault("disable", drawing=False) is None
    # .ci/run installs libosmesa6, so CI sees None; elsewhere the one line names the package.
    for backend, package in (("egl", "libegl1"), ("osmesa", "libosmesa6")):
        fault = gl.gl_fault(backend)
        assert fault is None or (
            fault.startswith(f"MUJOCO_GL={backend} needs") and f"apt-get install {package}" in fault
        )


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_each_backend_renders_a_default_length_clip_in_its_own_process(
    tmp_path, backend, mujoco_free_run
):
    from mtc_mujoco.outputs.rendering import MIN_CLIP_S, plan_frames

    fault = gl.gl_fault(backend)
    if fault is not None:  # .ci/run installs both; elsewhere say what is missing
        pytest.skip(fault)
    out_file = tmp_path / f"clip_{backend}.gif"
    fps = 1.0  # 4 tiny frames keep it fast (software GL); the length in seconds is the default
    out = cli(
        *("render", "--scenario", "free", "--size", "48x32", "--fps", f"{fps:g}"),
        *("--no-overlay", "--out", str(out_file)),
        env_gl=backend,
    )
    assert out.returncode == 0, out.stderr
    expected, slowmo = plan_frames(mujoco_free_run.summary["duration_s"], fps)
    assert slowmo == 14.0  # 3 s / 0.224 s, rounded up
    with Image.open(out_file) as clip:
        assert clip.n_frames == len(expected)
        assert clip.n_frames / fps >= MIN_CLIP_S
        assert clip.size == (48, 32)
        colours = clip.convert("RGB").getcolors(maxcolors=48 * 32)
        assert colours is None or len(colours) > 5  # not a blank frame
