"""The paper's figures rebuilt from the runs (matplotlib Agg; PNG, SVG and PDF).

Time is in milliseconds in every figure; the colours are the Okabe–Ito palette
(`core/palette.py`), so the engines and scenarios stay apart for colour-blind readers too.

fig8_ankle_pivot        tendon force and toe force of the ankle-pivot reading, 350 N marked
fig15a_force_elongation tendon force, elongation and toe reaction, every engine overlaid
fig15b_speed_power      tendon elongation speed and tendon power, every engine
free_vs_paper           the free MuJoCo run beside the paper one, take-off marked
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import replacing
from mtc_mujoco.core.palette import OKABE_ITO
from mtc_mujoco.core.reference import (
    EXPERIMENT_ELONGATION_MM,
    EXPERIMENT_FORCE_N,
    EXPERIMENT_FORCE_SD_N,
    PAPER_ANKLE_PIVOT_FORCE_N,
)
from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_ELONGATION_MM as PAPER_ELONGATION_MM
from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_FORCE_N as PAPER_FORCE_N
from mtc_mujoco.core.report_section import FigureSpec, MainRuns, ReportSection
from mtc_mujoco.core.results import Result

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ENGINE_STYLE = {
    "analytic": dict(color=OKABE_ITO["black"], ls="-", lw=2.4, label="closed form"),
    "bondgraph": dict(color=OKABE_ITO["blue"], ls="--", lw=1.6, label="bond graph"),
    "mujoco": dict(color=OKABE_ITO["orange"], ls=":", lw=1.8, label="MuJoCo"),
}
# take-off reason (a summary value) -> words for a legend
TAKEOFF_WORDS = {"plantarflexion_limit": "plantar-flexion limit", "toe_unloaded": "toe unloaded"}
FORMATS = ("png", "svg", "pdf")
DEFAULT_FORMATS = ("png", "svg")
DEFAULT_DPI = 110  # the report's web figures; `figures --dpi 300` for print


log = logging.getLogger(__name__)


def _ms(result: Result) -> np.ndarray:
    return result.timeseries["time_s"] * 1e3


def _fig8(runs: MainRuns, fig: Figure) -> None:
    graph, closed = runs.bondgraph_ankle, runs.analytic_ankle
    s = graph.summary
    ax = fig.add_subplot(1, 1, 1)
    for result, style in ((closed, ENGINE_STYLE["analytic"]), (graph, ENGINE_STYLE["bondgraph"])):
        ts = result.timeseries
        ax.plot(
            _ms(result),
            ts["tendon_force_N"],
            color=OKABE_ITO["vermillion"],
            ls=style["ls"],
            lw=style["lw"],
            label=f"tendon force T ({style['label']})",
        )
        ax.plot(
            _ms(result),
            ts["toe_reaction_force_N"],
            color=OKABE_ITO["bluish_green"],
            ls=style["ls"],
            lw=style["lw"],
            label=f"toe force R ({style['label']})",
        )
    t_peak = s["toe_force_peak_time_s"] * 1e3
    ax.axhline(
        PAPER_ANKLE_PIVOT_FORCE_N,
        color=OKABE_ITO["reddish_purple"],
        lw=1.2,
        label=f"paper's ankle-pivot result {PAPER_ANKLE_PIVOT_FORCE_N:.0f} N",
    )
    ax.plot(
        [t_peak],
        [s["tendon_force_from_toe_force_N"]],
        "o",
        color=OKABE_ITO["vermillion"],
        ms=8,
        label=f"T = 3R read from toe force: {s['tendon_force_from_toe_force_N']:.0f} N",
    )
    ax.plot(
        [t_peak],
        [s["tendon_force_from_toe_force_inverted_lever_N"]],
        "s",
        color=OKABE_ITO["reddish_purple"],
        ms=8,
        label=f"lever inverted, T = R/3: {s['tendon_force_from_toe_force_inverted_lever_N']:.0f} N",
    )
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("force [N]")
    ax.set_title("Fig. 8 rebuilt: ankle-pivot model, tendon force and toe force")
    ax.legend(fontsize=8, loc="center right")
    ax.grid(alpha=0.3)


# (time-series column, scale to the plotted unit, axis label)
Column = tuple[str, float, str]


def _engines(runs: MainRuns, fig: Figure, columns: Sequence[Column], title: str) -> np.ndarray:
    """One axes per column, each engine's run overlaid (`ENGINE_STYLE`); the axes, top down."""
    axes = fig.subplots(len(columns), 1, sharex=True)
    for ax, (column, scale, label) in zip(axes, columns, strict=True):
        for name, style in ENGINE_STYLE.items():
            result = runs.runs()[name]
            ax.plot(_ms(result), result.timeseries[column] * scale, **style)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [ms]")
    axes[0].set_title(title)
    return axes


