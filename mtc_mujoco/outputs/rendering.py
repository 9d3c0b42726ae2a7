"""Offscreen clips of the MuJoCo model: the Achilles tendon coloured by its force, with an overlay.

Each frame is rendered at 1.5 x the clip's size and box-filtered down (anti-aliasing, see
`mtc_mujoco.outputs.pipeline`), and encoded in a background thread while the next one renders.
The OpenGL backend is chosen in `mtc_mujoco.outputs.gl` before anything imports ``mujoco``
(MuJoCo reads ``MUJOCO_GL`` once, at that import); `render_clip` calls it first.

Every option is checked before any simulation or rendering, and the clip is written under a
temporary name beside the target and renamed into place, so a refused or failed run leaves no
partial file.
"""

from __future__ import annotations

import logging
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.files import replacing
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.run_options import SCENARIOS, check_choice
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.validation import ArgumentError, real_number

# mjcf_files, not engines.mujoco.model: that imports mujoco, which fixes the GL backend.
from mtc_mujoco.engines.mujoco.mjcf_files import scene_xml
from mtc_mujoco.outputs.clip_options import ClipOptions
from mtc_mujoco.outputs.defaults import (  # noqa: F401  (re-exported: this API)
    DEFAULT_FPS,
    MIN_CLIP_S,
)
from mtc_mujoco.outputs.gl import (  # noqa: F401  (re-exported: the renderers' GL names)
    BACKENDS,
    GL_FIX,
    GLUnavailable,
    check_gl,
    choose_gl_backend,
    make_renderer,
    probe_backend,
    require_usable,
)
from mtc_mujoco.outputs.overlay import (  # noqa: F401  (re-exported: the tendon's colour scale)
    FORCE_COLOR_MAX_N,
    Overlay,
    tendon_rgba,
)
from mtc_mujoco.outputs.pipeline import (  # noqa: F401  (find_ffmpeg re-exported)
    SUPERSAMPLE,
    ClipWriter,
    SupersampledRenderer,
    find_ffmpeg,
)

log = logging.getLogger(__name__)

EXTENSIONS = (".mp4", ".gif")
MAX_FPS = 240.0
MAX_FRAMES = 5000  # a clip longer than this is refused rather than left to run for an hour
# A default clip lasts at least MIN_CLIP_S on screen (`outputs.defaults`): the paper run
# (0.57 s) and the free run (0.22 s to take-off) are over too fast to watch in real time.

# ----------------------------------------------------------------------------- options


def scene_cameras_and_buffer(scene: Path | None = None) -> tuple[list[str], tuple[int, int]]:
    """Camera names and the offscreen buffer (width, height), read from the MJCF without mujoco."""
    cameras: list[str] = []
    buffer = (640, 480)  # MuJoCo's default offwidth, offheight

    def visit(path: Path) -> None:
        nonlocal buffer
        root = ET.parse(path).getroot()
        for element in root.iter():
            if element.tag == "include":
                visit(path.parent / _include_file(path, element))
            elif element.tag == "camera" and (name := element.get("name")):
                cameras.append(name)
            elif element.tag == "global" and (offwidth := element.get("offwidth")):
                buffer = (int(offwidth), int(element.get("offheight", buffer[1])))

    visit(Path(scene) if scene is not None else scene_xml())
    return cameras, buffer


def _include_file(path: Path, element: ET.Element) -> str:
    """The file an MJCF ``<include>`` names, refused in one line where it names none."""
    name = element.get("file")
    if name is None:
        raise ArgumentError(f"{path}: an MJCF include without a file attribute; name its file")
    return name


def max_clip_size(scene: Path | None = None) -> tuple[int, int]:
    """The largest clip (width, height) [px]: the offscreen buffer over `SUPERSAMPLE` (each
    frame is rendered at 1.5 x its size), 1920x1080 for mjcf/scene.xml."""
    _, (buffer_w, buffer_h) = scene_cameras_and_buffer(scene)
    return math.floor(buffer_w / SUPERSAMPLE), math.floor(buffer_h / SUPERSAMPLE)


