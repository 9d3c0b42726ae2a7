"""The report: every run, the figures, a short clip and report.md, all numbers from the runs.

The only values typed in are the paper's and the experiment's reference values (quoted in
mtc_mujoco.outputs.figures); every other number in report.md is formatted from a run's summary.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from mtc_mujoco.core import reference as ref
from mtc_mujoco.core.files import atomic_write
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import ArgumentError
from mtc_mujoco.outputs import figures as fig
from mtc_mujoco.studies.compare.deviations import deviation_cells
from mtc_mujoco.studies.hill.curves import FIGURE_NAME as HILL_CURVES_FIGURE
from mtc_mujoco.studies.hill.report import FIGURE_NAME as HILL_FIGURE
from mtc_mujoco.studies.hill.report import section as hill_section
from mtc_mujoco.studies.optimal.report import FIGURE_NAME as OPTIMAL_FIGURE
from mtc_mujoco.studies.optimal.report import section as optimal_section

# (label, summary key, paper, experiment, format)
TABLE = (
    (
        "peak tendon force [N]",
        "tendon_force_peak_N",
        f"{ref.PAPER_PEAK_TENDON_FORCE_N:.0f}",
        f"{ref.EXPERIMENT_FORCE_N:.0f} ± {ref.EXPERIMENT_FORCE_SD_N:.0f}",
        "{:.1f}",
    ),
    ("time of peak force [s]", "tendon_force_peak_time_s", "-", "-", "{:.4f}"),
    (
        "peak tendon elongation [mm]",
        "tendon_elongation_peak_mm",
        f"{ref.PAPER_PEAK_TENDON_ELONGATION_MM:g}",
        f"about {ref.EXPERIMENT_ELONGATION_MM:.0f}",
        "{:.2f}",
    ),
    (
        "max elongation speed [m/s]",
        "tendon_velocity_max_m_per_s",
        "largest after onset",
        "-",
        "{:.4f}",
    ),
    (
        "min elongation speed [m/s]",
        "tendon_velocity_min_m_per_s",
        "negative after peak",
        "-",
        "{:.4f}",
    ),
    ("max tendon power [W]", "tendon_power_max_W", "positive first", "-", "{:.2f}"),
    ("min tendon power [W]", "tendon_power_min_W", "negative after", "-", "{:.2f}"),
    ("energy stored [J]", "tendon_energy_stored_J", "-", "-", "{:.3f}"),
    ("peak toe reaction [N]", "toe_reaction_force_peak_N", "-", "-", "{:.1f}"),
)
ENGINE_COLUMNS = (
    ("closed form", "analytic"),
    ("bond graph", "bondgraph"),
    ("MuJoCo", "mujoco"),
    ("OpenSim", "opensim"),  # optional: a column only where it is installed
)
log = logging.getLogger(__name__)
DEFAULT_CLIP = dict(scenario="free", camera="side", fps=20.0, size="480x270", slowmo=8.0)


def _count(n: int) -> str:
    return {3: "three", 4: "four"}.get(n, str(n))


def _listing(items: list[str]) -> str:
    return ", ".join(items[:-1]) + f" and {items[-1]}" if len(items) > 1 else "".join(items)


def _engines(results: dict) -> list[tuple[str, str]]:
    return [(label, name) for label, name in ENGINE_COLUMNS if name in results]


def quantity_table(results: dict) -> str:
    """Markdown table of Table 1's quantities: paper, experiment and every engine."""
    engines = _engines(results)
    head = "| quantity | paper | experiment | " + " | ".join(c for c, _ in engines) + " |"
    lines = [head, "|---|---|---|" + "---:|" * len(engines)]
    for label, key, paper, experiment, fmt in TABLE:
        cells = [fmt.format(results[name].summary[key]) for _, name in engines]
        lines.append(f"| {label} | {paper} | {experiment} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def deviation_table(rows) -> str:
    """Markdown table of the deviation rows: each engine's output against its reference
    (`compare.deviations.deviation_cells`)."""
    lines = [
        "| engine | against | output | max abs deviation | relative | tolerance | result |",
        "|---|---|---|---:|---:|---:|---|",
    ]
    for r in rows:
        unit = "absolute" if r.absolute else "of peak"
        verdict = "reported" if r.tolerance == float("inf") else ("ok" if r.passed else "FAIL")
        tolerance = "-" if r.tolerance == float("inf") else f"{r.tolerance:.3g} ({unit})"
        deviation, relative = deviation_cells(r)
        lines.append(
            f"| {r.engine} | {r.reference} | {r.column} | {deviation} | {relative} | "
            f"{tolerance} | {verdict} |"
        )
    return "\n".join(lines)


def ankle_section(results: dict) -> str:
    """The report's ankle-pivot section: toe force R [N] and T = 3R against the paper's reading."""
    g = results["bondgraph_ankle"].summary
    c = results["analytic_ankle"].summary
    p = g["parameters"]
    l1, l2 = p["toe_to_ankle_m"], p["toe_to_heel_m"]
    inverted = g["tendon_force_from_toe_force_inverted_lever_N"]
    paper = ref.PAPER_ANKLE_PIVOT_FORCE_N
    lines = [
        "| | bond graph | closed form |",
        "|---|---:|---:|",
        f"| peak toe force R [N] | {g['toe_reaction_force_peak_N']:.1f} | "
        f"{c['toe_reaction_force_peak_N']:.1f} |",
        f"| at time [s] | {g['toe_force_peak_time_s']:.4f} | {c['toe_force_peak_time_s']:.4f} |",
        f"| tendon force there [N] | {g['tendon_force_at_toe_force_peak_N']:.1f} | "
        f"{c['tendon_force_at_toe_force_peak_N']:.1f} |",
        f"| T = R l1/(l2 - l1) = 3R [N] | {g['tendon_force_from_toe_force_N']:.1f} | "
        f"{c['tendon_force_from_toe_force_N']:.1f} |",
        f"| T = R (l2 - l1)/l1 = R/3 (lever inverted) [N] | {inverted:.1f} | "
        f"{c['tendon_force_from_toe_force_inverted_lever_N']:.1f} |",
        "",
        f"With l1 = {l1:g} m (toe to ankle) and l2 = {l2:g} m (toe to heel), a rigid plate "
        f"balanced about the ankle gives T = R l1/(l2 - l1) = {l1 / (l2 - l1):.3g} R = "
        f"{g['tendon_force_from_toe_force_N']:.1f} N, the toe-pivot peak "
        f"({results['bondgraph'].summary['tendon_force_peak_N']:.1f} N on the bond graph): the "
        "choice of pivot does not change the answer. Reading the lever the other way round, "
        f"T = R (l2 - l1)/l1 = R/{l1 / (l2 - l1):.3g} = {inverted:.1f} N, is smaller by "
        f"(l1/(l2 - l1))^2 = {g['inverted_lever_factor']:.3g}. The paper's {paper:.0f} N is "
        f"{ref.EXPERIMENT_FORCE_N / paper:.2f} times below the experiment's "
        f"{ref.EXPERIMENT_FORCE_N:.0f} N (the paper says about {ref.PAPER_QUOTED_FACTOR:g}) and "
        f"{g['tendon_force_from_toe_force_N'] / paper:.2f} times below this model's 3R; the "
        f"inverted lever gives {inverted:.1f} N, {inverted / paper:.2f} of the paper's value. "
        "So the paper's low ankle-pivot force is what the lever ratio read upside down gives, "
        "not a property of the ankle pivot.",
    ]
    return "\n".join(lines)


FREE_COLUMNS = (
    ("MuJoCo, from rest", "mujoco_free"),
    ("OpenSim, from rest", "opensim_free"),
    ("bond graph, from rest", "bondgraph_free"),
    ("MuJoCo, counter-movement", "mujoco_free_cm"),
    ("OpenSim, counter-movement", "opensim_free_cm"),
    ("bond graph, counter-movement", "bondgraph_free_cm"),
)
# The engines side by side: (label, run-key suffix, summary key, format, scale, reference engine)
SIDE_BY_SIDE = (
    ("paper: peak tendon force [N]", "", "tendon_force_peak_N", "{:.3f}", 1.0, "analytic"),
    ("paper: time of the peak [s]", "", "tendon_force_peak_time_s", "{:.5f}", 1.0, "analytic"),
    ("paper: peak elongation [mm]", "", "tendon_elongation_peak_mm", "{:.4f}", 1.0, "analytic"),
    ("paper: energy stored [J]", "", "tendon_energy_stored_J", "{:.4f}", 1.0, "analytic"),
    ("paper: peak toe reaction [N]", "", "toe_reaction_force_peak_N", "{:.3f}", 1.0, "analytic"),
    ("free: take-off event [s]", "_free", "takeoff_event_time_s", "{:.5f}", 1.0, "bondgraph"),
    ("free: take-off speed [m/s]", "_free", "takeoff_velocity_m_per_s", "{:.5f}", 1.0, "bondgraph"),
    ("free: jump height [mm]", "_free", "jump_height_m", "{:.3f}", 1e3, "bondgraph"),
    ("free: tendon force at take-off [N]", "_free", "tendon_force_at_takeoff_N", "{:.2f}", 1.0,
     "bondgraph"),
    ("counter-movement: take-off event [s]", "_free_cm", "takeoff_event_time_s", "{:.5f}", 1.0,
     "bondgraph"),
    ("counter-movement: jump height [mm]", "_free_cm", "jump_height_m", "{:.3f}", 1e3,
     "bondgraph"),
)  # fmt: skip
FREE_ROWS = (
    ("take-off time [s]", "takeoff_time_s", "{:.4f}"),
    ("take-off reason", "takeoff_reason", "{}"),
    ("body speed at take-off [m/s]", "takeoff_velocity_m_per_s", "{:.3f}"),
    ("ballistic jump height v^2/(2g) [m]", "jump_height_m", "{:.4f}"),
    ("body height at take-off [m]", "takeoff_body_height_m", "{:.4f}"),
    ("peak tendon force reached [N]", "tendon_force_peak_N", "{:.1f}"),
    ("at time [s]", "tendon_force_peak_time_s", "{:.4f}"),
    ("peak tendon elongation [mm]", "tendon_elongation_peak_mm", "{:.2f}"),
    ("peak toe reaction [N]", "toe_reaction_force_peak_N", "{:.1f}"),
    ("muscle work in contact [J]", "muscle_work_J", "{:.2f}"),
    ("tendon energy stored [J]", "tendon_energy_stored_J", "{:.3f}"),
    ("tendon energy returned before take-off [J]", "tendon_energy_returned_J", "{:.3f}"),
    ("energy bookkeeping residual [% of muscle work]", "energy_closure_relative", "{:.3%}"),
)


def free_section(results: dict) -> str:
    """The report's free-jump section: take-off time [s], forces [N] and speed [m/s] per engine."""
    s = results["mujoco_free"].summary
    paper = results["mujoco"].summary
    if s.get("takeoff_time_s") is None:
        return (
            f"The free run reached no take-off within {s['duration_s']:.4f} s "
            f"(reason: {s['takeoff_reason']})."
        )
    columns = [(label, results[key].summary) for label, key in FREE_COLUMNS if key in results]
    lines = ["| | " + " | ".join(label for label, _ in columns) + " |"]
    lines.append("|---|" + "---:|" * len(columns))
    for label, key, fmt in FREE_ROWS:
        cells = ["-" if c.get(key) is None else fmt.format(c[key]) for _, c in columns]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    free_rows = results.get("free_rows", [])
    held = [r for r in free_rows if r.tolerance != float("inf")]
    load = results.get("load_finding")
    text = [
        "\n".join(lines),
        "",
        "When the force plate's inertia no longer holds the plate, the tendon force turns the "
        f"foot about the toe and lifts the body. Take-off ({s['takeoff_reason']}) comes at "
        f"{s['takeoff_time_s']:.4f} s, before the paper run's force peak at "
        f"{paper['tendon_force_peak_time_s']:.4f} s, so the tendon reaches "
        f"{s['tendon_force_peak_N']:.1f} N of the paper run's "
        f"{paper['tendon_force_peak_N']:.1f} N "
        f"({s['tendon_force_peak_N'] / paper['tendon_force_peak_N'] * 100:.1f} %). The toe "
        f"reaction rises to {s['toe_reaction_force_peak_N']:.1f} N while the body accelerates "
        f"upward, then falls; the body leaves at {s['takeoff_velocity_m_per_s']:.3f} m/s, "
        f"which would carry it {s['jump_height_m'] * 1e3:.1f} mm higher.",
    ]
    if free_rows:
        text += [
            "",
            f"{_listing([c for c, n in ENGINE_COLUMNS if any(r.engine == n for r in free_rows)])}"
            " against the free "
            "bond graph (same mechanism: plate mass and inertia, ankle pin, junction bead, rigid "
            "loop closure), up to take-off: "
            f"{sum(r.passed for r in held)} of {len(held)} held outputs within tolerance.",
            "",
            deviation_table(free_rows),
        ]
    if load:
        text += [
            "",
            f"**What load lets the paper's peak be reached in contact?** Bisection on the body "
            f"weight (mass = weight / 10 m/s^2) with MuJoCo: {load['body_weight_N']:.1f} N "
            f"({load['body_mass_kg']:.1f} kg) delays take-off to {load['takeoff_time_s']:.4f} s "
            f"({load['takeoff_reason']}), past the force peak, and the tendon reaches "
            f"{load['tendon_force_peak_in_contact_N']:.1f} N in contact; the jump is "
            f"{load['jump_height_m'] * 1e3:.1f} mm. Table 1's 400 N body leaves the plate first.",
        ]
    return "\n".join(text)


def _side_by_side_row(results, engines, row) -> str:
    label, suffix, key, fmt, scale, reference = row
    values = {}
    for _, name in engines:
        run = results.get(name + suffix)
        value = None if run is None else run.summary.get(key)
        values[name] = None if value is None else float(value) * scale
    cells = ["-" if values[n] is None else fmt.format(values[n]) for _, n in engines]
    ref = values.get(reference)
    worst = [
        (abs(v - ref) / abs(ref), n) for n, v in values.items() if v is not None and n != reference
    ]
    largest = "-"
    if ref and worst:
        deviation, name = max(worst)
        largest = f"{deviation:.2g} ({dict((n, c) for c, n in engines)[name]})"
    return f"| {label} | " + " | ".join(cells) + f" | {largest} |"


def engines_section(results: dict, rows, free_rows) -> str:
    """The engines side by side for the paper's peaks and the free jump, the largest relative
    deviation from the reference in each row (closed form for the paper reading, the free bond
    graph for the jump), then each engine's largest held deviation in `compare`."""
    engines = _engines(results)
    lines = [
        "| | " + " | ".join(label for label, _ in engines) + " | largest deviation |",
        "|---|" + "---:|" * (len(engines) + 1),
    ]
    lines += [_side_by_side_row(results, engines, row) for row in SIDE_BY_SIDE]
    lines += [
        "",
        "Each engine's largest deviation among the outputs `compare` holds (largest fraction of "
        "its tolerance):",
        "",
        "| engine | scenario | against | output | relative | tolerance |",
        "|---|---|---|---|---:|---:|",
    ]
    for scenario, group in (("paper", rows), ("free", free_rows)):
        for _, name in engines:
            held = [r for r in group if r.engine == name and r.tolerance not in (0, float("inf"))]
            if held:
                r = max(held, key=lambda r: r.relative / r.tolerance)
                unit = "absolute" if r.absolute else "of peak"
                lines.append(
                    f"| {r.engine} | {scenario} | {r.reference} | {r.column} | {r.relative:.3g} "
                    f"| {r.tolerance:.3g} ({unit}) |"
                )
    if "opensim_skipped" in results:
        lines += ["", results["opensim_skipped"] + "."]
    return "\n".join(lines)


def provenance_section() -> str:
    """The versions that made the report: no time stamp or host name, so that the report is
    regenerated byte for byte on the same installation."""
    lines = ["| | version |", "|---|---|"]
    lines += [f"| {name} | {value} |" for name, value in provenance().items()]
    return "\n".join(lines)


def report_files(clip: dict | None = None, make_clip: bool = True) -> list[str]:
    """Every file `write_report` writes into its folder: report.md, the figures and the clip."""
    clip = {**DEFAULT_CLIP, **(clip or {})}
    names = ["report.md", *fig.FIGURE_FILES]
    if make_clip:
        names.append(f"clip_{clip['scenario']}{clip.get('extension', '.gif')}")
    return names


def write_report(
    out_dir,
    clip: dict | None = None,
    make_clip: bool = True,
    progress: bool = True,
    runs=None,
    force: bool = True,
) -> Path:
    """Run everything (or take `runs` from `figures.collect_runs`), write figures, a clip and
    report.md under out_dir as one output set (`OutputSet`, owner "report": declared and
    checked before the runs, swapped in when all is written; `force=False` refuses files that
    exist); return report.md. progress: bars and log lines."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ArgumentError(f"<out> {str(out)!r} is a file; give a folder, e.g. <out> renders")
    outputs = OutputSet(out, report_files(clip, make_clip), force, owner="report")
    clip = check_clip(out, clip, make_clip)
    rows, results = runs if runs is not None else fig.collect_runs(progress)
    with outputs as staging:
        write_report_into(staging, clip, make_clip, progress, (rows, results))
    return out / "report.md"


def check_clip(out: Path, clip: dict | None, make_clip: bool) -> dict:
    """The clip's options with the defaults, checked (before any run); picks the GL backend."""
    clip = {**DEFAULT_CLIP, **(clip or {})}
    if make_clip:
        from mtc_mujoco.outputs import rendering

        extension = clip.get("extension", ".gif")
        options = {k: v for k, v in clip.items() if k != "extension"}
        rendering.check_options(out=out / f"clip_{clip['scenario']}{extension}", **options)
        rendering.choose_gl_backend()  # before mujoco is first imported by the runs
    return clip


def write_report_into(staging: Path, clip: dict, make_clip: bool, progress: bool, runs) -> Path:
    """Figures, the clip and report.md from `runs` into `staging` (an output set's folder)."""
    clip = dict(clip)
    start = time.perf_counter()
    rows, results = runs
    clip_path = staging / f"clip_{clip['scenario']}{clip.pop('extension', '.gif')}"
    paths = fig.make_figures(staging, results, progress)
    if make_clip:
        _render_clip(results, clip_path, clip, progress)
    # the Hill and optimal-jump sections show their own figures
    own = (HILL_FIGURE, HILL_CURVES_FIGURE, OPTIMAL_FIGURE)
    pngs = [p for p in paths if p.suffix == ".png" and p.stem not in own]
    parts = _body_parts(results, rows)
    parts += [f"![{p.stem}]({p.name}) ([SVG]({p.with_suffix('.svg').name}))\n" for p in pngs]
    if make_clip:
        parts += _clip_parts(clip_path, clip)
    parts += ["## Provenance", "", provenance_section(), ""]
    report = staging / "report.md"
    atomic_write(report, "\n".join(parts))
    if progress:
        log.info("wrote report.md in %.1f s", time.perf_counter() - start)
    return report


def _render_clip(results: dict, clip_path: Path, clip: dict, progress: bool) -> None:
    """Render the clip of the MuJoCo run of ``clip["scenario"]`` to ``clip_path``."""
    from mtc_mujoco.outputs import rendering

    if progress:
        log.info("[clip] %s", clip_path)
    rendering.render_clip(
        result=results[f"mujoco_{clip['scenario']}" if clip["scenario"] == "free" else "mujoco"],
        out=clip_path,
        progress=progress,
        **clip,
    )


def _body_parts(results: dict, rows) -> list[str]:
    """The report's lines from its title to the Figures heading: every section's markdown."""
    failed = [r for r in rows if not r.passed]
    paper_step = results["mujoco"].summary["timestep_s"]
    return [
        f"# Report: the toe-pivot muscle-tendon model, {_count(len(_engines(results)))} engines",
        "",
        "Generated by `mtc-mujoco report`; every number below is formatted from the runs' "
        "summaries (paper and experiment values are the references).",
        "",
        "## Paper scenario: each quantity against paper and experiment",
        "",
        f"{_listing([label for label, _ in _engines(results)]).capitalize()} on one time grid "
        f"(step {paper_step:g} s).",
        "",
        quantity_table(results),
        "",
        "## The engines side by side",
        "",
        engines_section(results, rows, results.get("free_rows", [])),
        "",
        "## Deviations between the engines (against the bond graph)",
        "",
        deviation_table(rows),
        "",
        f"{len(rows) - len(failed)} of {len(rows)} outputs within tolerance.",
        "",
        "## The ankle-pivot reading (Fig. 8)",
        "",
        ankle_section(results),
        "",
        "## The free scenario: the plate turns about the toe",
        "",
        free_section(results),
        "",
        "## The Hill muscle: fascicle and tendon in CM and NoCM jumps",
        "",
        hill_section(results, deviation_table),
        "",
        "## The optimal jump: predictive simulation by direct collocation",
        "",
        optimal_section(results["optimal"]),
        "",
        "## Figures",
        "",
    ]


def _clip_parts(clip_path: Path, clip: dict) -> list[str]:
    """The report's Clip section: the clip, its scenario, camera and slow-motion factor."""
    return [
        "## Clip",
        "",
        f"![MuJoCo clip]({clip_path.name}): {clip['scenario']} scenario, camera "
        f"{clip['camera']}, {clip['slowmo']:g}x slower than real time; the Achilles tendon's "
        "colour and width follow its force.",
        "",
    ]
