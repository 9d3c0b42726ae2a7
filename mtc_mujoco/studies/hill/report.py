"""The report's Hill-muscle section: the CM/NoCM figure in the manner of Kawakami et al. (2002),
the plantar-flexion table, and jump height and take-off time under each muscle model."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core.palette import OKABE_ITO
from mtc_mujoco.core.report_section import FigureSpec, MainRuns, ReportSection
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.tasks import Task, run_here
from mtc_mujoco.studies.compare.report import deviation_table
from mtc_mujoco.studies.hill import curves as hill_curves_report
from mtc_mujoco.studies.hill.jumps import MaximalJumps
from mtc_mujoco.studies.hill.jumps import section as jump_section
from mtc_mujoco.studies.hill.options import HillOptions
from mtc_mujoco.studies.kawakami.files import FIGURE_NAME as KAWAKAMI_FIGURE
from mtc_mujoco.studies.kawakami.measured import FORCE
from mtc_mujoco.studies.kawakami.protocol import (
    KAWAKAMI_2002_FINDINGS,
    PlantarFlexionPhase,
    plantar_flexion_phase,
    run_pair,
)
from mtc_mujoco.studies.kawakami.report import section as kawakami_section
from mtc_mujoco.studies.kawakami.study import KawakamiStudy

FIGURE_NAME = "hill_cm_nocm"


@dataclass(frozen=True, kw_only=True)
class HillResults:
    """The Hill section's runs: the paper scenario's MuJoCo-against-graph rows and results by
    engine, the free pair under Eq. 1's derived activation (NoCM, CM), the maximal-effort
    jumps, Kawakami's protocol and the curve comparison's runs."""

    rows: list[Any]
    paper: dict[str, Result]
    nocm: Result
    cm: Result
    jumps: MaximalJumps
    kawakami: KawakamiStudy
    curves: dict[tuple[str, bool, str], Result]


def tasks(options: HillOptions | None = None) -> list[Task]:
    """The Hill runs of the report as tasks of the main job: the paper scenario's engine
    comparison, the free pair, the maximal-effort jumps, Kawakami's protocol and the curve
    comparison; "hill" gives `HillResults`."""
    from mtc_mujoco.studies.hill import jumps as jump_report
    from mtc_mujoco.studies.kawakami import report as kawakami_report

    options = options or HillOptions()
    own = [Task(key="hill.paper", call=_paper_comparison, library="opensim", cost_s=8.0,
                label="the Hill muscle: compare, paper scenario"),
           Task(key="hill.pair", call=run_pair, args=("mujoco",), cost_s=2.0,
                label="the Hill muscle: MuJoCo, free scenario, NoCM and CM")]
    parts = [*own, *jump_report.tasks(options), *kawakami_report.tasks(options.kawakami),
             *hill_curves_report.tasks(options)]
    return [*parts, Task(key="hill", call=_hill, needs=("hill.paper", "hill.pair", "hill.jumps",
                                                         "hill.kawakami", "hill.curves"),
                         here=True)]


def collect(options: HillOptions | None = None) -> HillResults:
    """`tasks`' `HillResults`, the runs made in this process."""
    return run_here(tasks(options))["hill"]


def _paper_comparison() -> tuple[list[Any], dict[str, Result]]:
    from mtc_mujoco.studies.compare.engines import compare

    rows, paper = compare("paper", muscle_model="hill")
    return rows, paper


def _hill(paper: tuple[list[Any], dict[str, Result]], pair: dict[str, Result],
          jumps: MaximalJumps, kawakami: KawakamiStudy, curves: dict) -> HillResults:
    rows, runs = paper
    return HillResults(rows=rows, paper=runs, nocm=pair["nocm"], cm=pair["cm"], jumps=jumps,
                       kawakami=kawakami, curves=curves)