def parse_size(text: str, extension: str = ".mp4") -> tuple[int, int]:
    """'WxH' -> (W, H), refused outside 16 px .. `max_clip_size` (and odd sizes for mp4)."""
    max_w, max_h = max_clip_size()
    parts = str(text).lower().split("x")
    pair: tuple[int, int] | None = None
    if len(parts) == 2:
        try:
            pair = int(parts[0]), int(parts[1])
        except ValueError:
            pair = None
    if pair is None:
        raise ArgumentError(
            f"<size> {text!r} is not WIDTHxHEIGHT in pixels; use e.g. <size> 640x360"
        )
    width, height = pair
    if width < 16 or height < 16:
        raise ArgumentError(
            f"<size> {text} is below 16x16 pixels, too small to show the leg; use a larger "
            "<size>, e.g. 640x360"
        )
    if width > max_w or height > max_h:
        raise ArgumentError(
            f"<size> {text} is beyond {max_w}x{max_h} (the scene's offscreen buffer over the "
            f"{SUPERSAMPLE:g}x supersampling); use a smaller <size>"
        )
    if extension == ".mp4" and (width % 2 or height % 2):
        raise ArgumentError(f"<size> {text}: H.264 needs even width and height; use e.g. 640x360")
    return width, height


@dataclass(frozen=True)
class CheckedClip:
    """A clip's options checked for a run's scenario (`check_options`): scenario, camera,
    frame rate [1/s], size [px], slow motion (None: from the run's length, `default_slowmo`),
    file, overlay."""

    scenario: str
    camera: str
    fps: float
    size: tuple[int, int]
    slowmo: float | None
    out: Path
    overlay: bool


def _number_or_nan(name: str, value: object) -> float:
    """A real number as a float (numpy included); NaN for anything else, refused by the range."""
    try:
        return real_number(name, value)
    except ValueError:
        return float("nan")


def check_options(scenario: str = "paper", options: ClipOptions | None = None,
                  **fields: object) -> CheckedClip:
    """The clip's options (a `ClipOptions`, or its fields as keywords) checked for a run of
    ``scenario`` (ArgumentError, one line) before any work is done."""
    check_choice("scenario", scenario, SCENARIOS)
    clip = ClipOptions.make(options, **fields)
    out = Path(clip.out) if clip.out is not None else Path("renders") / f"clip_{scenario}.mp4"
    extension = out.suffix.lower()
    if extension not in EXTENSIONS:
        raise ArgumentError(
            f"<out> {str(out)!r} has extension {out.suffix or '(none)'!r}; "
            f"use one of {', '.join(EXTENSIONS)}"
        )
    cameras, _ = scene_cameras_and_buffer()
    if clip.camera not in cameras:
        raise ArgumentError(f"unknown camera {clip.camera!r}; choose one of {', '.join(cameras)}")
    if not 1 <= _number_or_nan("fps", clip.fps) <= MAX_FPS:
        raise ArgumentError(
            f"<fps> {clip.fps!r} must be a number from 1 to {MAX_FPS:g}; use e.g. <fps> 30"
        )
    slowmo = clip.slowmo
    if slowmo is not None and not 0 < _number_or_nan("slowmo", slowmo) <= 1000:
        raise ArgumentError(
            f"<slowmo> {slowmo!r} must be a number above 0 and at most 1000; e.g. 4"
        )
    size = clip.size if isinstance(clip.size, str) else f"{clip.size[0]}x{clip.size[1]}"
    find_ffmpeg()  # a missing encoder is found before the run, not after it
    return CheckedClip(scenario, clip.camera, float(clip.fps), parse_size(size, extension),
                       None if slowmo is None else float(slowmo), out, clip.overlay)


