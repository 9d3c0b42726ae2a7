"""The options of a clip (`rendering.render_clip`) and of the live viewer (`viewer.view`), each
in one place with its defaults. The command line builds its options from these fields
(`cli.grammar`), so this module imports nothing heavy."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mtc_mujoco.core.options import Options, option
from mtc_mujoco.outputs.defaults import DEFAULT_FPS, DEFAULT_SLOWDOWN, MIN_CLIP_S


@dataclass(frozen=True, kw_only=True)
class ClipOptions(Options):
    """What a clip shows and where it goes: camera, frame rate, size, slow motion, overlay,
    file (checked, with the run's scenario, by `rendering.check_options`)."""

    what = "clip's options"

    camera: str = option("side", "camera in mjcf/scene.xml")
    fps: float = option(DEFAULT_FPS, "frames per second of the clip")
    size: str | tuple[int, int] = option(
        "640x360", "WIDTHxHEIGHT in pixels (in Python also a (width, height) pair)")
    slowmo: float | None = option(
        None, "play FACTOR times slower (default: the smallest whole factor that makes the "
        f"clip last at least {MIN_CLIP_S:g} s: 6 for the paper run, 14 for the free one)")
    overlay: bool = option(True, "the text and the inset over the clip")
    out: Path | None = option(None, "FILE.mp4 or FILE.gif (default "
                              "renders/clip_<scenario>.mp4)")


@dataclass(frozen=True, kw_only=True)
class ViewOptions(Options):
    """How the live viewer runs: slowed down against the wall clock, and whether the window
    closes when the run ends."""

    what = "viewer's options"

    slowdown: float = option(
        DEFAULT_SLOWDOWN, f"run FACTOR times slower than real time (default "
        f"{DEFAULT_SLOWDOWN:g}: the paper run lasts 5.7 s, the free push 2.2 s)", flag="--speed",
        metavar="FACTOR")
    close_at_end: bool = option(False, "close the window when it ends")
