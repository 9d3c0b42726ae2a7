"""The main job: every engine and reading, one folder per run, a table, figures, a clip, a report.

The runs are made once (`figures.collect_runs`) and feed the run folders, the table and the
report alike.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from mtc_mujoco.core import reference as ref
from mtc_mujoco.core.files import write_files
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import RESULT_FILES
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import failures_at_run_time

# run folder -> key in figures.collect_runs' results
RUNS = {
    "analytic_toe": "analytic",
    "bondgraph_toe": "bondgraph",
    "analytic_ankle": "analytic_ankle",
    "bondgraph_ankle": "bondgraph_ankle",
    "mujoco_paper": "mujoco",
    "mujoco_free": "mujoco_free",
    "opensim_paper": "opensim",  # the optional OpenSim: written when it is installed
    "opensim_free": "opensim_free",
}
# The report's quantity rows (label, summary key, paper, experiment, format), then the rows that
# only some runs have.
EXTRA_ROWS = (
    ("T read from toe force, 3R [N]", "tendon_force_from_toe_force_N", "-", "-", "{:.1f}"),
    (
        "T, lever inverted, R/3 [N]",
        "tendon_force_from_toe_force_inverted_lever_N",
        "350",
        "-",
        "{:.1f}",
    ),
    ("take-off time [s]", "takeoff_time_s", "-", "-", "{:.4f}"),
    ("take-off reason", "takeoff_reason", "-", "-", "{}"),
)
REPORT_FILES = ["reproduction.md", "reproduction.json", "report.md"]
# The main job's files in all: 4.1 MiB measured (the clip 1.5 MiB, the figures' SVGs most of
# the rest), kept above; checked against the room on --out's file system before any run.
OUTPUT_BYTES = 8 * 2**20

# The front page's headline table: (column heading, run folder) and (label, summary keys shown
# as "a / b", paper, experiment, format); README.md holds this table as `headline_table` makes
# it (tests/test_readme.py runs the engines and compares).
HEADLINE_COLUMNS = (
    ("closed form", "analytic_toe"),
    ("bond graph, toe", "bondgraph_toe"),
    ("bond graph, ankle", "bondgraph_ankle"),
    ("MuJoCo, paper", "mujoco_paper"),
    ("MuJoCo, free", "mujoco_free"),
    ("OpenSim, paper", "opensim_paper"),
    ("OpenSim, free", "opensim_free"),
)
_OMEGA = Parameters().force_frequency_rad_per_s
HEADLINE_ROWS = (
    ("peak tendon force [N]", ("tendon_force_peak_N",), f"{ref.PAPER_PEAK_TENDON_FORCE_N:.0f}",
     f"{ref.EXPERIMENT_FORCE_N:.0f} ± {ref.EXPERIMENT_FORCE_SD_N:.0f}", "{:.1f}"),
    ("time of the peak [s]", ("tendon_force_peak_time_s",),
     f"π/(2ω) = {math.pi / (2 * _OMEGA):.4f}", "–", "{:.4f}"),
    ("peak tendon elongation [mm]", ("tendon_elongation_peak_mm",),
     f"{ref.PAPER_PEAK_TENDON_ELONGATION_MM:g}", f"about {ref.EXPERIMENT_ELONGATION_MM:.0f}",
     "{:.2f}"),
    ("max / min tendon speed [m/s]",
     ("tendon_velocity_max_m_per_s", "tendon_velocity_min_m_per_s"),
     "largest after onset, then negative", "–", "{:.4f}"),
    ("max / min tendon power [W]", ("tendon_power_max_W", "tendon_power_min_W"),
     "positive, then negative", "–", "{:.2f}"),
    ("energy stored in the tendon [J]", ("tendon_energy_stored_J",), "–", "–", "{:.3f}"),
    ("peak toe reaction [N]", ("toe_reaction_force_peak_N",), "–", "–", "{:.1f}"),
    ("tendon force read from the toe force, 3R / R/3 [N]",
     ("tendon_force_from_toe_force_N", "tendon_force_from_toe_force_inverted_lever_N"),
     f"{ref.PAPER_ANKLE_PIVOT_FORCE_N:.0f} (ankle pivot)", "–", "{:.1f}"),
    ("take-off [s]", ("takeoff_time_s",), "–", "–", "{:.4f}"),
    ("jump height [mm]", ("jump_height_mm",), "–", "–", "{:.1f}"),
)
HEADLINE_HEADING = "## The paper's values beside the reproduced ones"


def headline_table(summaries: dict[str, dict]) -> str:
    """The front page's table of the paper's values against every engine (`HEADLINE_ROWS` by
    `HEADLINE_COLUMNS`), from run summaries by folder name; columns of runs not given (OpenSim
    not installed) are left out, and a cell a run does not report is "–"."""
    columns = [(head, folder) for head, folder in HEADLINE_COLUMNS if folder in summaries]
    lines = [
        "| quantity | paper | experiment (Kawakami 2002) | "
        + " | ".join(head for head, _ in columns) + " |",
        "|" + "---|" * (3 + len(columns)),
    ]
    for label, keys, paper, experiment, fmt in HEADLINE_ROWS:
        cells = []
        for _, folder in columns:
            summary = dict(summaries[folder])
            if "jump_height_m" in summary:
                summary["jump_height_mm"] = summary["jump_height_m"] * 1e3
            values = [summary.get(key) for key in keys]
            cells.append("–" if None in values else " / ".join(fmt.format(v) for v in values))
        lines.append(f"| {label} | {paper} | {experiment} | {' | '.join(cells)} |")
    return "\n".join(lines)


def table(summaries: dict[str, dict]) -> str:
    """Markdown table of Table 1's quantities (and the extra rows) for each named summary."""
    from mtc_mujoco.outputs.report import TABLE

    names = list(summaries)
    head = f"| quantity | paper | experiment | {' | '.join(names)} |"
    lines = [head, "|" + "---|" * (3 + len(names))]
    for label, key, paper, experiment, fmt in (*TABLE, *EXTRA_ROWS):
        cells = []
        for name in names:
            value = summaries[name].get(key)
            cells.append("-" if value is None else fmt.format(value))
        lines.append(f"| {label} | {paper} | {experiment} | {' | '.join(cells)} |")
    return "\n".join(lines)