# ----------------------------------------------------------------------------- frames


def frame_times(duration_s: float, fps: float, slowmo: float) -> np.ndarray:
    """Simulation times of the frames: 1 / (fps * slowmo) apart, from 0 to the run's end."""
    step = 1.0 / (fps * slowmo)
    count = int(math.floor(duration_s / step + 1e-9)) + 1
    if count > MAX_FRAMES:
        raise ArgumentError(
            f"{count} frames (fps {fps:g} x slowmo {slowmo:g}) exceed {MAX_FRAMES}; "
            "use a smaller <fps> or <slowmo>"
        )
    if count < 2:  # a still, not a clip of the run
        raise ArgumentError(
            f"a {duration_s:.4g} s run at {fps:g} frames/s slowed {slowmo:g} times is one "
            "frame; use a larger <slowmo> or <fps>"
        )
    return np.arange(count) * step


def default_slowmo(duration_s: float, min_clip_s: float = MIN_CLIP_S) -> float:
    """The smallest whole slow-motion factor that plays a run of duration_s [s] in at least
    min_clip_s [s]: 6 for the paper run (0.571 s), 14 for the free run (0.224 s to take-off)."""
    if not duration_s > 0:
        raise ArgumentError(f"a run of {duration_s!r} s has nothing to show")
    return float(max(1, math.ceil(min_clip_s / duration_s - 1e-9)))


def plan_frames(
    duration_s: float, fps: float, slowmo: float | None = None
) -> tuple[np.ndarray, float]:
    """(frame times [s of simulation], slow-motion factor) for a clip of a run of duration_s.

    slowmo None chooses `default_slowmo`, so the clip lasts len(times) / fps >= MIN_CLIP_S.
    """
    slowmo = default_slowmo(duration_s) if slowmo is None else float(slowmo)
    return frame_times(duration_s, fps, slowmo), slowmo


def sample(times: np.ndarray, t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Linear interpolation of a (n,) or (n, k) array at times t (every joint is a hinge/slide)."""
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        return np.interp(t, times, values)
    return np.column_stack([np.interp(t, times, values[:, j]) for j in range(values.shape[1])])


@dataclass
class ClipPlan:
    """What each frame of a clip shows, for n frames: simulation times [s] (n,), joint positions
    (n, nq), tendon force [N] and elongation [mm] (n,), tendon colours (n, 4) and
    scales (n,) of the tendon's width; the slow-motion factor, and the overlay (None without
    one)."""

    times_s: np.ndarray
    qpos: np.ndarray
    force_N: np.ndarray
    elongation_mm: np.ndarray
    rgba: np.ndarray
    width_scale: np.ndarray
    slowmo: float
    overlay: Overlay | None

    def finish(self, index: int, frame: np.ndarray) -> np.ndarray:
        """Frame `index` with its overlay drawn (the frame itself without one)."""
        if self.overlay is None:
            return frame
        return self.overlay.draw(
            frame,
            float(self.times_s[index]),
            float(self.force_N[index]),
            float(self.elongation_mm[index]),
        )


def plan_clip(result: Result, options: CheckedClip) -> ClipPlan:
    """The frames of a clip of a MuJoCo run (`simulate(..., "mujoco")`): the run sampled at the
    frame times, the tendon's colour and width from its force (vectorised over the frames)."""
    ts = result.timeseries
    times = ts["time_s"]
    frame_t, slowmo = plan_frames(float(times[-1] - times[0]), options.fps, options.slowmo)
    frame_t = frame_t + times[0]
    force = sample(times, frame_t, ts["tendon_force_N"])
    overlay: Overlay | None = None
    if options.overlay:
        title = f"MuJoCo, {options.scenario} scenario" + (
            f", {slowmo:g}x slower" if slowmo != 1 else ""
        )
        overlay = Overlay(*options.size, times, ts["tendon_force_N"], title)
    return ClipPlan(
        times_s=frame_t,
        qpos=sample(times, frame_t, result.extras["qpos"]),
        force_N=force,
        elongation_mm=sample(times, frame_t, ts["tendon_elongation_m"]) * 1e3,
        rgba=tendon_rgba(force),
        width_scale=1.0 + force / FORCE_COLOR_MAX_N,  # twice as wide at the colour scale's top
        slowmo=slowmo,
        overlay=overlay,
    )