def draw(hill: HillResults, fig: Any) -> None:
    """Fascicle length and velocity, tendon elongation and MTU length against time, CM and NoCM."""
    axes = fig.subplots(4, 1, sharex=True)
    panels = (
        ("fibre_length_m", 1e3, "fascicle length [mm]"),
        ("fibre_velocity_m_per_s", 1.0, "fascicle velocity [m/s] (+: lengthening)"),
        ("tendon_elongation_m", 1e3, "tendon elongation [mm]"),
        ("muscle_tendon_length_m", 1e3, "MTU length [mm]"),
    )
    # Kawakami's names for the two jumps, and one colour each (Okabe-Ito, core/palette.py).
    jumps = (("nocm", "NoCM, from rest", "-", OKABE_ITO["blue"]),
             ("cm", "CM, counter-movement", "--", OKABE_ITO["vermillion"]))
    for key, label_text, style, colour in jumps:
        run = getattr(hill, key)
        ts = run.timeseries
        phase = plantar_flexion_phase(run)
        for ax, (column, scale, label) in zip(axes, panels, strict=True):
            ax.plot(ts["time_s"] * 1e3, ts[column] * scale, style, color=colour, label=label_text)
            ax.set_ylabel(label)
            ax.axvline(phase.phase_start_s * 1e3, color=colour, lw=0.6, alpha=0.6)
    axes[0].legend(loc="best")
    axes[0].set_title("Hill muscle, free jump, NoCM and CM (thin lines: plantar flexion starts)")
    axes[-1].set_xlabel("time [ms]")


# the plantar-flexion table's rows: (label, the cell of a phase)
PHASE_ROWS: tuple[tuple[str, Callable[[PlantarFlexionPhase], str]], ...] = (
    ("plantar-flexion phase [s]", lambda p: f"{p.phase_start_s:.3f}-{p.phase_end_s:.3f}"),
    ("peak Achilles tendon force [N]", lambda p: f"{p.peak_achilles_force_N:.1f}"),
    (
        "average power of the whole MTU, T x its shortening rate [W]",
        lambda p: f"{p.mtu_average_power_W:.2f}",
    ),
    ("work of the whole MTU [J]", lambda p: f"{p.mtu_work_J:.2f}"),
    (
        "average power of the tendon into the foot, T u . v_heel [W]",
        lambda p: f"{p.foot_average_power_W:.2f}",
    ),
    ("work of the tendon into the foot [J]", lambda p: f"{p.foot_work_J:.2f}"),
    (
        "fascicle length at the onset of plantar flexion [mm]",
        lambda p: f"{p.fascicle_length_at_onset_mm:.2f}",
    ),
    (
        "before it: fascicle / tendon / MTU length change [mm]",
        lambda p: (
            f"{p.fascicle_change_before_phase_mm:+.2f} / "
            f"{p.tendon_change_before_phase_mm:+.2f} / "
            f"{p.mtu_change_before_phase_mm:+.2f}"
        ),
    ),
    (
        "during it: fascicle length change [mm]",
        lambda p: f"{p.fascicle_change_in_phase_mm:+.2f}",
    ),
)


def _phase_table(hill: HillResults) -> tuple[str, dict[str, PlantarFlexionPhase]]:
    """The plantar-flexion table of the free pair (NoCM, CM) beside Kawakami's statements, and
    the phases it is made of."""
    phases = {k: plantar_flexion_phase(getattr(hill, k)) for k in ("nocm", "cm")}
    lines = ["| | NoCM (model) | CM (model) | Kawakami 2002 |", "|---|---:|---:|---|"]
    greater = "CM > NoCM (significant)"
    experiment = {
        0: "-",
        1: f"{greater}; {FORCE.spread} as the paper quotes (movement not stated; the "
        "protocol below)",
        2: greater + " (power at the Achilles tendon)",
        3: greater + " (work at the Achilles tendon)",
        4: "-",
        5: "-",
        6: "NoCM longer than CM",
        7: "CM: fascicle up a little, then constant while the MTU lengthens",
        8: "shortens (both)",
    }
    for i, (label, cell) in enumerate(PHASE_ROWS):
        lines.append(
            f"| {label} | {cell(phases['nocm'])} | {cell(phases['cm'])} | {experiment[i]} |"
        )
    return "\n".join(lines), phases


def _jump_table(results: dict[str, Any]) -> str:
    runs = (
        ("Eq. 1, from rest", results["mujoco_free"]),
        ("Eq. 1, counter-movement", results["mujoco_free_cm"]),
        ("Hill, from rest (NoCM)", results["hill"].nocm),
        ("Hill, counter-movement (CM)", results["hill"].cm),
    )
    lines = [
        "| MuJoCo, free scenario | take-off time [s] | jump height v^2/2g [mm] | "
        "highest body rise in the window [mm] | peak tendon force [N] |",
        "|---|---:|---:|---:|---:|",
    ]
    for label, r in runs:
        s = r.summary
        t_off = "none" if s.get("takeoff_time_s") is None else f"{s['takeoff_time_s']:.4f}"
        jump = "-" if s.get("jump_height_m") is None else f"{s['jump_height_m'] * 1e3:.1f}"
        rise = float(np.max(r.timeseries["body_height_m"]) - r.timeseries["body_height_m"][0])
        lines.append(
            f"| {label} | {t_off} | {jump} | {rise * 1e3:.1f} | {s['tendon_force_peak_N']:.1f} |"
        )
    return "\n".join(lines)


