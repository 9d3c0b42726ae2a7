"""The report's maximal-effort jumps: the Hill muscle under u = 1 (hill_activation "maximal")
beside Eq. 1's jump, from rest and with the counter-movement, in MuJoCo and the bond graph; the
fibre and tendon length changes and powers; the take-off rule and what its plantar-flexion
limit does to the flight."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from mtc_mujoco.core.parameters import DEFAULT_PLANTARFLEXION_LIMIT_RAD
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.tasks import Task, run_here
from mtc_mujoco.studies.hill.options import HillOptions

if TYPE_CHECKING:  # imported where used: compare imports the engines
    from mtc_mujoco.studies.compare.engines import Comparison

STARTS = (("rest", False), ("counter-movement", True))


@dataclass(frozen=True, kw_only=True)
class ChoicesSensitivity:
    """The Morris design over the options' ranges: its index rows (sensitivity.csv's), how its
    points take off (reason: count), their flights and highest points [m], and the Thelen
    tendon's maximal efforts by start."""

    rows: list[dict[str, Any]]
    reasons: Counter[str]
    flights_m: list[float]
    rises_m: list[float]
    thelen: dict[str, Result]


@dataclass(frozen=True, kw_only=True)
class MaximalJumps:
    """The maximal-effort runs: MuJoCo against the bond graph by start ("rest",
    "counter-movement"), MuJoCo at the other plantar-flexion limits by (start, limit in deg),
    the sensitivity of the jump to the Hill choices, and the options they ran under."""

    options: HillOptions
    comparisons: dict[str, Comparison]
    limits: dict[tuple[str, float], Result]
    sensitivity: ChoicesSensitivity


def run_choices_sensitivity(options: HillOptions, threads: int | None = None
                            ) -> ChoicesSensitivity:
    """Morris over the options' ranges for the maximal effort from rest (MuJoCo, on ``threads``
    worker processes, default every core), and the Thelen tendon in place of the quadratic
    law, from rest and with the counter-movement."""
    import csv
    import tempfile
    from pathlib import Path

    from mtc_mujoco.engines.simulate import simulate
    from mtc_mujoco.studies.sensitivity.analysis import run_sensitivity

    with tempfile.TemporaryDirectory() as folder:
        report = run_sensitivity("free", "mujoco", "morris", list(options.sensitivity_ranges),
                                 options.sensitivity_trajectories,
                                 list(options.sensitivity_outputs), folder, threads=threads,
                                 progress=False, muscle_model="hill", hill_activation="maximal")
        with open(Path(folder) / "sweep.csv", newline="") as handle:
            points = list(csv.DictReader(handle))
    return ChoicesSensitivity(
        rows=[row.as_dict() for row in report.rows],
        reasons=Counter(row["takeoff_reason"] for row in points),
        flights_m=[float(row["jump_height_m"]) for row in points if row["jump_height_m"]],
        rises_m=[float(row["body_rise_peak_m"]) for row in points],
        thelen={name: simulate("free", "mujoco", muscle_model="hill", hill_activation="maximal",
                               tendon_law="thelen", counter_movement=cm) for name, cm in STARTS},
    )


def tasks(options: HillOptions | None = None) -> list[Task]:
    """The maximal-effort runs as tasks of the main job: compare (MuJoCo and the graph on one
    grid) from rest and with the counter-movement, MuJoCo at the other plantar-flexion limits,
    and the sensitivity of the jump to the Hill choices; "hill.jumps" gives `MaximalJumps`."""
    options = options or HillOptions()
    out = []
    for name, cm in STARTS:
        out.append(Task(key=f"hill.jumps.{name}", call=_maximal_comparison, args=(cm,),
                        library="opensim", label=f"the Hill muscle: maximal effort, {name}",
                        cost_s=8.0))
        out += [Task(key=f"hill.jumps.{name}.{limit:g}", call=_maximal_run, args=(cm, limit),
                     label=f"the Hill muscle: maximal effort, {name}, limit {limit:g} deg",
                     cost_s=2.0) for limit in options.other_limits_deg]
    # one process: the task is one of the main job's, which runs on every core already
    out.append(Task(key="hill.jumps.sensitivity", call=run_choices_sensitivity, args=(options, 1),
                    label="the Hill muscle: Morris sensitivity of the maximal effort",
                    cost_s=30.0))
    return [*out, Task(key="hill.jumps", call=_jumps, args=(options,),
                       needs=tuple(t.key for t in out), here=True)]


