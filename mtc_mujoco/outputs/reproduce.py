"""The main job: every engine and reading, one folder per run, a table, figures, a clip, a report.

The runs are made once (`figures.collect_runs`) and feed the run folders, the table and the
report alike.
"""

from __future__ import annotations

import json
from pathlib import Path

from mtc_mujoco.core.files import write_files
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
    outputs = OutputSet(out, output_files(), force, owner="reproduce")
    clip = report.check_clip(out, None, True)  # and the GL backend, before mujoco is imported
    rows, results = figures.collect_runs()
    with failures_at_run_time(), outputs as staging:
        summaries = {}
        for folder, key in RUNS.items():
            if key not in results:  # OpenSim, not installed
                continue
            write_files(staging / folder, results[key].files())
            summaries[folder] = results[key].summary
        text = table(summaries)
        heading = "# Reproduction of the paper's values\n\n"
        texts = {
            "reproduction.md": heading + text + "\n",
            "reproduction.json": json.dumps(summaries, indent=2) + "\n",
        }
        write_files(staging, texts)
        print(text)
        report.write_report_into(staging, clip, True, True, (rows, results))
    print(f"wrote {out}/reproduction.md, report.md, figures, a clip and one folder per run")
    return 0
