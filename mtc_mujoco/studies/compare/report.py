"""The report's sections on the engines: Table 1's quantities against the paper and the
experiment, the engines side by side, the deviations compare holds, and the ankle-pivot
reading (Fig. 8); all from the main job's runs (`core.report_section.MainRuns`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mtc_mujoco.core import reference as ref
from mtc_mujoco.core import tables
from mtc_mujoco.core.report_section import MainRuns, ReportSection
from mtc_mujoco.core.tables import QuantityRow
from mtc_mujoco.studies.compare.deviations import Deviation, deviation_cells

# Table 1's quantities: the summary key, the paper's value and the experiment's, in words
PAPER_ROWS = (
    QuantityRow(("tendon_force_peak_N",), f"{ref.PAPER_PEAK_TENDON_FORCE_N:.0f}",
                f"{ref.EXPERIMENT_FORCE_N:.0f} ± {ref.EXPERIMENT_FORCE_SD_N:.0f}"),
    QuantityRow(("tendon_force_peak_time_s",)),
    QuantityRow(("tendon_elongation_peak_mm",), f"{ref.PAPER_PEAK_TENDON_ELONGATION_MM:g}",
                f"about {ref.EXPERIMENT_ELONGATION_MM:.0f}"),
    QuantityRow(("tendon_velocity_max_m_per_s",), "largest after onset"),
    QuantityRow(("tendon_velocity_min_m_per_s",), "negative after peak"),
    QuantityRow(("tendon_power_max_W",), "positive first"),
    QuantityRow(("tendon_power_min_W",), "negative after"),
    QuantityRow(("tendon_energy_stored_J",)),
    QuantityRow(("toe_reaction_force_peak_N",)),
)
ENGINE_COLUMNS = (
    ("closed form", "analytic"),
    ("bond graph", "bondgraph"),
    ("MuJoCo", "mujoco"),
    ("OpenSim", "opensim"),  # optional: a column only where it is installed
)
# The engines side by side: (label, run-key suffix, summary key, format, scale, reference engine)
# (label, the run's name suffix, summary key, format, scale, the reference engine)
SideBySideRow = tuple[str, str, str, str, float, str]
SIDE_BY_SIDE: tuple[SideBySideRow, ...] = (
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


def count_words(n: int) -> str:
    """A small count in words ("three"), else its digits."""
    return {3: "three", 4: "four"}.get(n, str(n))


def listing(items: list[str]) -> str:
    """Items as "a, b and c"."""
    return ", ".join(items[:-1]) + f" and {items[-1]}" if len(items) > 1 else "".join(items)


def engines(runs: MainRuns) -> list[tuple[str, str]]:
    """(column heading, run name) of each engine the runs have."""
    return [(label, name) for label, name in ENGINE_COLUMNS if runs.run(name) is not None]


def quantity_table(runs: MainRuns) -> str:
    """Markdown table of Table 1's quantities: paper, experiment and every engine."""
    columns = [(label, runs.runs()[name].summary) for label, name in engines(runs)]
    return tables.quantity_table(PAPER_ROWS, columns, right_align=True)


def deviation_table(rows: Sequence[Deviation]) -> str:
    """Markdown table of the deviation rows: each engine's output against its reference
    (`deviations.deviation_cells`)."""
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


def paper_text(runs: MainRuns, data: Any = None) -> str:
    """The paper scenario's section: the engines on one grid, Table 1's quantities."""
    step = runs.mujoco.summary["timestep_s"]
    return "\n".join([
        f"{listing([label for label, _ in engines(runs)]).capitalize()} on one time grid "
        f"(step {step:g} s).",
        "",
        quantity_table(runs),
    ])


def _side_by_side_row(runs: MainRuns, columns: Sequence[tuple[str, str]],
                      row: SideBySideRow) -> str:
    label, suffix, key, fmt, scale, reference = row
    values = {}
    for _, name in columns:
        run = runs.run(name + suffix)
        value = None if run is None else run.summary.get(key)
        values[name] = None if value is None else float(value) * scale
    cells = ["-" if values[n] is None else fmt.format(values[n]) for _, n in columns]
    ref_value = values.get(reference)
    worst = [(abs(v - ref_value) / abs(ref_value), n) for n, v in values.items()
             if v is not None and n != reference] if ref_value else []
    largest = "-"
    if ref_value and worst:
        deviation, name = max(worst)
        largest = f"{deviation:.2g} ({dict((n, c) for c, n in columns)[name]})"
    return f"| {label} | " + " | ".join(cells) + f" | {largest} |"


def engines_text(runs: MainRuns, data: Any = None) -> str:
    """The engines side by side for the paper's peaks and the free jump, the largest relative
    deviation from the reference in each row (closed form for the paper reading, the free bond
    graph for the jump), then each engine's largest held deviation in `compare`."""
    columns = engines(runs)
    lines = [
        "| | " + " | ".join(label for label, _ in columns) + " | largest deviation |",
        "|---|" + "---:|" * (len(columns) + 1),
    ]
    lines += [_side_by_side_row(runs, columns, row) for row in SIDE_BY_SIDE]
    lines += [
        "",
        "Each engine's largest deviation among the outputs `compare` holds (largest fraction of "
        "its tolerance):",
        "",
        "| engine | scenario | against | output | relative | tolerance |",
        "|---|---|---|---|---:|---:|",
    ]
    for scenario, group in (("paper", runs.rows), ("free", runs.free_rows)):
        for _, name in columns:
            held = [r for r in group if r.engine == name and r.tolerance not in (0, float("inf"))]
            if held:
                r = max(held, key=lambda r: r.relative / r.tolerance)
                unit = "absolute" if r.absolute else "of peak"
                lines.append(
                    f"| {r.engine} | {scenario} | {r.reference} | {r.column} | {r.relative:.3g} "
                    f"| {r.tolerance:.3g} ({unit}) |"
                )
    if runs.opensim_skipped is not None:
        lines += ["", runs.opensim_skipped + "."]
    return "\n".join(lines)


def deviations_text(runs: MainRuns, data: Any = None) -> str:
    """Every deviation row of the paper scenario and how many are within tolerance."""
    failed = [r for r in runs.rows if not r.passed]
    return (deviation_table(runs.rows) + "\n\n"
            f"{len(runs.rows) - len(failed)} of {len(runs.rows)} outputs within tolerance.")


def ankle_text(runs: MainRuns, data: Any = None) -> str:
    """The ankle-pivot section: toe force R [N] and T = 3R against the paper's reading."""
    g = runs.bondgraph_ankle.summary
    c = runs.analytic_ankle.summary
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
        f"({runs.bondgraph.summary['tendon_force_peak_N']:.1f} N on the bond graph): the "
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


SECTIONS = (
    ReportSection(name="paper", order=100, text=paper_text,
                  heading="Paper scenario: each quantity against paper and experiment"),
    ReportSection(name="engines", order=200, text=engines_text,
                  heading="The engines side by side"),
    ReportSection(name="deviations", order=300, text=deviations_text,
                  heading="Deviations between the engines (against the bond graph)"),
    ReportSection(name="ankle", order=400, text=ankle_text,
                  heading="The ankle-pivot reading (Fig. 8)"),
)