def collect(options: HillOptions | None = None) -> MaximalJumps:
    """`tasks`' `MaximalJumps`, its runs made in this process."""
    return run_here(tasks(options))["hill.jumps"]


def _maximal_comparison(cm: bool) -> Comparison:
    from mtc_mujoco.studies.compare.engines import compare

    return compare("free", muscle_model="hill", hill_activation="maximal", counter_movement=cm)


def _maximal_run(cm: bool, limit_deg: float) -> Result:
    from mtc_mujoco.engines.simulate import simulate

    return simulate("free", "mujoco", muscle_model="hill", hill_activation="maximal",
                    counter_movement=cm, plantarflexion_limit_rad=math.radians(limit_deg))


def _jumps(options: HillOptions, *results: Any) -> MaximalJumps:
    """`MaximalJumps` from the tasks' results, in `tasks`' order."""
    comparisons, limits = {}, {}
    it = iter(results)
    for name, _ in STARTS:
        comparisons[name] = next(it)
        for limit in options.other_limits_deg:
            limits[(name, limit)] = next(it)
    return MaximalJumps(options=options, comparisons=comparisons, limits=limits,
                        sensitivity=next(it))


def highest_point_m(result: Result) -> float:
    """The body's highest point above its start [m] (`body_rise_peak_m`: its rise in contact
    plus the flight)."""
    return result.summary["body_rise_peak_m"]


def _change_mm(ts: dict[str, np.ndarray], column: str) -> float:
    return float(ts[column][-1] - ts[column][0]) * 1e3


def _cells(result: Result) -> dict[str, str]:
    """One run's column of the jump table (text cells by row label)."""
    s, ts = result.summary, result.timeseries
    hill = "fibre_length_m" in ts
    peak_ce = f"{np.max(ts['contractile_power_W']):.0f}" if hill else "-"
    fibre = f"{_change_mm(ts, 'fibre_length_m'):+.2f}" if hill else "-"
    tendon = f"{_change_mm(ts, 'tendon_elongation_m'):+.2f}"
    return {
        "take-off time [s] (reason)": f"{s['takeoff_time_s']:.4f} ({s['takeoff_reason']})",
        "take-off speed [m/s]": f"{s['takeoff_velocity_m_per_s']:.3f}",
        "flight v^2/2g [mm]": f"{s['jump_height_m'] * 1e3:.2f}",
        "highest point above the start [mm]": f"{highest_point_m(result) * 1e3:.1f}",
        "largest body speed in contact [m/s]": f"{np.max(ts['body_velocity_m_per_s']):.3f}",
        "peak tendon force [N]": f"{s['tendon_force_peak_N']:.1f}",
        "fibre length change to take-off [mm]": fibre,
        "tendon elongation change to take-off [mm]": tendon,
        "peak contractile power [W]": peak_ce,
        "tendon power, largest / smallest [W]":
            f"{s['tendon_power_max_W']:.0f} / {s['tendon_power_min_W']:.0f}",
        "muscle work in contact [J]": f"{s['muscle_work_J']:.2f}",
        "tendon energy stored / returned [J]":
            f"{s['tendon_energy_stored_J']:.2f} / {s['tendon_energy_returned_J']:.2f}",
    }


def jump_table(results: dict[str, Any]) -> str:
    """Eq. 1's jump and the maximal-effort jump side by side (MuJoCo, and the graph beside)."""
    jumps = results["hill"].jumps.comparisons
    columns = (
        ("Eq. 1, rest (MuJoCo)", results["mujoco_free"]),
        ("Eq. 1, CM (MuJoCo)", results["mujoco_free_cm"]),
        ("maximal, rest (MuJoCo)", jumps["rest"].results["mujoco"]),
        ("maximal, rest (graph)", jumps["rest"].results["bondgraph"]),
        ("maximal, CM (MuJoCo)", jumps["counter-movement"].results["mujoco"]),
        ("maximal, CM (graph)", jumps["counter-movement"].results["bondgraph"]),
    )
    cells = [_cells(r) for _, r in columns]
    lines = ["| | " + " | ".join(label for label, _ in columns) + " |",
             "|---|" + "---:|" * len(columns)]
    for label in cells[0]:
        lines.append(f"| {label} | " + " | ".join(c[label] for c in cells) + " |")
    return "\n".join(lines)