def _strain_sentence(results: dict[str, Any]) -> str:
    """The strain the paper's tendon law implies, against Thelen's at the same force."""
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.core.tendon_law import paper_law_strain, tendon_law

    params = Parameters(tendon_law="thelen")
    strain = paper_law_strain(params)
    thelen_mm = float(tendon_law(params).elongation(2600.0)) * 1e3
    return (
        "**The tendon law's strain.** The paper's law stretches 25.8 mm at 2600 N: "
        f"{strain['strain_over_model_slack']:.1%} of the model's "
        f"{params.tendon_slack_length_m:g} m slack length, "
        f"{strain['strain_over_lumped_slack']:.1%} of the lumped triceps surae's "
        f"{strain['lumped_slack_length_m']:.3f} m; Thelen's tendon (`--tendon thelen`, strain "
        f"{params.thelen_strain_at_max_force:g} at F_max) stretches {thelen_mm:.2f} mm "
        f"({thelen_mm / 1e3 / params.tendon_slack_length_m:.2%}) at that force."
    )


def section(results: dict[str, Any], deviation_table: Callable[[Any], str]) -> str:
    """The markdown of the Hill-muscle section; deviation_table formats compare's rows."""
    hill = results["hill"]
    table, phases = _phase_table(hill)
    return "\n".join(
        [
            _INTRO,
            "",
            _paper_paragraph(hill, results["mujoco"].summary),
            "",
            deviation_table(hill.rows),
            "",
            "**Free scenario, NoCM and CM (Kawakami 2002).** MuJoCo at its Hill step "
            f"({hill.nocm.summary['timestep_s']:g} s); `mtc-mujoco compare --muscle hill "
            "--scenario free [--counter-movement]` holds it against the Hill bond graph.",
            "",
            f"![Hill muscle, CM and NoCM]({FIGURE_NAME}.png) ([SVG]({FIGURE_NAME}.svg))",
            "",
            table,
            "",
            _strain_sentence(results),
            "",
            "Jump height and take-off time under each muscle model:",
            "",
            _jump_table(results),
            "",
            _findings(phases["cm"], phases["nocm"], hill.paper["mujoco"].timeseries),
            "",
            jump_section(results),
            "",
            kawakami_section(results),
            "",
            hill_curves_report.section(hill.curves, hill.rows),
        ]
    )


_INTRO = (
    "The muscle of Eq. 1 (a force source and a linear spring) replaced by a Hill muscle "
    "(`--muscle hill`): contractile force a FL(l_f) FV(v_f) F_max with MuJoCo's curves, "
    "a passive FP(l_f), rigid pennation; the triceps surae of Rajagopal et al. (2016) "
    "lumped into one muscle; activation derived from Eq. 1 (the isometric force at the "
    "start length equals F(t))."
)


def _paper_paragraph(hill: HillResults, eq1: dict[str, Any]) -> str:
    """The paper scenario (plate held): the Hill muscle's peak force [N] and elongation [mm]
    against Eq. 1's, and how many outputs MuJoCo holds against the Hill bond graph."""
    paper = hill.paper["mujoco"].summary
    ts = hill.paper["mujoco"].timeseries
    held = [r for r in hill.rows if r.engine == "mujoco"]
    return (
        "**Paper scenario (plate held).** Peak tendon force "
        f"{paper['tendon_force_peak_N']:.1f} N at {paper['tendon_force_peak_time_s']:.4f} s "
        f"(Eq. 1: {eq1['tendon_force_peak_N']:.1f} N at {eq1['tendon_force_peak_time_s']:.4f}"
        f" s), peak elongation {paper['tendon_elongation_peak_mm']:.2f} mm (Eq. 1: "
        f"{eq1['tendon_elongation_peak_mm']:.2f} mm). The fibres shorten from "
        f"{ts['fibre_length_m'][0] * 1e3:.2f} to {np.min(ts['fibre_length_m']) * 1e3:.2f} mm "
        "as the tendon stretches, which lowers FL and FV together, so the same activation "
        "pulls less than Eq. 1 prescribes and the peak comes later. MuJoCo against the Hill "
        f"bond graph: {sum(r.passed for r in held)} of {len(held)} outputs within tolerance."
    )


