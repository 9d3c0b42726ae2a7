"""What a clip draws over the scene: the tendon's colour for its force, and the text and force
inset over each frame.

The colour scale runs from 0 N to the paper's peak tendon force (`FORCE_COLOR_MAX_N`), in the
clips and in the live viewer alike.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mtc_mujoco.core.palette import OKABE_ITO
from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_FORCE_N

FORCE_COLOR_MAX_N = PAPER_PEAK_TENDON_FORCE_N  # top of the tendon colour scale
COLORMAP = "plasma"

# (time [ms], force [N]) -> (x, y) [px] in the inset image
ToPixel = Callable[[float, float], tuple[float, float]]


def tendon_rgba(force_N: float | np.ndarray, force_max_N: float = FORCE_COLOR_MAX_N) -> np.ndarray:
    """Colour (RGBA, float32) of the tendon for a force [N]: the colormap from 0 N to
    force_max_N. A scalar gives shape (4,); an array of n forces gives (n, 4) in one call."""
    from matplotlib import colormaps

    level = np.clip(np.asarray(force_N, dtype=float) / force_max_N, 0.0, 1.0)
    return np.asarray(colormaps[COLORMAP](level), dtype=np.float32)


class Overlay:
    """Text (time, force, elongation) and an inset of force vs time with a moving marker."""

    def __init__(
        self, width: int, height: int, t: np.ndarray, force: np.ndarray, title: str
    ) -> None:
        from matplotlib import font_manager
        from PIL import ImageFont

        self.width, self.height = width, height
        self.title = title
        font_px = max(8, round(height / 24))
        self.font = ImageFont.truetype(font_manager.findfont("DejaVu Sans"), font_px)
        self.line_px = round(font_px * 1.3)
        self.inset, self.to_pixel = self._inset(t, force)
        # The tendon's colour scale, 0 N to FORCE_COLOR_MAX_N, under the text lines.
        scale_w, scale_h = max(24, round(width * 0.22)), max(4, round(font_px * 0.7))
        row = tendon_rgba(np.linspace(0.0, FORCE_COLOR_MAX_N, scale_w))[:, :3] * 255
        self.scale = np.repeat(row.astype(np.uint8)[None], scale_h, axis=0)

    def _inset(self, t: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, ToPixel]:
        """The force inset (RGBA image) and the map from (time [ms], force [N]) to its pixels."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        w, h = max(48, round(self.width * 0.34)), max(32, round(self.height * 0.30))
        dpi = 100.0
        fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        fig.patch.set_alpha(0.65)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_axes((0.2, 0.22, 0.76, 0.66))
        ax.plot(t * 1e3, force, color=OKABE_ITO["vermillion"], lw=1.2)
        ax.axhline(FORCE_COLOR_MAX_N, color="0.4", lw=0.6, ls="--")
        ax.set_xlim(t[0] * 1e3, t[-1] * 1e3)
        ax.set_ylim(0.0, max(float(np.max(force)), FORCE_COLOR_MAX_N) * 1.1)
        small = max(4.0, h / 14.0)
        ax.set_title("tendon force [N]", fontsize=small, pad=2)
        ax.tick_params(labelsize=small * 0.85, length=2, pad=1)
        ax.set_xlabel("t [ms]", fontsize=small * 0.85, labelpad=1)
        canvas.draw()
        image = np.asarray(canvas.buffer_rgba()).copy()
        transform = ax.transData

        def to_pixel(tk: float, fk: float) -> tuple[float, float]:
            x, y = transform.transform((tk, fk))
            return x, image.shape[0] - y  # display y runs up, image rows run down

        return image, to_pixel

    def draw(
        self, frame: np.ndarray, t_s: float, force_N: float, elongation_mm: float
    ) -> np.ndarray:
        """Draw the force inset (marker at ``t_s`` [s], ``force_N`` [N]) and the elongation [mm] on
        ``frame``; returns the composed RGB array."""
        from PIL import Image, ImageDraw

        image = Image.fromarray(frame)
        inset = Image.fromarray(self.inset)
        draw_inset = ImageDraw.Draw(inset)
        x, y = self.to_pixel(t_s * 1e3, force_N)
        r = max(2, round(self.height / 90))
        draw_inset.ellipse((x - r, y - r, x + r, y + r), fill=(20, 20, 20, 255))
        left = self.width - inset.width - 4
        image.paste(inset, (left, 4), inset)
        draw = ImageDraw.Draw(image)
        lines: tuple[str, ...] = (
            self.title,
            f"t = {t_s * 1e3:6.1f} ms",
            f"tendon force {force_N:7.1f} N",
            f"elongation {elongation_mm:6.2f} mm",
        )
        lines += (f"tendon colour: 0 to {FORCE_COLOR_MAX_N:.0f} N",)
        for i, text in enumerate(lines):
            pos = (6, 4 + i * self.line_px)
            draw.text(
                pos,
                text,
                font=self.font,
                fill=(255, 255, 255),
                stroke_width=2,
                stroke_fill=(0, 0, 0),
            )
        image.paste(Image.fromarray(self.scale), (6, 6 + len(lines) * self.line_px))
        return np.asarray(image)