def agreement_table(results: dict[str, Any]) -> str:
    """MuJoCo against the graph for the maximal-effort jumps: the jump's held rows."""
    lines = ["| start | output | MuJoCo | bond graph | deviation | tolerance | result |",
             "|---|---|---:|---:|---:|---:|---|"]
    keys = ("takeoff_time_s", "tendon_force_peak_N", "jump_height_m")
    for name, _ in STARTS:
        comparison = results["hill"].jumps.comparisons[name]
        rows = {r.column: r for r in comparison.rows}
        for key in keys:
            r = rows[key]
            a, b = (comparison.results[e].summary[key] for e in ("mujoco", "bondgraph"))
            tolerance = f"{r.tolerance:.3g}" + ("" if r.absolute else " of it")
            lines.append(f"| {name} | {key} | {a:.6g} | {b:.6g} | {r.max_abs:.3g} | "
                         f"{tolerance} | {'ok' if r.passed else 'FAIL'} |")
    return "\n".join(lines)


def limit_table(results: dict[str, Any]) -> str:
    """The maximal-effort jump (MuJoCo) under plantar-flexion limits of 30, 40 and 50 deg."""
    jumps = results["hill"].jumps
    limits = (*jumps.options.other_limits_deg, math.degrees(DEFAULT_PLANTARFLEXION_LIMIT_RAD))
    lines = ["| limit [deg] | start | take-off [s] (reason) | take-off speed [m/s] | "
             "flight [mm] | highest point above the start [mm] |", "|---|---|---:|---:|---:|---:|"]
    for limit in limits:
        for name, _ in STARTS:
            run = jumps.limits.get((name, limit)) or jumps.comparisons[name].results["mujoco"]
            c = _cells(run)
            lines.append(f"| {limit:.0f} | {name} | {c['take-off time [s] (reason)']} | "
                         f"{c['take-off speed [m/s]']} | {c['flight v^2/2g [mm]']} | "
                         f"{c['highest point above the start [mm]']} |")
    return "\n".join(lines)


def _rule_paragraph(results: dict[str, Any]) -> str:
    """What the plantar-flexion limit does to the maximal-effort flight, from the runs."""
    jumps = results["hill"].jumps
    rest, cm = (jumps.comparisons[n].results["mujoco"] for n, _ in STARTS)
    low = jumps.options.other_limits_deg[0]
    rest_low, cm_low = jumps.limits[("rest", low)], jumps.limits[("counter-movement", low)]
    flights = [r.summary["jump_height_m"] for r in (rest, cm, rest_low, cm_low)]
    lower = flights[1] < flights[0]
    return (
        "**The take-off rule** (`core/takeoff.py`, both engines): the foot leaves the ground at "
        "the first of the toe's vertical reaction reaching zero or the plate reaching the "
        f"plantar-flexion limit ({math.degrees(DEFAULT_PLANTARFLEXION_LIMIT_RAD):.0f} deg by "
        "default); the flight is v^2/2g with v the body's speed at the first sample at or past "
        "it. Under maximal effort the body's speed peaks early in contact ("
        f"{np.max(rest.timeseries['body_velocity_m_per_s']):.3f} m/s from rest, "
        f"{np.max(cm.timeseries['body_velocity_m_per_s']):.3f} m/s with the counter-movement) "
        "and falls while the fibres, shortening towards the end of their force-length range, "
        "pull less, but the toe keeps a positive reaction, so the foot turns on to the limit. "
        "The flight therefore measures how much speed is left at the limit: with the "
        f"counter-movement it is {flights[1] * 1e3:.2f} mm against {flights[0] * 1e3:.2f} mm "
        "from rest, "
        + ("lower, " if lower else "higher, ")
        + f"while the body's highest point is {highest_point_m(cm) * 1e3:.1f} mm against "
        f"{highest_point_m(rest) * 1e3:.1f} mm above its start and its largest speed is higher. "
        f"With the limit at {low:.0f} deg the foot stops nearer the speed peak and the flights "
        f"are {flights[3] * 1e3:.2f} mm (CM) and {flights[2] * 1e3:.2f} mm (rest)"
        + (": the counter-movement's flight comes out lower only because of the limit at which "
           "the rule takes off." if lower and flights[3] > flights[2] else ".")
    )


