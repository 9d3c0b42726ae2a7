"""The clip pipeline's parts: the supersampled renderer, the box filter, the background encoder,
the scene's cost settings and the render-bench report. Real MuJoCo, a real GL context, real
ffmpeg; tests that need OpenGL skip only when no context can be created."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from mtc_mujoco.outputs import pipeline, render_bench, rendering

SMALL = (160, 90)


@pytest.fixture(scope="module")
def gl_backend():
    try:
        return rendering.check_gl()
    except rendering.GLUnavailable as error:
        pytest.skip(f"no OpenGL context can be created: {error}")


def test_box_filter_averages_the_area_each_pixel_covers():
    # 6 rendered columns onto 4 (factor 1.5): clip pixel 1 covers rendered [1.5, 3.0), half a
    # pixel of 0 and one of 255 -> 255 * 1 / 1.5 = 170; pixel 0 covers [0, 1.5): all 0.
    raw = np.zeros((3, 6, 3), np.uint8)
    raw[:, 2:] = 255
    out = pipeline.downsample(raw, 4, 2)
    assert out.shape == (2, 4, 3) and out.dtype == np.uint8
    # +-1 level: the filter rounds to uint8.
    np.testing.assert_allclose(out[0, :, 0], [0, 170, 255, 255], atol=1)
    # A frame already at the clip's size is returned as it is.
    assert pipeline.downsample(raw, 6, 3) is raw


def test_supersampled_size_is_the_factor_times_the_clip():
    assert pipeline.supersampled_size(640, 480) == (960, 720)
    assert pipeline.supersampled_size(480, 270) == (720, 405)
    # The largest clip keeps its 1.5x render inside the scene's offscreen buffer.
    _, buffer = rendering.scene_cameras_and_buffer()
    max_w, max_h = rendering.max_clip_size()
    assert (max_w, max_h) == (1920, 1080)
    raw_w, raw_h = pipeline.supersampled_size(max_w, max_h)
    assert raw_w <= buffer[0] and raw_h <= buffer[1]


def test_scene_reader_follows_includes_and_refuses_one_without_a_file(tmp_path):
    (tmp_path / "cameras.xml").write_text(
        '<mujoco><worldbody><camera name="front"/><camera/></worldbody></mujoco>')
    (tmp_path / "scene.xml").write_text(
        '<mujoco><include file="cameras.xml"/>'
        '<visual><global offwidth="800" offheight="600"/></visual></mujoco>')
    # the included file's named cameras (an unnamed one is no choice); the buffer in pixels
    assert rendering.scene_cameras_and_buffer(tmp_path / "scene.xml") == (["front"], (800, 600))
    (tmp_path / "broken.xml").write_text("<mujoco><include/></mujoco>")
    with pytest.raises(rendering.ArgumentError, match="include without a file") as caught:
        rendering.scene_cameras_and_buffer(tmp_path / "broken.xml")
    assert "broken.xml" in str(caught.value) and "\n" not in str(caught.value)


def test_scene_keeps_its_software_rendering_settings(gl_backend):
    # What makes the scene affordable on a software rasteriser (mjcf/scene.xml): no multisampling
    # (the renderer supersamples instead), one shadow-casting light, a 1024 shadow map and no
    # reflective floor. Each one turned back costs 1.5-2x the frame time.
    from mtc_mujoco.engines.mujoco.model import build_model

    model = build_model("paper", scene=True)
    assert model.vis.quality.offsamples == 0
    assert model.vis.quality.shadowsize == 1024
    assert [bool(model.light(i).castshadow) for i in range(model.nlight)] == [True, False]
    assert float(np.max(model.mat_reflectance)) == 0.0


def test_supersampled_renderer_draws_the_clip_size(gl_backend, mujoco_run):
    options = rendering.check_options("paper", size=SMALL, overlay=False)
    plan = rendering.plan_clip(mujoco_run, options)
    with rendering.ClipScene(mujoco_run.plan, SMALL) as scene:
        raw = scene.render_raw(plan, 0, "side")
        frame = scene.renderer.downsample(raw)
        again = scene.renderer.render()  # the same pose, filtered inside the renderer
    assert raw.shape == (135, 240, 3)  # 1.5 x 160 x 90
    assert frame.shape == (SMALL[1], SMALL[0], 3) and frame.dtype == np.uint8
    assert float(frame.std()) > 10.0  # not blank: sky, floor and limb (see test_rendering)
    np.testing.assert_array_equal(frame, again)  # rendering is deterministic
    # The filtered frame is the mean of the render: box filtering keeps every colour's weight.
    # 1 level: each pixel is rounded to uint8 once.
    np.testing.assert_allclose(frame.mean(axis=(0, 1)), raw.mean(axis=(0, 1)), atol=1.0)


def test_a_frame_beyond_the_buffer_is_refused(gl_backend):
    from mtc_mujoco.engines.mujoco.model import build_model

    model = build_model("paper", scene=True)
    with pytest.raises(ValueError, match="beyond the scene's offscreen buffer 2880x1620"):
        pipeline.SupersampledRenderer(model, 2000, 1000)


def test_tendon_colours_are_vectorised_over_frames():
    forces = np.array([0.0, 650.0, 1300.0, 2600.0, 5000.0])
    np.testing.assert_array_equal(
        rendering.tendon_rgba(forces), np.stack([rendering.tendon_rgba(f) for f in forces])
    )


@pytest.mark.parametrize("extension", [".gif", ".mp4"])
def test_streamed_clip_equals_the_frames_written_at_once(
    gl_backend, mujoco_run, tmp_path, extension
):
    # The clip encoded in a background thread while rendering is the file mediapy writes from
    # the same frames in one call: same frames, same order, same encoder settings.
    streamed = rendering.render_clip(
        result=mujoco_run, out=tmp_path / f"streamed{extension}", size=SMALL, fps=10, slowmo=1
    )
    options = rendering.check_options(
        "paper", size=SMALL, fps=10, slowmo=1, out=tmp_path / f"x{extension}"
    )
    frames, _ = rendering.render_frames(mujoco_run, options, progress=False)
    at_once = rendering.write_clip(frames, tmp_path / f"at_once{extension}", 10)
    assert len(frames) == len(rendering.frame_times(mujoco_run.summary["duration_s"], 10, 1))
    assert streamed.read_bytes() == at_once.read_bytes()


def test_encoder_thread_error_reaches_the_caller(tmp_path):
    def finish(index, raw):
        if index == 2:
            raise RuntimeError("overlay failed on frame 2")
        return raw

    frame = np.zeros((32, 32, 3), np.uint8)
    with pytest.raises(RuntimeError, match="overlay failed on frame 2"):
        with pipeline.ClipWriter(tmp_path / "clip.mp4", 10, (32, 32), finish) as writer:
            for _ in range(20):  # more than the queue holds: put must not block on the error
                writer.put(frame)
    assert not [t for t in threading.enumerate() if t.name == "clip-encoder"]


def test_render_bench_prints_each_target_met_or_missed():
    row = {
        "backend": "egl",
        "size": "640x480",
        "render_size": "960x720",
        "fps": 12.0,
        "filter_ms": 6.0,
        "pipeline_fps": 11.4,
        "frames": 60,
        "frames_written": 60,
        "setup_s": 0.5,
        "repeats": 3,
    }
    text = render_bench.format_bench([row], (1.0, 1.5, 2.0), (1.1, 1.5, 2.0))
    # 12 against 15 frames/s: 1 - 12/15 = 20 % short; 11.4 / 12 = 0.95 >= 0.9.
    assert "target >= 15 frames/s: MISSED by 20%" in text
    # What keeps it from the target: 1000/12 = 83.3 ms a frame against 1000/15 = 66.7 ms, of
    # which the filter takes the row's 6.0 ms and the GL render the other 77.3 ms.
    assert "(83.3 ms a frame against 66.7: the GL render and read-back 77.3 ms, the box " in text
    assert "0.95 of the bare renderer; target >= 0.9: met" in text
    assert "load average (1, 5, 15 min) before 1.00 / 1.50 / 2.00, after 1.10" in text
    # 16 frames/s and a pipeline at 0.81 of it (1 - 0.81/0.9 = 10 % short).
    fast = dict(row, fps=16.0, pipeline_fps=12.96)
    text = render_bench.format_bench([fast])
    assert "target >= 15 frames/s: met" in text and "MISSED by 10%" in text
    # The frames/s target is the at 640x480; at another size it is not judged.
    other = render_bench.format_bench([dict(row, size="320x240")])
    assert "not judged at 320x240" in other


def test_render_bench_refuses_too_few_frames():
    with pytest.raises(ValueError, match="at least 2"):
        render_bench.benchmark_fps("egl", 1)
