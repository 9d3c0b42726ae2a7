"""The clips that studies ask for, drawn by the outputs layer's renderer and handed down to them.

A study cannot import the renderer (it sits above the studies); its entry takes a `ClipWriter`
and the public entry here gives it MuJoCo's.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from mtc_mujoco.core.results import Result
from mtc_mujoco.studies.optimal import files as optimal_files
from mtc_mujoco.studies.optimal.results import OptimalResult


class ReplayClip:
    """MuJoCo's replay of a run as a clip, with the camera of the run's scenario."""

    def check(self) -> None:
        """Refuse an unusable MUJOCO_GL before any work (`outputs.gl.choose_gl_backend`)."""
        from mtc_mujoco.outputs.gl import choose_gl_backend

        choose_gl_backend()

    def write(self, result: Result, path: Path) -> None:
        """Draw ``result`` into ``path`` (`outputs.rendering.render_clip`)."""
        from mtc_mujoco.outputs.rendering import render_clip

        assert result.plan is not None, "the study hands down a run made from a plan"
        render_clip(result=result, out=path, progress=False, scenario=result.plan.scenario)


@functools.wraps(optimal_files.optimize)
def optimize(*args: Any, **kwargs: Any) -> OptimalResult:
    """`studies.optimal.files.optimize` with MuJoCo's replay clip."""
    kwargs.setdefault("clip_writer", ReplayClip())
    return optimal_files.optimize(*args, **kwargs)