class ClipScene:
    """The scene's model of a run plan (its scenario and parameters, `spec_for(...,
    scene=True)`), posed frame by frame, and its anti-aliased renderer
    (`SupersampledRenderer`, `factor` x the size [px])."""

    def __init__(self, plan: RunPlan, size: tuple[int, int], factor: float = SUPERSAMPLE):
        from mtc_mujoco.engines.mujoco.model import spec_for
        from mtc_mujoco.engines.mujoco.quiet import mujoco

        self._mujoco = mujoco
        self.model = spec_for(plan.params, plan.scenario, scene=True, drive=plan.drive).compile()
        self.data = mujoco.MjData(self.model)
        self.tendon = self.model.tendon("achilles").id
        self.base_width_m = float(self.model.tendon_width[self.tendon])
        self.renderer = SupersampledRenderer(self.model, *size, factor=factor)

    def render_raw(self, plan: ClipPlan, index: int, camera: str) -> np.ndarray:
        """Frame `index` of `plan` from `camera`, as rendered (before filtering)."""
        self.data.qpos[:] = plan.qpos[index]
        self._mujoco.mj_forward(self.model, self.data)
        self.model.tendon_rgba[self.tendon] = plan.rgba[index]
        self.model.tendon_width[self.tendon] = self.base_width_m * plan.width_scale[index]
        self.renderer.update_scene(self.data, camera)
        return self.renderer.render_raw()

    def close(self) -> None:
        """Free the GL context."""
        self.renderer.close()

    def __enter__(self) -> ClipScene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _bar(options: CheckedClip, count: int, progress: bool) -> Iterable[int]:
    """The frame indices, counted on a progress bar (`core.progress`) unless ``progress`` is
    false."""
    from mtc_mujoco.core import progress as shown

    if not progress:
        return range(count)
    return shown.bar(count, f"render {options.out.name}", unit="frame").iterate(range(count))


def render_frames(
    result: Result, options: CheckedClip, progress: bool = True
) -> tuple[list[np.ndarray], np.ndarray]:
    """Frames (uint8, H x W x 3, anti-aliased, with the overlay if asked) at the clip's frame
    times, and those times [s].

    progress: a bar (`core.progress`: a terminal's or a notebook's, lines in a log file)."""
    if result.plan is None:
        raise ArgumentError("<result> must be a MuJoCo run (simulate(..., \"mujoco\"))")
    plan = plan_clip(result, options)
    with ClipScene(result.plan, options.size) as scene:
        frames = [
            plan.finish(k, scene.renderer.downsample(scene.render_raw(plan, k, options.camera)))
            for k in _bar(options, len(plan.times_s), progress)
        ]
    return frames, plan.times_s


def stream_clip(
    scene: ClipScene, plan: ClipPlan, options: CheckedClip, path: Path, progress: bool = True
) -> int:
    """Render every frame of `plan` in this thread while a `ClipWriter` filters, draws the
    overlay and encodes them to `path` in another; returns the number of frames written."""
    downsample = scene.renderer.downsample

    def finish(index: int, raw: np.ndarray) -> np.ndarray:
        return plan.finish(index, downsample(raw))

    with ClipWriter(path, options.fps, options.size, finish) as writer:
        for k in _bar(options, len(plan.times_s), progress):
            writer.put(scene.render_raw(plan, k, options.camera))
    return writer.frames_written