def output_files() -> list[str]:
    """Every file the main job writes into its folder, relative to it."""
    from mtc_mujoco.outputs import report

    runs = [f"{folder}/{name}" for folder in RUNS for name in RESULT_FILES]
    return runs + REPORT_FILES + report.report_files()


def reproduce(out: Path, force: bool = False) -> int:
    """Every run, the table, figures, clip and report into `out`, replaced as one set.

    Every file is declared and checked before the runs, written into a staging folder inside
    `out` and swapped in when all is done (`OutputSet`, owner "reproduce"), so an interrupted or
    failed job leaves `out` as it was; files in `out` the job does not write are left alone.
    """
    from mtc_mujoco.outputs import figures, report

    out = Path(out)
    outputs = OutputSet(out, output_files(), force, owner="reproduce", size_bytes=OUTPUT_BYTES)
    clip = report.check_clip(out, None, True)  # and the GL backend, before mujoco is imported
    rows, results = figures.collect_runs(optimal=True)
    with failures_at_run_time(), outputs as staging:
        summaries = {}
        for folder, key in RUNS.items():
            if key not in results:  # OpenSim, not installed
                continue
            write_files(staging / folder, results[key].files())
            summaries[folder] = results[key].summary
        text = table(summaries)
        heading = "# Reproduction of the paper's values\n\n"
        headline = f"\n{HEADLINE_HEADING}\n\n{headline_table(summaries)}\n"
        texts = {
            "reproduction.md": heading + text + "\n" + headline,
            "reproduction.json": json.dumps(summaries, indent=2) + "\n",
        }
        write_files(staging, texts)
        print(text)
        report.write_report_into(staging, clip, True, True, (rows, results))
    print(f"wrote {out}/reproduction.md, report.md, figures, a clip and one folder per run")
    return 0
