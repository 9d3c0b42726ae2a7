"""The main job: every engine and reading, one folder per run, a table, figures, a clip, a report.

The runs are made once, as one task graph on every core (`outputs.main_job`), and feed the run
folders, the table and the report alike.
"""

from __future__ import annotations

import math
from pathlib import Path

from mtc_mujoco.core import reference as ref
from mtc_mujoco.core.files import json_text, write_files
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import RESULT_FILES
from mtc_mujoco.core.tables import QuantityRow, quantity_table
from mtc_mujoco.core.tasks import check_jobs
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import failures_at_run_time

# run folder -> the run's name in `MainRuns`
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
# reproduction.md's table: Table 1's rows (the report's), then the rows only some runs have
EXTRA_ROWS = (
    QuantityRow(("tendon_force_from_toe_force_N",)),
    QuantityRow(("tendon_force_from_toe_force_inverted_lever_N",), "350"),
    QuantityRow(("takeoff_time_s",)),
    QuantityRow(("takeoff_reason",)),
)
REPORT_FILES = ["reproduction.md", "reproduction.json", "report.md"]
# The main job's files in all: 4.1 MiB measured (the clip 1.5 MiB, the figures' SVGs most of
# the rest), kept above; checked against the room on --out's file system before any run.
OUTPUT_BYTES = 8 * 2**20

# The front page's headline table: (column heading, run folder) and its rows (summary keys
# shown as "a / b", paper, experiment); README.md holds this table as `headline_table` makes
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
    QuantityRow(("tendon_force_peak_N",), f"{ref.PAPER_PEAK_TENDON_FORCE_N:.0f}",
                f"{ref.EXPERIMENT_FORCE_N:.0f} ± {ref.EXPERIMENT_FORCE_SD_N:.0f}"),
    QuantityRow(("tendon_force_peak_time_s",), f"π/(2ω) = {math.pi / (2 * _OMEGA):.4f}", "–"),
    QuantityRow(("tendon_elongation_peak_mm",), f"{ref.PAPER_PEAK_TENDON_ELONGATION_MM:g}",
                f"about {ref.EXPERIMENT_ELONGATION_MM:.0f}"),
    QuantityRow(("tendon_velocity_max_m_per_s", "tendon_velocity_min_m_per_s"),
                "largest after onset, then negative", "–"),
    QuantityRow(("tendon_power_max_W", "tendon_power_min_W"), "positive, then negative", "–"),
    QuantityRow(("tendon_energy_stored_J",), "–", "–"),
    QuantityRow(("toe_reaction_force_peak_N",), "–", "–"),
    QuantityRow(("tendon_force_from_toe_force_N", "tendon_force_from_toe_force_inverted_lever_N"),
                f"{ref.PAPER_ANKLE_PIVOT_FORCE_N:.0f} (ankle pivot)", "–"),
    QuantityRow(("takeoff_time_s",), "–", "–"),
    QuantityRow(("jump_height_m",), "–", "–"),
)
HEADLINE_HEADING = "## The paper's values beside the reproduced ones"


def headline_table(summaries: dict[str, dict]) -> str:
    """The front page's table of the paper's values against every engine (`HEADLINE_ROWS` by
    `HEADLINE_COLUMNS`), from run summaries by folder name; columns of runs not given (OpenSim
    not installed) are left out, and a cell a run does not report is "–"."""
    columns = [(head, summaries[folder]) for head, folder in HEADLINE_COLUMNS
               if folder in summaries]
    return quantity_table(HEADLINE_ROWS, columns, experiment="experiment (Kawakami 2002)",
                          missing="–")


def table(summaries: dict[str, dict]) -> str:
    """Markdown table of Table 1's quantities (and the extra rows) for each named summary."""
    from mtc_mujoco.studies.compare.report import PAPER_ROWS

    return quantity_table((*PAPER_ROWS, *EXTRA_ROWS), list(summaries.items()))


def output_files() -> list[str]:
    """Every file the main job writes into its folder, relative to it."""
    from mtc_mujoco.outputs import report

    runs = [f"{folder}/{name}" for folder in RUNS for name in RESULT_FILES]
    return runs + REPORT_FILES + report.report_files()


def reproduce(out: Path, force: bool = False, jobs: int | None = None) -> int:
    """Every run, the table, figures, clip and report into `out`, replaced as one set, on
    ``jobs`` worker processes (default every core; the files are the same for any number).

    Every file is declared and checked before the runs, written into a staging folder inside
    `out` and swapped in when all is done (`OutputSet`, owner "reproduce"), so an interrupted or
    failed job leaves `out` as it was; files in `out` the job does not write are left alone.
    """
    from mtc_mujoco.outputs import report

    out = Path(out)
    jobs = check_jobs(jobs)
    outputs = OutputSet(out, output_files(), force, owner="reproduce", size_bytes=OUTPUT_BYTES)
    clip = report.check_clip(out, None, True)  # and the GL backend, before mujoco is imported
    with failures_at_run_time(), outputs as staging:
        job = report.write_report_into(staging, clip, jobs, studies=True, desc="reproduce")
        summaries = {}
        for folder, name in RUNS.items():
            run = job.runs.run(name)
            if run is None:  # OpenSim, not installed
                continue
            write_files(staging / folder, run.files())
            summaries[folder] = run.summary
        text = table(summaries)
        heading = "# Reproduction of the paper's values\n\n"
        headline = f"\n{HEADLINE_HEADING}\n\n{headline_table(summaries)}\n"
        write_files(staging, {"reproduction.md": heading + text + "\n" + headline,
                              "reproduction.json": json_text(summaries)})
        print(text)
    print(f"wrote {out}/reproduction.md, report.md, figures, a clip and one folder per run")
    return 0