def write_clip(frames: Iterable[np.ndarray], path: Path, fps: float) -> Path:
    """Write finished frames with mediapy (ffmpeg from PATH or imageio-ffmpeg) via a temporary
    name and rename."""
    import mediapy

    mediapy.set_ffmpeg(find_ffmpeg())
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    codec = "gif" if path.suffix.lower() == ".gif" else "h264"
    with replacing(path) as (tmp,):
        encoded = tmp.with_suffix(tmp.suffix.lower())  # mediapy knows ".gif", not ".GIF"
        mediapy.write_video(encoded, frames, fps=fps, codec=codec)
        os.replace(encoded, tmp)
    return path


def render_clip(result: Result | None = None, progress: bool = True, *,
                plan: RunPlan | None = None, spec: RunSpec | None = None,
                options: ClipOptions | None = None, **fields: Any) -> Path:
    """Check the options, run the MuJoCo engine (unless given its result), render, write.

    result: a MuJoCo Result to draw (its own plan's model and scenario); plan: a MuJoCo run
    plan to run and draw; else the run of ``spec`` (a `RunSpec`) and the spec's fields among
    ``fields`` (scenario, params, counter_movement, duration_s, timestep_s, drive and
    Parameters fields, as for `simulate`). ``options`` (a `ClipOptions`, or its fields among
    ``fields``): camera, fps, size ("WxH" or a pair), slowmo (None: slow enough for the clip to
    last at least MIN_CLIP_S = 3 s), out (.mp4 or .gif; default renders/clip_<scenario>.mp4),
    overlay. Returns the clip's path. An unusable MUJOCO_GL is refused in one line
    (GLUnavailable) before any run. Frames are encoded while the next ones render
    (`stream_clip`); the clip appears only when complete.
    """
    mine, run = ClipOptions.split(fields)
    plan = _clip_plan(result, plan, spec, run)
    opts = check_options(plan.scenario, options, **mine)
    choose_gl_backend()
    if result is None:
        from mtc_mujoco.core.progress import stage
        from mtc_mujoco.engines.simulate import run_plan

        with stage(f"MuJoCo, {plan.scenario} scenario"):
            result = run_plan(plan)
    frames = plan_clip(result, opts)
    opts.out.parent.mkdir(parents=True, exist_ok=True)
    with ClipScene(plan, opts.size) as scene, replacing(opts.out) as (tmp,):
        stream_clip(scene, frames, opts, tmp, progress)
    return opts.out


def _clip_plan(result: Result | None, plan: RunPlan | None, spec: RunSpec | None,
               run: dict[str, Any]) -> RunPlan:
    """The MuJoCo plan a clip draws: the result's, the plan given, or the run's (``spec`` and
    ``run``, its fields); ``scenario`` among ``run`` must be the plan's."""
    scenario = run.pop("scenario", None)
    if "engine" in run:
        raise ArgumentError("a clip draws a MuJoCo run; drop <engine>")
    if result is not None:
        if result.plan is None or result.plan.engine != "mujoco" or "qpos" not in result.extras:
            raise ArgumentError("<result> must be a MuJoCo run (simulate(..., \"mujoco\"))")
        if run or plan is not None or spec is not None:
            raise ArgumentError("give <result> or the run's options (or <plan>), not both")
        plan = result.plan
    elif plan is not None and plan.engine != "mujoco":
        raise ArgumentError(f"<plan> is a {plan.engine} plan; a clip draws a MuJoCo run")
    elif plan is not None and (run or spec is not None):
        raise ArgumentError("give <plan> or the run's options, not both")
    if plan is None:
        from mtc_mujoco.engines.registry import make_plan

        given = {} if scenario is None else {"scenario": scenario}
        plan = make_plan(RunSpec.of(spec, "mujoco", **given, **run))
    if scenario is not None and scenario != plan.scenario:
        raise ArgumentError(
            f"<scenario> {scenario!r} is not the run's ({plan.scenario!r}); drop one"
        )
    return plan
