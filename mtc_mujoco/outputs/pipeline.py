"""The per-frame parts of the clip pipeline: an anti-aliased offscreen renderer and an encoder
that runs beside it.

- `SupersampledRenderer` draws each frame at `SUPERSAMPLE` (1.5) times its size with MuJoCo's
  multisampling off (`offsamples="0"` in mjcf/scene.xml) and box-filters it down (each clip
  pixel the mean of the 1.5 x 1.5 rendered pixels it covers, 2.25 samples a pixel). On Mesa's
  software rasteriser (llvmpipe) that costs less than 4x multisampling.
- `ClipWriter` streams frames to ffmpeg (through mediapy) from a background thread: the caller
  renders the next frame while the thread filters, draws the overlay and hands the last one to
  the encoder, a separate ffmpeg process. The file is the same, byte for byte, as
  ``mediapy.write_video`` of the same frames.

Nothing here imports mujoco at import time.
"""

from __future__ import annotations

import os
import queue
import threading
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

import numpy as np

from mtc_mujoco.core.errors import MissingDependency
from mtc_mujoco.core.validation import ArgumentError
from mtc_mujoco.outputs.gl import make_renderer

if TYPE_CHECKING:  # mujoco is imported only once the GL backend is chosen (`outputs.gl`)
    import mujoco

SUPERSAMPLE = 1.5  # rendered pixels per clip pixel, along each axis
QUEUE_FRAMES = 4  # frames waiting for the encoder thread at most (bounded memory)


def find_ffmpeg() -> str:
    """The ffmpeg program on PATH, else the one the imageio-ffmpeg wheel ships."""
    import shutil

    on_path = shutil.which("ffmpeg")
    if on_path:
        return on_path
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        raise MissingDependency(
            "no ffmpeg program found to write the clip; run `pip install imageio-ffmpeg` "
            "(it ships one) or `apt-get install ffmpeg`"
        ) from None


def supersampled_size(width: int, height: int, factor: float = SUPERSAMPLE) -> tuple[int, int]:
    """The (width, height) [px] a frame of width x height is rendered at before filtering."""
    return round(width * factor), round(height * factor)


def downsample(raw: np.ndarray, width: int, height: int) -> np.ndarray:
    """A (H', W', 3) uint8 frame box-filtered to (height, width, 3): each clip pixel is the
    area-weighted mean of the rendered pixels it covers (exact when 2 H' and 2 W' are whole
    multiples of height and width, as for a 1.5x render of an even size). The same array if
    already that size."""
    if raw.shape[:2] == (height, width):
        return raw
    from PIL import Image

    rows, cols = raw.shape[:2]
    # PIL's BOX resize weighs whole source pixels by their centres, so a 1.5x reduction would
    # keep one pixel in each 1.5 (no smoothing at all). Splitting every pixel into 2 x 2 first
    # makes the 1.5 x 1.5 area an exact 3 x 3 block, which `reduce` averages.
    image = Image.fromarray(raw).resize((2 * cols, 2 * rows), Image.Resampling.NEAREST)
    step = (2 * cols) // width
    if step * width == 2 * cols and step * height == 2 * rows:
        return np.asarray(image.reduce(step))
    return np.asarray(image.resize((width, height), Image.Resampling.BOX))


class SupersampledRenderer:
    """A mujoco.Renderer drawing at `factor` times (width, height) [px], filtered down.

    `render()` returns the anti-aliased (height, width, 3) uint8 frame; `render_raw()` the
    rendered one, for a caller that filters it elsewhere (`downsample`). factor 1 renders at the
    clip's size (no anti-aliasing: MuJoCo's multisampling is off in the scene).
    """

    def __init__(
        self, model: mujoco.MjModel, width: int, height: int, factor: float = SUPERSAMPLE
    ) -> None:
        if not factor >= 1.0:
            raise ArgumentError(f"<factor> {factor!r} must be at least 1")
        self.width, self.height = int(width), int(height)
        self.raw_width, self.raw_height = supersampled_size(width, height, factor)
        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if self.raw_width > buffer[0] or self.raw_height > buffer[1]:
            raise ArgumentError(
                f"a {width}x{height} frame is drawn at {self.raw_width}x{self.raw_height}, "
                f"beyond the scene's offscreen buffer {buffer[0]}x{buffer[1]}; use a size up to "
                f"{int(buffer[0] / factor)}x{int(buffer[1] / factor)}"
            )
        self._renderer = make_renderer(model, self.raw_height, self.raw_width)

    def update_scene(self, data: mujoco.MjData, camera: str) -> None:
        """Pose the scene from `data`, seen from `camera` (a name in the scene)."""
        self._renderer.update_scene(data, camera=camera)

    def render_raw(self) -> np.ndarray:
        """The frame as rendered, (raw_height, raw_width, 3) uint8."""
        return self._renderer.render()

    def downsample(self, raw: np.ndarray) -> np.ndarray:
        """A rendered frame filtered to the clip's (height, width, 3)."""
        return downsample(raw, self.width, self.height)

    def render(self) -> np.ndarray:
        """The anti-aliased frame, (height, width, 3) uint8."""
        return self.downsample(self.render_raw())

    def close(self) -> None:
        """Free the GL context."""
        self._renderer.close()

    def __enter__(self) -> SupersampledRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ClipWriter:
    """Frames encoded to `path` (.mp4: h264, .gif) in a background thread, in order.

    `put(raw)` queues a rendered frame (it waits while `QUEUE_FRAMES` are queued); the thread
    applies `finish(index, raw)` (filter, overlay) and writes the result. Leaving the ``with``
    block waits for the encoder; an error in the thread is raised there (or at the next `put`).
    """

    def __init__(
        self,
        path: str | Path,
        fps: float,
        size: tuple[int, int],
        finish: Callable[[int, np.ndarray], np.ndarray],
    ) -> None:
        import mediapy

        mediapy.set_ffmpeg(find_ffmpeg())
        self._path = Path(path)
        # encoded under the suffix in lower case (mediapy and ffmpeg know ".gif", not ".GIF"),
        # renamed to the name asked for when done
        self._encoded = self._path.with_suffix(self._path.suffix.lower())
        codec = "gif" if self._encoded.suffix == ".gif" else "h264"
        width, height = size
        # The arguments `mediapy.write_video` passes for uint8 frames of this shape.
        self._writer = mediapy.VideoWriter(
            self._encoded, shape=(height, width), dtype=np.uint8, metadata=None, fps=fps,
            codec=codec,
        )
        self._finish = finish
        self._queue: queue.Queue[tuple[int, np.ndarray] | None] = queue.Queue(maxsize=QUEUE_FRAMES)
        self._error: BaseException | None = None
        self._count = 0
        self.frames_written = 0
        self._writer.__enter__()
        self._thread = threading.Thread(target=self._work, name="clip-encoder", daemon=True)
        self._thread.start()

    def put(self, raw: np.ndarray) -> None:
        """Queue the next rendered frame."""
        if self._error is not None:
            raise self._error
        self._queue.put((self._count, raw))
        self._count += 1

    def _work(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is not None:
                continue  # keep draining so that `put` never blocks on a dead thread
            try:
                self._writer.add_image(self._finish(*item))
                self.frames_written += 1
            except BaseException as error:  # re-raised in the caller's thread
                self._error = error

    def __enter__(self) -> ClipWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._queue.put(None)
        self._thread.join()
        self._writer.__exit__(exc_type, exc, tb)
        if exc_type is None and self._error is not None:
            raise self._error
        if self._encoded != self._path and self._encoded.exists():
            os.replace(self._encoded, self._path)