def _findings(cm: PlantarFlexionPhase, nocm: PlantarFlexionPhase,
              ts: dict[str, np.ndarray]) -> str:
    """What the model reproduces of Kawakami (2002) in CM and NoCM, and what it does not."""
    greater = [
        name
        for name, key in (
            ("peak force", "peak_achilles_force_N"),
            ("average power", "mtu_average_power_W"),
            ("work", "mtu_work_J"),
        )
        if getattr(cm, key) > getattr(nocm, key)
    ]
    nearly_isometric = abs(cm.fascicle_change_before_phase_mm) < 0.5 * abs(
        cm.mtu_change_before_phase_mm
    )
    return (
        "What the model reproduces: "
        + (
            f"CM gives the greater {', '.join(greater)} (experiment: all three greater in CM)"
            if greater
            else "none of the experiment's CM > NoCM differences"
        )
        + "; in CM, before plantar flexion, the unit lengthens by "
        f"{cm.mtu_change_before_phase_mm:+.2f} mm, the tendon by "
        f"{cm.tendon_change_before_phase_mm:+.2f} mm and the fascicle by "
        f"{cm.fascicle_change_before_phase_mm:+.2f} mm ("
        f"{cm.fascicle_change_before_phase_mm / cm.mtu_change_before_phase_mm:.0%} of "
        "the unit's change along the fibres): "
        + (
            "the fascicle lengthens a little and the tendon takes up most of the stretch, "
            "as in the experiment"
            if nearly_isometric
            else "the fascicle takes up as much of the stretch as the tendon, unlike the "
            "experiment"
        )
        + "; in NoCM the fascicle shortens throughout "
        f"({nocm.fascicle_change_in_phase_mm:+.2f} mm during plantar flexion), as in the "
        "experiment. What it does not: the fascicle at the onset of plantar flexion is "
        + (
            "longer in NoCM than in CM, as the experiment found"
            if nocm.fascicle_length_at_onset_mm > cm.fascicle_length_at_onset_mm
            else "longer in CM than in NoCM, the opposite of the experiment: both of the "
            "model's starts put the fibres at the same l_opt and the counter-movement can "
            "only stretch them"
        )
        + "; in CM the model's fascicle lengthens under the same activation as in NoCM, "
        'not "with little electromyographic activity", and does not stay at a constant '
        "length: it turns to shortening as soon as plantar flexion starts"
        + ". With the activation of Eq. 1 (at most "
        f"{np.max(ts['activation']):.3f}) the Hill muscle does not launch the 40 kg body "
        "within pi/omega: its force falls as the fibres shorten, where Eq. 1's source does "
        "not; the experiment's plantar flexions were maximal efforts. "
        + "; ".join(KAWAKAMI_2002_FINDINGS[k] for k in ("cm_fascicle", "nocm_fascicle"))
        + "."
    )


def draw_curves(hill: HillResults, fig: Any) -> None:
    """The curve sets' figure (`curves.draw`) from the section's data."""
    hill_curves_report.draw(hill.curves, fig)


def draw_kawakami(hill: HillResults, fig: Any) -> None:
    """Kawakami's protocol beside the measured values (`kawakami.files.draw`)."""
    from mtc_mujoco.studies.kawakami.files import draw as draw_study

    draw_study(hill.kawakami, fig)


def text(runs: MainRuns, hill: HillResults) -> str:
    """The section's markdown from the main job's runs and its data."""
    return section({**runs.runs(), "hill": hill}, deviation_table)


SECTION = ReportSection(
    name="hill", order=600, text=text, tasks=tasks,
    heading="The Hill muscle: fascicle and tendon in CM and NoCM jumps",
    figures=(FigureSpec(name=FIGURE_NAME, draw=draw, size_in=(8.0, 9.0), data="hill"),
             FigureSpec(name=hill_curves_report.FIGURE_NAME, draw=draw_curves, size_in=(9.0, 7.0),
                        data="hill"),
             FigureSpec(name=KAWAKAMI_FIGURE, draw=draw_kawakami, size_in=(10.0, 6.0),
                        data="hill")))