def _fig15a(runs: MainRuns, fig: Figure) -> None:
    axes = _engines(
        runs,
        fig,
        (
            ("tendon_force_N", 1.0, "tendon force [N]"),
            ("tendon_elongation_m", 1e3, "tendon elongation [mm]"),
            ("toe_reaction_force_N", 1.0, "toe reaction [N]"),
        ),
        "Fig. 15(a) rebuilt: tendon force, elongation and toe reaction",
    )
    lo, hi = EXPERIMENT_FORCE_N - EXPERIMENT_FORCE_SD_N, EXPERIMENT_FORCE_N + EXPERIMENT_FORCE_SD_N
    axes[0].axhspan(
        lo,
        hi,
        color=OKABE_ITO["bluish_green"],
        alpha=0.2,
        label=f"experiment {EXPERIMENT_FORCE_N:.0f} ± {EXPERIMENT_FORCE_SD_N:.0f} N",
    )
    axes[0].axhline(PAPER_FORCE_N, color=OKABE_ITO["vermillion"], lw=1,
                    label=f"paper {PAPER_FORCE_N:.0f} N")
    axes[1].axhspan(
        EXPERIMENT_ELONGATION_MM - 1.0,
        EXPERIMENT_ELONGATION_MM + 1.0,
        color=OKABE_ITO["bluish_green"],
        alpha=0.2,
        label=f"experiment about {EXPERIMENT_ELONGATION_MM:.0f} mm",
    )
    axes[1].axhline(
        PAPER_ELONGATION_MM, color=OKABE_ITO["vermillion"], lw=1,
        label=f"paper {PAPER_ELONGATION_MM:g} mm",
    )
    for ax in axes:
        ax.legend(fontsize=7, loc="lower center", ncol=3)


def _fig15b(runs: MainRuns, fig: Figure) -> None:
    axes = _engines(
        runs,
        fig,
        (
            ("tendon_velocity_m_per_s", 1e3, "elongation speed [mm/s]"),
            ("tendon_power_W", 1.0, "tendon power [W]"),
        ),
        "Fig. 15(b) rebuilt: tendon elongation speed and power",
    )
    for ax in axes:
        ax.axhline(0.0, color="0.3", lw=0.8)
    axes[0].legend(fontsize=8)


def _free(runs: MainRuns, fig: Figure) -> None:
    paper, free = runs.mujoco, runs.mujoco_free
    s = free.summary
    columns = (
        ("body_height_m", 1e3, "body height [mm]"),
        ("foot_angle_rad", np.degrees(1.0), "foot angle [deg]"),
        ("tendon_force_N", 1.0, "tendon force [N]"),
        ("toe_reaction_force_N", 1.0, "toe reaction [N]"),
    )
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for ax, (column, scale, label) in zip(axes, columns, strict=True):
        ax.plot(
            _ms(paper),
            paper.timeseries[column] * scale,
            color=OKABE_ITO["blue"],
            label="paper scenario (plate held)",
        )
        ax.plot(
            _ms(free),
            free.timeseries[column] * scale,
            color=OKABE_ITO["orange"],
            lw=2,
            label="free scenario (plate turns about the toe)",
        )
        for key, style, name in (
            ("bondgraph_free", dict(color=OKABE_ITO["black"], ls=":", lw=1.5),
             "free, bond graph"),
            ("mujoco_free_cm", dict(color=OKABE_ITO["bluish_green"], lw=1.5),
             "free, counter-movement start"),
        ):
            run = runs.run(key)
            if run is not None:
                ax.plot(_ms(run), run.timeseries[column] * scale, label=name, **style)
        if s.get("takeoff_time_s") is not None:
            ax.axvline(
                s["takeoff_time_s"] * 1e3,
                color=OKABE_ITO["vermillion"],
                ls="--",
                lw=1,
                label=f"take-off {s['takeoff_time_s'] * 1e3:.1f} ms "
                f"({TAKEOFF_WORDS.get(s['takeoff_reason'], s['takeoff_reason'])})",
            )
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel("time [ms]")
    axes[0].legend(fontsize=7)
    fig.suptitle("Free scenario beside the paper scenario (MuJoCo; bond graph dotted)")


# No date and fixed element ids, so the same runs give byte-identical files.
_METADATA = {".svg": {"Date": None}, ".pdf": {"CreationDate": None, "ModDate": None}}


def save(fig: Figure, path: Path, dpi: float = DEFAULT_DPI) -> None:
    """Save via a temporary name beside the target and rename, so no partial figure is left."""
    metadata = _METADATA.get(path.suffix, {})
    with replacing(path) as (tmp,), matplotlib.rc_context({"svg.hashsalt": "mtc_mujoco"}):
        fig.savefig(tmp, dpi=dpi, format=path.suffix[1:], metadata=metadata)


def check_figure_options(
    dpi: float, formats: Iterable[str]
) -> tuple[float, tuple[str, ...]]:
    """The resolution and formats, checked: dpi a number in [10, 2400] (dots per inch of the
    PNGs; SVG and PDF are vector), formats some of png, svg, pdf, each once."""
    formats = tuple(formats)
    unknown = [f for f in formats if f not in FORMATS]
    if not formats or unknown or len(set(formats)) != len(formats):
        raise ArgumentError(
            f"<format> {','.join(formats) or '(empty)'} is not a list of distinct formats from "
            f"{', '.join(FORMATS)}; e.g. png,svg,pdf"
        )
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float)) or not 10 <= dpi <= 2400:
        raise ArgumentError(f"<dpi> must be a number from 10 to 2400 (dots per inch), got {dpi!r}")
    return float(dpi), formats


def _figures_text(runs: MainRuns, data: object = None) -> str:
    """The Figures section: the paper's figures rebuilt (the sections show their own)."""
    return "\n\n".join(f"![{f.name}]({f.name}.png) ([SVG]({f.name}.svg))"
                       for f in SECTION.figures)


SECTION = ReportSection(
    name="figures", heading="Figures", order=800, text=_figures_text,
    figures=(FigureSpec(name="fig8_ankle_pivot", draw=_fig8, size_in=(8.0, 5.0)),
             FigureSpec(name="fig15a_force_elongation", draw=_fig15a, size_in=(8.0, 9.0)),
             FigureSpec(name="fig15b_speed_power", draw=_fig15b, size_in=(8.0, 6.5)),
             FigureSpec(name="free_vs_paper", draw=_free, size_in=(10.0, 7.0))))
