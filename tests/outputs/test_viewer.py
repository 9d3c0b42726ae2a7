"""The viewer-ready model and `mtc-mujoco view`: the raw scene steps 10 s without a warning, the
hinge limit never acts on a run, the live run follows the batch run, and the viewer opens a real
window under Xvfb (which the test starts on a free display) and closes at the end."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START
from mtc_mujoco.engines.mujoco.mjcf_files import scene_xml
from mtc_mujoco.engines.mujoco.model import build_model
from mtc_mujoco.engines.registry import make_plan
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.outputs.viewer import LiveRun, check_slowdown


@pytest.mark.parametrize("ctrl_name", ["zero", "full"])
def test_raw_scene_steps_ten_seconds_without_a_warning(ctrl_name):
    # What `python -m mujoco.viewer --mjcf mjcf/scene.xml` runs: the XML as written, from its
    # default pose, with the actuator slider at either end of its range.
    model = mujoco.MjModel.from_xml_path(str(scene_xml()))
    low, high = model.actuator_ctrlrange[0]
    assert (low, high) == (0.0, 2600.0)  # newtons: Eq. 1's span
    data = mujoco.MjData(model)
    data.ctrl[0] = low if ctrl_name == "zero" else high
    steps = int(round(10.0 / model.opt.timestep))
    for _ in range(steps):
        mujoco.mj_step(model, data)
    assert data.time == pytest.approx(10.0, abs=model.opt.timestep / 2)
    assert sum(w.number for w in data.warning) == 0
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    # The hinge stays in its range but for the soft limit's give (< 0.01 rad: the 40 kg body
    # resting on the dorsiflexion stop with no muscle force pushed 0.37 rad through MuJoCo's
    # default limit softness).
    lower, upper = model.jnt_range[model.joint("toe_hinge").id]
    assert lower - 0.01 < data.qpos[0] < upper + 0.01


@pytest.mark.parametrize(
    "overrides", [{}, COUNTER_MOVEMENT_START], ids=["from_rest", "counter_movement"]
)
def test_hinge_limit_never_acts_on_a_free_run(overrides):
    # MuJoCo activates a joint limit only where the joint lies beyond its range (margin 0);
    # every step of a free run starts inside it, so the limit adds no force and every result is
    # that of the unlimited hinge.
    result = simulate("free", "mujoco", **overrides)
    model = build_model("free", **overrides)
    lower, upper = model.jnt_range[model.joint("toe_hinge").id]
    angle = result.timeseries["foot_angle_rad"]
    assert lower < angle.min() and angle.max() < upper
    assert model.jnt_limited[model.joint("toe_hinge").id]


@pytest.mark.parametrize("scenario", ["free", "paper"])
def test_live_run_follows_the_batch_run(scenario, mujoco_run, mujoco_free_run):
    batch = mujoco_free_run if scenario == "free" else mujoco_run
    run = LiveRun(make_plan(scenario, "mujoco"))
    while run.step():
        pass
    if scenario == "free":
        assert run.reason == batch.summary["takeoff_reason"] == "plantarflexion_limit"
        expected = batch.summary["takeoff_time_s"]
    else:
        assert run.reason == "end of run"
        expected = batch.summary["duration_s"]
    # To rounding of the accumulated clock: the same steps under the same controls.
    np.testing.assert_allclose(run.end_time_s, expected, rtol=0, atol=1e-9)
    assert run.steps == len(batch.timeseries["time_s"]) - (scenario == "paper")


def test_speed_factor_is_checked():
    assert check_slowdown(10) == 10.0
    for bad in (0, -1, float("nan"), 1e6):
        with pytest.raises(ValueError, match="^slowdown "):  # the API's name (the CLI's --speed)
            check_slowdown(bad)


@pytest.fixture(scope="module")
def xvfb_display():
    """A virtual display on a free number (Xvfb picks it and reports it through -displayfd)."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb; .ci/run installs it)")
    read_fd, write_fd = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "800x600x24", "-nolisten", "tcp"],
        pass_fds=(write_fd,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write_fd)
    with os.fdopen(read_fd) as pipe:
        number = pipe.readline().strip()
    if not number:
        server.kill()
        pytest.skip("Xvfb did not start")
    yield f":{number}"
    server.terminate()
    server.wait(timeout=10)


def test_viewer_runs_the_free_scenario_in_a_window_and_closes_at_take_off(xvfb_display):
    env = dict(os.environ, DISPLAY=xvfb_display)
    env.pop("MUJOCO_GL", None)
    out = subprocess.run(
        [sys.executable, "-m", "mtc_mujoco", "view", "--scenario", "free", "--speed", "1"]
        + ["--close-at-end"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "free scenario: plantarflexion_limit at t = 0.2240 s" in out.stdout


def test_viewer_without_a_display_is_refused_in_one_line():
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    out = subprocess.run(
        [sys.executable, "-m", "mtc_mujoco", "view", "--close-at-end"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "DISPLAY" in lines[0] and "xvfb" in lines[0], out.stderr


def _unreachable_display() -> str:
    """A display number no X server listens on (no socket in /tmp/.X11-unix, and no TCP)."""
    for number in range(987, 1100):
        if not os.path.exists(f"/tmp/.X11-unix/X{number}") and not os.path.exists(
            f"/tmp/.X{number}-lock"
        ):
            return f":{number}"
    pytest.skip("no free display number")


def test_view_with_an_unreachable_display_is_refused_in_one_line_without_glfw():
    # DISPLAY set, nothing answering there: GLFW would print its own warning and MuJoCo's viewer
    # then stop in its window thread; the check asks libX11 first.
    display = _unreachable_display()
    env = dict(os.environ, DISPLAY=display)
    env.pop("MUJOCO_GL", None)
    env.pop("WAYLAND_DISPLAY", None)
    out = subprocess.run(
        [sys.executable, "-m", "mtc_mujoco", "view", "--close-at-end"],
        capture_output=True, text=True, env=env, timeout=120,
    )
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert f"no display is reachable at DISPLAY={display}" in lines[0] and "xvfb-run" in lines[0]
    assert "GLFW" not in out.stderr


@pytest.mark.slow
def test_a_clip_draws_headless_when_the_display_is_unreachable(tmp_path):
    # Unset, MUJOCO_GL picks EGL or OSMesa and GLFW is never started; set to glfw, which draws
    # through a display, it falls back to them with one log line. Neither prints GLFW's warning.
    display = _unreachable_display()
    for gl, log_lines in ((None, 0), ("glfw", 1)):
        env = dict(os.environ, DISPLAY=display)
        env.pop("MUJOCO_GL", None)
        if gl is not None:
            env["MUJOCO_GL"] = gl
        # (a file name without "glfw": the progress lines name the file)
        clip = tmp_path / ("clip_set.gif" if gl else "clip_unset.gif")
        out = subprocess.run(
            [sys.executable, "-m", "mtc_mujoco", "render", "--size", "64x36", "--fps", "5",
             "--out", str(clip)],
            capture_output=True, text=True, env=env, timeout=300,
        )
        assert out.returncode == 0, out.stderr
        assert clip.stat().st_size > 0
        assert "GLFW" not in out.stderr and "glfw" not in out.stderr.replace("MUJOCO_GL=glfw", "")
        # the command's own progress lines ("render ...") aside, the GL fallback's line
        lines = [line for line in out.stderr.strip().splitlines()
                 if not line.startswith("render")]
        assert len(lines) == log_lines, out.stderr
        if log_lines:
            assert f"no display is reachable at DISPLAY={display}" in lines[0]
            assert "drawing headless instead" in lines[0]
