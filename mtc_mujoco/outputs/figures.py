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
from pathlib import Path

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

ENGINE_STYLE = {
    "analytic": dict(color=OKABE_ITO["black"], ls="-", lw=2.4, label="closed form"),
    "bondgraph": dict(color=OKABE_ITO["blue"], ls="--", lw=1.6, label="bond graph"),
    "mujoco": dict(color=OKABE_ITO["orange"], ls=":", lw=1.8, label="MuJoCo"),
}
# take-off reason (a summary value) -> words for a legend
TAKEOFF_WORDS = {"plantarflexion_limit": "plantar-flexion limit", "toe_unloaded": "toe unloaded"}
RUN_KEYS = (
    "analytic",
    "bondgraph",
    "mujoco",
    "analytic_ankle",
    "bondgraph_ankle",
    "mujoco_free",
    "bondgraph_free",
    "mujoco_free_cm",
    "bondgraph_free_cm",
    "free_rows",
    "load_finding",
    "hill",
    "optimal",
)
# With the optional OpenSim installed, collect_runs adds these (the report's fourth engine).
OPENSIM_RUN_KEYS = ("opensim", "opensim_free", "opensim_free_cm")
FIGURE_NAMES = (
    "fig8_ankle_pivot",
    "fig15a_force_elongation",
    "fig15b_speed_power",
    "free_vs_paper",
    "hill_cm_nocm",
    "hill_curves",
    "kawakami",
    "optimal_jump",
)
FORMATS = ("png", "svg", "pdf")
DEFAULT_FORMATS = ("png", "svg")
DEFAULT_DPI = 110  # the report's web figures; `figures --dpi 300` for print


def figure_files(formats=DEFAULT_FORMATS) -> list[str]:
    """Every file `make_figures` writes into its folder in these formats (checked before any
    work by the commands)."""
    return [f"{name}.{ext}" for name in FIGURE_NAMES for ext in formats]


FIGURE_FILES = figure_files()


log = logging.getLogger(__name__)


def collect_runs(progress: bool = True, optimal: bool = False):
    """Every run the figures and the report need: (compare rows, results by RUN_KEYS).

    Besides Results, `results` holds "free_rows" (MuJoCo and OpenSim against the free bond
    graph) and "load_finding" (the body load that lets the paper's peak be reached in contact).
    OpenSim's runs (OPENSIM_RUN_KEYS) are made when it is installed, else "opensim_skipped" says
    why they are missing.
    progress: a tqdm bar over the runs (terminal or notebook) and one log line per run.
    optimal: also the optimal jump's study (`studies.optimal.report`, minutes of IPOPT and
    Moco on every core; the main job's); without it "optimal" says where it is computed.
    """
    from mtc_mujoco.core.progress import tqdm
    from mtc_mujoco.engines.simulate import simulate
    from mtc_mujoco.studies.compare.engines import compare
    from mtc_mujoco.studies.free_jump.load_finding import load_for_paper_peak

    steps = (
        ("compare: closed form, bond graph, MuJoCo and OpenSim, paper scenario", "paper"),
        ("bond graph, ankle pivot", ("paper", "bondgraph", "ankle")),
        ("closed form, ankle pivot", ("paper", "analytic", "ankle")),
        ("compare: MuJoCo, OpenSim and the free bond graph, free scenario", "free"),
        ("MuJoCo, free scenario, counter-movement start", ("free", "mujoco", "toe")),
        ("bond graph, free scenario, counter-movement start", ("free", "bondgraph", "toe")),
        ("OpenSim, free scenario, counter-movement start", ("free", "opensim", "toe")),
        ("the body load that reaches 2600 N in contact (MuJoCo, bisection)", "load"),
        ("the Hill muscle: paper scenario and the free jump, NoCM and CM", "hill"),
        ("the optimal jump: collocation, standing and counter-movement, tendon sweep",
         "optimal"),
    )
    results = {}
    rows = []
    bar = tqdm(steps, desc="main job", unit="run", disable=None if progress else True)
    for i, (label, run) in enumerate(bar, 1):
        if progress:
            log.info("[run %d/%d] %s ...", i, len(steps), label)
        if run == "paper":
            comparison = compare("paper")
            rows = comparison.rows
            results.update(comparison.results)
            if comparison.skipped:
                results["opensim_skipped"] = comparison.skipped
        elif run == "free":
            results["free_rows"], two = compare("free")
            results["mujoco_free"], results["bondgraph_free"] = two["mujoco"], two["bondgraph"]
            if "opensim" in two:
                results["opensim_free"] = two["opensim"]
        elif run == "load":
            results["load_finding"] = load_for_paper_peak("mujoco")
        elif run[0] == "free" and run[1] == "opensim" and "opensim" not in results:
            continue  # not installed: compare("paper") left "opensim_skipped" in results
        elif run == "hill":
            from mtc_mujoco.studies.hill import report as hill_report

            results["hill"] = hill_report.collect(progress=None)
        elif run == "optimal":
            from mtc_mujoco.studies.optimal import report as optimal_report

            results["optimal"] = (optimal_report.collect(progress=None) if optimal
                                  else {"skipped": optimal_report.NOT_COLLECTED})
        elif run[0] == "free":
            scenario, engine, pivot = run
            results[f"{engine}_free_cm"] = simulate(scenario, engine, pivot=pivot,
                                                    counter_movement=True)
        else:
            scenario, engine, pivot = run
            results[f"{engine}_ankle"] = simulate(scenario, engine, pivot=pivot)
    return rows, results


