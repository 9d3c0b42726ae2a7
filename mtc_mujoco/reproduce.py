"""The main job: every engine and reading of the paper, written under one folder, with a table."""

from __future__ import annotations

import json
from pathlib import Path

from mtc_mujoco.output import check_output_dir
from mtc_mujoco.results import RESULT_FILES, atomic_write
from mtc_mujoco.simulate import simulate

RUNS = (
    # (folder, scenario, engine, pivot)
    ("analytic_toe", "paper", "analytic", "toe"),
    ("bondgraph_toe", "paper", "bondgraph", "toe"),
    ("bondgraph_ankle", "paper", "bondgraph", "ankle"),
    ("mujoco_paper", "paper", "mujoco", "toe"),
    ("mujoco_free", "free", "mujoco", "toe"),
)
ROWS = (
    ("peak tendon force [N]", "tendon_force_peak_N", "2600", "3081 +- 667", "{:.1f}"),
    ("peak time [s]", "tendon_force_peak_time_s", "pi/(2w) = 0.2856", "-", "{:.4f}"),
    ("peak tendon elongation [mm]", "tendon_elongation_peak_mm", "25.8", "about 30", "{:.2f}"),
    ("max tendon speed [m/s]", "tendon_velocity_max_m_per_s", "right after onset", "-", "{:.4f}"),
    ("min tendon speed [m/s]", "tendon_velocity_min_m_per_s", "negative after peak", "-", "{:.4f}"),
    ("max tendon power [W]", "tendon_power_max_W", "positive first", "-", "{:.2f}"),
    ("min tendon power [W]", "tendon_power_min_W", "negative after", "-", "{:.2f}"),
    ("energy stored [J]", "tendon_energy_stored_J", "-", "-", "{:.3f}"),
    ("peak toe reaction [N]", "toe_reaction_force_peak_N", "-", "-", "{:.1f}"),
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


def table(summaries: dict[str, dict]) -> str:
    names = list(summaries)
    head = f"| quantity | paper | experiment | {' | '.join(names)} |"
    lines = [head, "|" + "---|" * (3 + len(names))]
    for label, key, paper, experiment, fmt in ROWS:
        cells = []
        for name in names:
            value = summaries[name].get(key)
            cells.append("-" if value is None else fmt.format(value))
        lines.append(f"| {label} | {paper} | {experiment} | {' | '.join(cells)} |")
    return "\n".join(lines)


def reproduce(out: Path, force: bool = False) -> int:
    out = Path(out)
    names = [f"{folder}/{name}" for folder, *_ in RUNS for name in RESULT_FILES]
    check_output_dir(out, names + ["reproduction.md", "reproduction.json"], force)
    summaries = {}
    for i, (folder, scenario, engine, pivot) in enumerate(RUNS, 1):
        print(
            f"[{i}/{len(RUNS)}] {engine} engine, {scenario} scenario, {pivot} pivot ...", flush=True
        )
        result = simulate(scenario, engine, pivot)
        result.write(out / folder)
        summaries[folder] = result.summary
    text = table(summaries)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "reproduction.md", "# Reproduction of the paper's values\n\n" + text + "\n")
    atomic_write(out / "reproduction.json", json.dumps(summaries, indent=2) + "\n")
    print(text)
    print(f"wrote {out}/reproduction.md, reproduction.json and one folder per run")
    return 0
