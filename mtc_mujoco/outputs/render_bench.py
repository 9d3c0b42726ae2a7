"""`render-bench`: offscreen frames per second of the scene per GL backend, and of the whole clip
pipeline on the same frames, against the rendering targets.

Each backend is measured in its own process (MuJoCo reads ``MUJOCO_GL`` once, at its import).
In it, the paper run's frames are drawn from one renderer, alternately

- bare: pose, render (at 1.5 x the size) and box-filter each frame, as `render_frames` does;
- the whole clip pipeline (`stream_clip`): the same, plus the overlay and the h264 encode of
  an .mp4, from the encoder's start to the finished file;

`repeats` times each; each rate is the best of its repeats, so that other work on the shared
cores, which only ever slows a run down, weighs on both figures alike.

Targets: the bare renderer >= 15 frames/s at 640x480, and the pipeline >= 0.9
x the bare rate. The machine's load average is printed beside them: other work on the cores
slows the figures.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from mtc_mujoco.core.validation import ArgumentError, check_count
from mtc_mujoco.outputs.gl import BACKENDS, probe_backend

if TYPE_CHECKING:  # imported where measured, in the process whose MUJOCO_GL is chosen
    from mtc_mujoco.outputs.rendering import ClipPlan, ClipScene

BENCH_SIZE = (640, 480)  # the size; `render-bench --size` measures another
RENDER_TARGET_FPS = 15.0  # bare frames/s at BENCH_SIZE, at least
PIPELINE_TARGET = 0.9  # the clip pipeline's frames/s against the bare renderer's, at least
CLIP_FPS = 30.0  # the benchmark clip's frame rate (its slow motion sets the frame count)

_SCRIPT = """
import json, os, sys
os.environ['MUJOCO_GL'] = sys.argv[1]
from mtc_mujoco.outputs.render_bench import measure
row = measure((int(sys.argv[2]), int(sys.argv[3])), int(sys.argv[4]), repeats=int(sys.argv[5]))
print("BENCH " + json.dumps(row))
"""


def measure(
    size: tuple[int, int] = BENCH_SIZE, frames: int = 60, camera: str = "side", repeats: int = 3
) -> dict:
    """Frames/s [1/s] of the bare renderer and of the clip pipeline in this process (run it
    where MUJOCO_GL is already chosen), on `frames` frames of the paper run, each the best of
    `repeats` alternating runs.

    Returns {"fps", "filter_ms" (the box filter's share of a bare frame [ms]), "pipeline_fps",
    "frames", "frames_written", "repeats", "setup_s", "render_size"}.
    """
    from mtc_mujoco.engines.simulate import simulate
    from mtc_mujoco.outputs.rendering import (
        ClipScene,
        check_options,
        plan_clip,
        stream_clip,
    )

    check_count("frames", frames, 2)
    check_count("repeats", repeats, 1)
    result = simulate("paper", "mujoco")
    assert result.plan is not None, "simulate returns the plan it ran"
    times = result.timeseries["time_s"]
    duration_s = float(times[-1] - times[0])
    # floor(duration * fps * slowmo) + 1 = frames (frame_times allows the round-off).
    slowmo = (frames - 1) / (CLIP_FPS * duration_s)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mp4"
        options = check_options("paper", camera=camera, fps=CLIP_FPS, size=size, slowmo=slowmo,
                                out=out, overlay=True)
        plan = plan_clip(result, options)
        count = len(plan.times_s)
        start = time.perf_counter()
        with ClipScene(result.plan, options.size) as scene:
            setup_s = time.perf_counter() - start
            scene.render_raw(plan, 0, camera)  # warm-up: the first frame compiles shaders
            bare_s, pipeline_s = [], []
            for _ in range(repeats):
                bare_s.append(_time_bare(scene, plan, camera))
                start = time.perf_counter()
                written = stream_clip(scene, plan, options, out, progress=False)
                pipeline_s.append(time.perf_counter() - start)
            render_size = (scene.renderer.raw_width, scene.renderer.raw_height)
    return {
        "fps": count / min(bare_s)[0],
        "filter_ms": 1e3 * min(bare_s)[1] / count,
        "pipeline_fps": count / min(pipeline_s),
        "frames": count,
        "frames_written": written,
        "repeats": repeats,
        "setup_s": setup_s,
        "render_size": f"{render_size[0]}x{render_size[1]}",
    }


def _time_bare(scene: ClipScene, plan: ClipPlan, camera: str) -> tuple[float, float]:
    """(wall time [s] of rendering all of the plan's frames bare, of which the box filter [s])."""
    filter_s, start = 0.0, time.perf_counter()
    for k in range(len(plan.times_s)):
        raw = scene.render_raw(plan, k, camera)
        mark = time.perf_counter()
        scene.renderer.downsample(raw)
        filter_s += time.perf_counter() - mark
    return time.perf_counter() - start, filter_s


def benchmark_fps(
    backend: str, frames: int = 60, size: tuple[int, int] = BENCH_SIZE, repeats: int = 3
) -> dict:
    """`measure` for one backend, in its own process.

    Returns {"backend", "size", "fps", "pipeline_fps", ...} or {"backend", "error"}.
    """
    if backend not in BACKENDS:
        raise ArgumentError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    check_count("frames", frames, 2)
    check_count("repeats", repeats, 1)
    reason = probe_backend(backend)
    if reason is not None:
        return {"backend": backend, "error": reason}
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    proc = subprocess.run(
        [sys.executable, "-c", _SCRIPT, backend, *map(str, (*size, frames, repeats))],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines() or [f"exit {proc.returncode}"]
        return {"backend": backend, "error": f"{backend}: {lines[-1]}"}
    # OSMesa's PyOpenGL may print its own lines; the result is the one marked BENCH.
    marked = [line for line in proc.stdout.splitlines() if line.startswith("BENCH ")]
    if not marked:
        return {"backend": backend, "error": f"{backend}: no result printed"}
    out = json.loads(marked[-1].removeprefix("BENCH "))
    return {"backend": backend, "size": f"{size[0]}x{size[1]}", **out}


def _verdict(value: float, target: float) -> str:
    return "met" if value >= target else f"MISSED by {1 - value / target:.0%}"


def _row_lines(row: dict) -> list[str]:
    if "error" in row:
        return [f"{row['backend']:7} skipped: {row['error']}"]
    fps, ratio = row["fps"], row["pipeline_fps"] / row["fps"]
    size = row["size"]
    on_target = size == f"{BENCH_SIZE[0]}x{BENCH_SIZE[1]}"
    frame_ms, filter_ms = 1e3 / fps, row["filter_ms"]
    target = (
        f"target >= {RENDER_TARGET_FPS:g} frames/s: {_verdict(fps, RENDER_TARGET_FPS)}"
        + (
            ""
            if fps >= RENDER_TARGET_FPS
            else f" ({frame_ms:.1f} ms a frame against {1e3 / RENDER_TARGET_FPS:.1f}: the GL "
            f"render and read-back {frame_ms - filter_ms:.1f} ms, the box filter "
            f"{filter_ms:.1f} ms)"
        )
        if on_target
        else f"the {RENDER_TARGET_FPS:g} frames/s target is set at {BENCH_SIZE[0]}x"
        f"{BENCH_SIZE[1]}, not judged at {size}"
    )
    return [
        f"{row['backend']:7} bare renderer {fps:6.1f} frames/s at {size} (drawn at "
        f"{row['render_size']} and box-filtered; best of {row['repeats']} x {row['frames']} "
        "frames, context set-up "
        f"{row['setup_s']:.2f} s); {target}",
        f"{'':7} clip pipeline {row['pipeline_fps']:6.1f} frames/s (tendon colour, render, "
        f"overlay, h264 encode of {row['frames_written']} frames): {ratio:.2f} of the bare "
        f"renderer; target >= {PIPELINE_TARGET}: {_verdict(ratio, PIPELINE_TARGET)}",
    ]


def format_bench(rows: list[dict], load_before: Sequence[float] | None = None,
                 load_after: Sequence[float] | None = None) -> str:
    """The render benchmark as text: per backend the bare and pipeline frames/s with each
    target met or missed (by how much), and the load average before and after, if given."""
    lines = []
    if load_before is not None:
        after = "" if load_after is None else f", after {_load(load_after)}"
        cores = os.cpu_count()
        lines.append(
            f"machine: {cores} cores; load average (1, 5, 15 min) before {_load(load_before)}"
            f"{after} (above {cores}: other work shared the cores)"
        )
    for row in rows:
        lines += _row_lines(row)
    return "\n".join(lines)


def _load(values: Sequence[float]) -> str:
    return " / ".join(f"{v:.2f}" for v in values)