def _ms(result) -> np.ndarray:
    return result.timeseries["time_s"] * 1e3


def _fig8(results, fig):
    graph, closed = results["bondgraph_ankle"], results["analytic_ankle"]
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


def _engines(results, fig, columns, title):
    axes = fig.subplots(len(columns), 1, sharex=True)
    for ax, (column, scale, label) in zip(axes, columns, strict=True):
        for name, style in ENGINE_STYLE.items():
            result = results[name]
            ax.plot(_ms(result), result.timeseries[column] * scale, **style)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [ms]")
    axes[0].set_title(title)
    return axes


def _fig15a(results, fig):
    axes = _engines(
        results,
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


def _fig15b(results, fig):
    axes = _engines(
        results,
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


def _free(results, fig):
    paper, free = results["mujoco"], results["mujoco_free"]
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
            if key in results:
                run = results[key]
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


DRAWERS = {
    "fig8_ankle_pivot": (_fig8, (8.0, 5.0)),
    "fig15a_force_elongation": (_fig15a, (8.0, 9.0)),
    "fig15b_speed_power": (_fig15b, (8.0, 6.5)),
    "free_vs_paper": (_free, (10.0, 7.0)),
    "hill_cm_nocm": (lambda results, fig: _hill(results, fig), (8.0, 9.0)),
    "hill_curves": (lambda results, fig: _hill_curves(results, fig), (9.0, 7.0)),
    "kawakami": (lambda results, fig: _kawakami(results, fig), (10.0, 6.0)),
    "optimal_jump": (lambda results, fig: _optimal(results, fig), (8.0, 10.0)),
}


def _optimal(results, fig):
    study = results["optimal"]
    if "skipped" in study:
        fig.text(0.5, 0.5, f"the optimal jump: {study['skipped']}", ha="center", va="center")
        return
    from mtc_mujoco.studies.optimal.figures import draw_study

    draw_study(study, fig)


def _hill_curves(results, fig):
    from mtc_mujoco.studies.hill import curves as hill_curves_report

    hill_curves_report.draw(results["hill"].curves, fig)


def _kawakami(results, fig):
    from mtc_mujoco.studies.kawakami.files import draw

    draw(results["hill"].kawakami, fig)


def _hill(results, fig):
    from mtc_mujoco.studies.hill import report as hill_report

    hill_report.draw(results, fig)


# No date and fixed element ids, so the same runs give byte-identical files.
_METADATA = {".svg": {"Date": None}, ".pdf": {"CreationDate": None, "ModDate": None}}


def _save(fig, path: Path, dpi: float = DEFAULT_DPI) -> None:
    """Save via a temporary name beside the target and rename, so no partial figure is left."""
    metadata = _METADATA.get(path.suffix, {})
    with replacing(path) as (tmp,), matplotlib.rc_context({"svg.hashsalt": "mtc_mujoco"}):
        fig.savefig(tmp, dpi=dpi, format=path.suffix[1:], metadata=metadata)


def check_figure_options(dpi: float, formats) -> tuple[float, tuple[str, ...]]:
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


def write_figures(out="renders", dpi: float = DEFAULT_DPI, formats=DEFAULT_FORMATS,
                  force: bool = False, progress: bool = True) -> list[Path]:
    """Run what the figures need and write them into `out`, as one output set.

    dpi: the PNGs' resolution [dots per inch] (the report's default 110; 300 for print).
    formats: any of "png", "svg", "pdf" (default png and svg).
    force: replace figures `out` already holds (without it they are refused before any run).
    Returns the paths written, every figure in every format.
    """
    from mtc_mujoco.core.transactions import OutputSet

    dpi, formats = check_figure_options(dpi, formats)
    outputs = OutputSet(Path(out), figure_files(formats), force, owner="figures")
    _, results = collect_runs(progress)
    with outputs as staging:
        written = make_figures(staging, results, progress, dpi=dpi, formats=formats)
    return [Path(out) / path.name for path in written]


def make_figures(out_dir, results: dict | None = None, progress: bool = True,
                 dpi: float = DEFAULT_DPI, formats=DEFAULT_FORMATS) -> list[Path]:
    """Write every figure in `formats` (png, svg, pdf) under out_dir, PNGs at `dpi`; runs what
    `results` lacks. Returns the paths written."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if results is None or any(key not in results for key in RUN_KEYS):
        _, results = collect_runs(progress)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, name in enumerate(FIGURE_NAMES, 1):
        if progress:
            log.info("[figure %d/%d] %s", i, len(FIGURE_NAMES), name)
        draw, size = DRAWERS[name]
        fig = Figure(figsize=size, layout="constrained")
        FigureCanvasAgg(fig)
        draw(results, fig)
        for ext in formats:
            path = out / f"{name}.{ext}"
            _save(fig, path, dpi)
            paths.append(path)
    return paths