def sensitivity_section(results: dict[str, Any]) -> str:
    """The Morris table (mu*, the mean |elementary effect| over a range's width, with its 95 %
    half-width) and what it says about a jump-height claim."""
    sens: ChoicesSensitivity = results["hill"].jumps.sensitivity
    options: HillOptions = results["hill"].jumps.options
    by = {(r["output"], r["parameter"]): r for r in sens.rows}
    lines = ["| choice | range | highest point: mu* [mm] | peak tendon force: mu* [N] |",
             "|---|---|---:|---:|"]
    for name, low, high in options.sensitivity_ranges:
        rise, force = by[("body_rise_peak_m", name)], by[("tendon_force_peak_N", name)]
        span = (f"{math.degrees(low):.0f}-{math.degrees(high):.0f} deg"
                if name.endswith("_rad") else f"{low:.6g}-{high:.6g}")
        lines.append(
            f"| {name} | {span} | {float(rise['mu_star']) * 1e3:.1f} ± "
            f"{float(rise['mu_star_conf']) * 1e3:.1f} | {float(force['mu_star']):.0f} ± "
            f"{float(force['mu_star_conf']):.0f} |")
    reasons, flights, rises = sens.reasons, sens.flights_m, sens.rises_m
    total = sum(reasons.values())
    thelen = {k: r.summary for k, r in sens.thelen.items()}
    ranked = sorted(options.sensitivity_ranges, key=lambda r: -float(
        by[("body_rise_peak_m", r[0])]["mu_star"]))
    return "\n".join([
        "**Which Hill choices matter for a jump-height claim** (Morris, "
        f"{options.sensitivity_trajectories} trajectories, {total} MuJoCo runs of the maximal "
        "effort from "
        "rest, each choice 10 % either side of its default): of the design's points "
        f"{reasons.get('plantarflexion_limit', 0)} take off at the plantar-flexion limit, "
        f"{reasons.get('toe_reaction_zero', 0)} when the toe unloads and "
        f"{reasons.get('none', 0)} not at all within pi/omega, and the flights of those that do "
        f"range from {min(flights) * 1e3:.2f} to {max(flights) * 1e3:.1f} mm: the flight, and "
        "whether there is one, is not a robust outcome of this muscle, so the table ranks the "
        "body's highest point above its start (`body_rise_peak_m`, "
        f"{min(rises) * 1e3:.0f}-{max(rises) * 1e3:.0f} mm over the design) and the peak force. "
        f"The highest point answers to {ranked[0][0]} and {ranked[1][0]} first. The tendon law "
        "itself: Thelen's tendon (`--tendon thelen`, 3.5-8 times stiffer) gives "
        f"{thelen['rest']['tendon_force_peak_N']:.0f} N from rest and "
        f"{thelen['counter-movement']['tendon_force_peak_N']:.0f} N with the counter-movement, "
        f"highest points {thelen['rest']['body_rise_peak_m'] * 1e3:.1f} and "
        f"{thelen['counter-movement']['body_rise_peak_m'] * 1e3:.1f} mm, take-off "
        f"{thelen['rest']['takeoff_reason']} and {thelen['counter-movement']['takeoff_reason']}.",
        "",
        "\n".join(lines),
    ])


def section(results: dict[str, Any]) -> str:
    """The markdown of the maximal-effort subsection (inside the Hill section)."""
    step = results["hill"].jumps.comparisons["rest"].results["mujoco"].summary["timestep_s"]
    return "\n".join([
        "**Maximal effort** (`hill_activation=\"maximal\"`): the excitation u = 1 from t = 0 "
        "through the first-order activation dynamics (10 ms / 40 ms), from the activation that "
        "holds F(0) = 1300 N at the start fibre length; MuJoCo at the step rule's "
        f"{step * 1e3:g} ms, the bond graph on the same grid. Beside Eq. 1's jump:",
        "",
        jump_table(results),
        "",
        "MuJoCo against the bond graph (take-off 2 ms, peak force 1 %, jump height 2 % or "
        "0.1 mm, whichever is larger):",
        "",
        agreement_table(results),
        "",
        _rule_paragraph(results),
        "",
        limit_table(results),
        "",
        sensitivity_section(results),
    ])
