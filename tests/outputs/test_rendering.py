"""Offscreen rendering of the MuJoCo model: real MuJoCo, a real GL context, real files.

Tests that need OpenGL skip only when no context can be created (EGL or OSMesa), with the reason.
"""

from __future__ import annotations

import numpy as np
import pytest

from mtc_mujoco.cli import build_parser
from mtc_mujoco.outputs import render_bench, rendering

SMALL = (160, 90)  # small frames keep the module's runtime to a few seconds


@pytest.fixture(scope="module")
def gl_backend():
    try:
        return rendering.check_gl()  # probes a context in a subprocess
    except rendering.GLUnavailable as error:
        pytest.skip(f"no OpenGL context can be created: {error}")


@pytest.fixture(scope="module")
def paper_frames(gl_backend, mujoco_run):
    options = rendering.check_options("paper", size=SMALL, fps=10, overlay=False)
    try:
        return rendering.render_frames(mujoco_run, options)
    except rendering.GLUnavailable as error:
        pytest.skip(f"no OpenGL context can be created: {error}")


def _parse(argv):
    return build_parser().parse_args(argv)


def test_frame_times_cover_the_run_at_the_clip_rate():
    t = rendering.frame_times(0.5712, fps=30, slowmo=1)
    # 1/30 s apart from 0 to the last frame time not beyond the end: floor(0.5712 * 30) + 1 = 18.
    assert len(t) == 18
    np.testing.assert_allclose(np.diff(t), 1 / 30, rtol=1e-12)  # round-off only
    # --slowmo 4 plays four times slower: four times the frames over the same run.
    assert len(rendering.frame_times(0.5712, fps=30, slowmo=4)) == 69


def test_tendon_colour_follows_force():
    low, high = rendering.tendon_rgba(0.0), rendering.tendon_rgba(2600.0)
    assert not np.allclose(low, high)
    np.testing.assert_array_equal(rendering.tendon_rgba(5000.0), high)  # clipped at the top


def test_rendered_frame_is_not_blank(paper_frames):
    frames, _ = paper_frames
    assert frames[0].shape == (SMALL[1], SMALL[0], 3) and frames[0].dtype == np.uint8
    # A blank (single-colour) frame has std 0; the sky, floor and limb give ~30 levels. 10 leaves
    # room for lighting changes while catching an empty or all-black render.
    for frame in frames:
        assert float(frame.std()) > 10.0


def test_frames_change_over_the_run(paper_frames):
    frames, times = paper_frames
    # The tendon's colour and width follow the force, 1300 N at t = 0 and ~2600 N at the peak.
    peak = int(np.argmin(np.abs(times - 0.2856)))
    diff = np.abs(frames[0].astype(int) - frames[peak].astype(int)).max(axis=2)
    # At least a handful of pixels (the tendon is ~3 px wide here) change by > 30 of 255 levels;
    # video noise is absent (these are raw renders), so 5 px is a safe floor.
    assert int(np.count_nonzero(diff > 30)) >= 5


@pytest.mark.parametrize("extension", [".mp4", ".gif"])
def test_clip_decodes_with_the_expected_frame_count(gl_backend, mujoco_run, tmp_path, extension):
    import imageio_ffmpeg

    out = tmp_path / f"clip{extension}"
    path = rendering.render_clip(result=mujoco_run, out=out, size=SMALL, fps=10, slowmo=1)
    assert path == out and out.stat().st_size > 1000
    expected = len(rendering.frame_times(mujoco_run.summary["duration_s"], 10, 1))
    # Exact: every rendered frame is written as one frame at the clip's own rate.
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert frames == expected
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert tuple(meta["size"]) == SMALL
    first = np.frombuffer(next(reader), np.uint8).reshape(SMALL[1], SMALL[0], 3)
    assert float(first.std()) > 10.0  # same not-blank floor as the raw frames
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary file left


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--camera", "top"], "unknown camera 'top'; choose one of side, ankle_closeup"),
        (["--size", "640by360"], "is not WIDTHxHEIGHT"),
        (["--size", "3840x2160"], "1920x1080"),
        (["--size", "641x361"], "even width and height"),
        (["--fps", "0"], "fps 0.0 must be a number from 1"),
        (["--slowmo", "-1"], "slowmo -1.0 must be a number above 0"),
        (["--ext-placeholder"], "use one of .mp4, .gif"),
    ],
)
def test_bad_options_are_refused_before_any_work(tmp_path, argv, message):
    if argv == ["--ext-placeholder"]:
        argv, out = [], tmp_path / "clip.avi"
    else:
        out = tmp_path / "clip.mp4"
    args = _parse(["render", *argv, "--out", str(out)])
    with pytest.raises(ValueError, match=message.replace(".", r"\.")):
        args.handler(args)
    assert list(tmp_path.iterdir()) == []  # no clip, no temporary file


def test_benchmark_reports_frames_per_second_or_why_not(gl_backend):
    row = render_bench.benchmark_fps(
        gl_backend if gl_backend in render_bench.BACKENDS else "egl", 5, SMALL, repeats=1
    )
    if "error" in row:
        pytest.skip(row["error"])
    assert row["fps"] > 0.0 and row["frames"] == 5 and row["frames_written"] == 5
    assert "frames/s" in render_bench.format_bench([row])


@pytest.mark.parametrize(
    ("duration_s", "slowmo"),
    [(0.5712, 6.0), (0.224, 14.0)],  # the paper run (pi/omega) and the free run to take-off
    ids=["paper", "free"],
)
def test_default_clip_lasts_at_least_three_seconds(duration_s, slowmo):
    for fps in (10.0, rendering.DEFAULT_FPS, 60.0):
        times, chosen = rendering.plan_frames(duration_s, fps)
        # 3 s / duration rounded up to a whole factor: 5.25 -> 6, 13.4 -> 14.
        assert chosen == slowmo
        assert len(times) / fps >= rendering.MIN_CLIP_S
        assert chosen - 1 < rendering.MIN_CLIP_S / duration_s  # the smallest such factor
    # --slowmo given: used as it is.
    times, chosen = rendering.plan_frames(duration_s, 30.0, slowmo=1.0)
    assert chosen == 1.0 and len(times) == int(duration_s * 30.0) + 1
