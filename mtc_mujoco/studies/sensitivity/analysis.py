"""Global sensitivity analysis with SALib: Sobol' indices or Morris elementary effects.

`mtc-mujoco sensitivity --method sobol --range body_mass_kg=30:60 --range
force_amplitude_N=800:1300 --samples 512 --outputs tendon_force_peak_N --out DIR` draws SALib's
sample of the ranges (Saltelli's scheme for Sobol', N (2D + 2) runs for D parameters; Morris
trajectories, N (D + 1) runs), runs
every sample point through the sweep machinery (`mtc_mujoco.studies.sweep.run.run_grid`: any engine,
the closed form included, on all cores, resumable: DIR/sweep.csv holds one row per point and a
rerun only runs the points missing from it), and writes

* DIR/sensitivity.csv: one row per (output, parameter): S1, S1_conf, ST, ST_conf for Sobol'
  (first-order and total indices with their 95 % bootstrap half-widths); mu_star, mu_star_conf,
  sigma for Morris (mean |elementary effect|, its 95 % half-width, the effects' spread);
* DIR/sensitivity.png: the indices as bars, one panel per output.

SALib (Herman and Usher 2017, J. Open Source Software 2(9):97) implements the estimators: Sobol'
first-order and total indices by Saltelli et al. (2010) and Jansen (1999), Morris by Campolongo
et al. (2007).
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import replacing
from mtc_mujoco.core.labels import axis_label, unit_of
from mtc_mujoco.core.palette import OKABE_ITO
from mtc_mujoco.core.parameters import Parameters, check_scenario_fields, field_names
from mtc_mujoco.core.run_options import check_choice, check_command_time
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import count_text
from mtc_mujoco.engines.registry import estimate_plans_s, make_plan
from mtc_mujoco.studies.sweep import run as sweep

METHODS = ("sobol", "morris")
CSV_NAME = "sensitivity.csv"
PLOT_NAME = "sensitivity.png"
COLUMNS = {
    "sobol": ("S1", "S1_conf", "ST", "ST_conf"),
    "morris": ("mu_star", "mu_star_conf", "sigma"),
}
DEFAULT_OUTPUTS = {
    "paper": ("tendon_force_peak_N", "tendon_elongation_peak_mm", "tendon_energy_stored_J"),
    "free": ("jump_height_m", "tendon_force_peak_N", "takeoff_velocity_m_per_s"),
}
MORRIS_LEVELS = 4  # grid levels of the Morris design (SALib's default)
MAX_RUNS = sweep.MAX_VARIANTS


def parse_range(text: str) -> tuple[str, float, float]:
    """``NAME=LOW:HIGH`` for a numeric `Parameters` field, LOW < HIGH."""
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    parts = raw.split(":")
    if not sep or not name or len(parts) != 2:
        raise ArgumentError(f"<ranges> {text!r} must be NAME=LOW:HIGH, e.g. body_mass_kg=30:60")
    if name not in field_names():
        raise ArgumentError(f"unknown parameter {name!r}; valid names: {', '.join(field_names())}")
    if name == "tendon_law":
        raise ArgumentError("tendon_law is a choice, not a number; give numeric parameters")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise ArgumentError(f"<ranges> {text!r}: LOW and HIGH must be numbers") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ArgumentError(f"<ranges> {text!r}: LOW and HIGH must be finite")
    if low >= high:
        raise ArgumentError(f"<ranges> {text!r}: LOW {low:g} must be below HIGH {high:g}")
    return name, low, high


def check_outputs(outputs, names, engine: str, scenario: str) -> list[str]:
    """The requested output keys, each a numeric column of this engine's sweep rows."""
    columns = sweep.columns_for(list(names), engine, scenario)
    numeric = [c for c in columns[len(names) :] if c not in sweep.STRING_COLUMNS]
    numeric = [c for c in numeric if c not in ("timestep_s", "duration_s")]
    if not outputs:
        raise ArgumentError("give at least one output in <outputs>")
    for key in outputs:
        if key not in numeric:
            raise ArgumentError(f"unknown output {key!r}; choose from {', '.join(numeric)}")
    return list(outputs)


def _problem(ranges) -> dict:
    return {
        "num_vars": len(ranges),
        "names": [n for n, _, _ in ranges],
        "bounds": [[lo, hi] for _, lo, hi in ranges],
    }


def run_count(method: str, samples: int, dimensions: int) -> int:
    """Model runs of the design: Sobol' (with second order) N (2D + 2), Morris N (D + 1)."""
    return samples * (2 * dimensions + 2) if method == "sobol" else samples * (dimensions + 1)


def check_design(method: str, samples: int, ranges) -> None:
    """Refuse a bad design: unknown method, too few samples, empty, duplicate or invalid ranges."""
    check_choice("method", method, METHODS)
    names = [n for n, _, _ in ranges]
    if not ranges:
        raise ArgumentError("give at least one range in <ranges> (NAME, LOW, HIGH)")
    if len(set(names)) != len(names):
        repeated = next(n for n in names if names.count(n) > 1)
        raise ArgumentError(f"{repeated} is given twice in <ranges>; give each parameter once")
    if method == "sobol" and (samples < 2 or samples & (samples - 1)):
        # Saltelli's scheme takes the first N points of a Sobol' sequence, balanced only for
        # powers of two (SALib warns otherwise and its convergence properties are lost).
        raise ArgumentError(
            f"<samples> {count_text(samples)}: Sobol' needs N a power of two (e.g. 256, 512)"
        )
    if method == "morris" and samples < 2:
        raise ArgumentError(
            f"<samples> {count_text(samples)}: Morris needs at least 2 trajectories"
        )
    total = run_count(method, samples, len(ranges))
    if total > MAX_RUNS:
        raise ArgumentError(
            f"{count_text(total)} runs is more than {MAX_RUNS}; use a smaller <samples>"
        )


def _salib_seed(seed: int) -> int:
    # SALib's analysers test `if seed:`, so a seed of 0 would leave the bootstrap unseeded and
    # the confidence intervals of a rerun different; every SALib call gets seed + 1.
    return seed + 1


def draw(method: str, problem: dict, samples: int, seed: int) -> np.ndarray:
    """SALib's sample: (runs, D) parameter values."""
    seed = _salib_seed(seed)
    if method == "sobol":
        from SALib.sample import sobol

        return sobol.sample(problem, samples, calc_second_order=True, scramble=True, seed=seed)
    from SALib.sample import morris

    return morris.sample(problem, samples, num_levels=MORRIS_LEVELS, seed=seed)


def analyse(method: str, problem: dict, points: np.ndarray, values: np.ndarray, seed: int):
    """SALib's indices of one output: dict column -> (D,) array."""
    seed = _salib_seed(seed)
    if method == "sobol":
        from SALib.analyze import sobol

        result = sobol.analyze(problem, values, calc_second_order=True, seed=seed)
    else:
        from SALib.analyze import morris

        result = morris.analyze(problem, points, values, num_levels=MORRIS_LEVELS, seed=seed)
    return {c: np.asarray(result[c], dtype=float) for c in COLUMNS[method]}


@dataclass
class SensitivityReport:
    """What a sensitivity run wrote (CSV and plot paths), how many points it ran, and its rows."""

    csv_path: Path
    plot_path: Path
    runs: int  # sample points of the design
    ran: int  # distinct points run now (the others were in the sweep CSV already)
    rows: list[dict]  # the sensitivity.csv rows
    distinct: int = 0  # distinct points of the design (a design may repeat a point)


def run_sensitivity(
    scenario: str,
    engine: str,
    method: str,
    ranges: list[tuple[str, float, float]],
    samples: int,
    outputs: list[str] | None,
    out: str | os.PathLike,
    threads: int | None = None,
    batch: int | None = None,
    seed: int = 0,
    progress: bool = True,
    timestep_s: float | None = None,
    dask: str | None = None,
    *,
    params: Parameters | None = None,
    counter_movement: bool = False,
    allow_long: bool = True,
    on_estimate: Callable[[str], None] | None = None,
    force: bool = True,
    **overrides,
) -> SensitivityReport:
    """Sample, run every point through the sweep machinery, analyse, write table and chart.

    scenario, engine, timestep_s, params, counter_movement and overrides define the base run
    as for `simulate`; method "sobol" or "morris"; ranges (field, low, high); samples N;
    outputs summary keys to analyse; `dask` runs the points' batches on a Dask cluster
    ("local[:N]" or a scheduler address). The design's distinct points are planned before any
    work and their total time estimated (`registry.estimate_plans_s`); above half an hour it is
    refused unless `allow_long`, and `on_estimate(line)` is told the estimate.
    sensitivity.csv and sensitivity.png are one output set, checked before any run
    (`force=False` refuses them if they exist); the sweep CSV beside them is resumed. Returns a
    SensitivityReport."""
    _check_seed_and_outputs(seed, outputs)
    base_plan = make_plan(scenario, engine, timestep_s=timestep_s, params=params,
                          counter_movement=counter_movement, **overrides)
    threads, batch = sweep.check_run_settings(threads, batch)
    sweep.check_backend(base_plan, dask)
    check_design(method, samples, ranges)
    names = [n for n, _, _ in ranges]
    check_scenario_fields(scenario, names, None if "muscle_model" in names else "eq1")
    sweep.check_swept_drive(base_plan, names)
    outputs = check_outputs(outputs or DEFAULT_OUTPUTS[scenario], names, engine, scenario)
    problem, points, grid, unique = _design(method, ranges, samples, seed, base_plan.params)
    check_design_time(base_plan, names, unique, threads, allow_long, on_estimate)
    config = _config(base_plan, method, ranges, samples, seed)
    out = Path(out)
    written = OutputSet(out, [CSV_NAME, PLOT_NAME], force, owner="sensitivity")
    ran = _run_points(base_plan, names, unique, out, config, threads, batch, progress, dask)
    rows_by_point = _rows_by_point(out, grid, names)
    rows = _index_rows(method, problem, points, rows_by_point, outputs, names, seed)
    with written as staging:
        _write_table(staging / CSV_NAME, method, rows)
        _write_chart(staging / PLOT_NAME, method, rows, outputs, names, engine, scenario, len(grid))
    return SensitivityReport(out / CSV_NAME, out / PLOT_NAME, len(grid), ran, rows, len(unique))


def _design(method: str, ranges, samples: int, seed: int, base: Parameters):
    """(SALib problem, its sample points, each as {field: value}, the distinct ones) of the
    design; a bound the base run refuses stops it here, before any folder is made."""
    names = [n for n, _, _ in ranges]
    problem = _problem(ranges)
    points = draw(method, problem, samples, seed)
    grid = [dict(zip(names, map(float, row), strict=True)) for row in points]
    unique = list({sweep._variant_key(v, names): v for v in grid}.values())
    for values in ({n: lo for n, lo, _ in ranges}, {n: hi for n, _, hi in ranges}):
        base.replace(**values)
    return problem, points, grid, unique


def _check_seed_and_outputs(seed, outputs) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        # SALib seeds with seed + 1 (`_salib_seed`) and leaves a seed of 0 unseeded
        raise ArgumentError(
            f"<seed> must be a whole number >= 0 (a reproducible draw and bootstrap), got {seed!r}"
        )
    if outputs is not None and not outputs:
        raise ArgumentError("<outputs> names no summary key; name one or more, or leave it out "
                            "for the scenario's defaults")


def _run_points(base_plan, names, unique, out, config, threads, batch, progress, dask) -> int:
    """Run the design's distinct points through the sweep machinery (resumed); how many ran."""
    bar = _progress_bar(len(unique), progress)
    try:
        _, ran, _, _ = sweep.run_grid(
            base_plan, names, unique, out, config, threads, batch,
            advance=bar.update if bar is not None else None, dask=dask,
        )
    finally:
        if bar is not None:
            bar.close()
    return ran


def check_design_time(base_plan, names, unique, threads, allow_long, on_estimate) -> None:
    """The distinct points' plans (each its own window and step), their total estimated time,
    refused above half an hour (or half the memory) unless `allow_long`; a refused point
    stops it before any work."""
    plans = sweep.variant_plans(base_plan, sweep.variant_parameters(unique, base_plan.params),
                                unique)
    estimate = estimate_plans_s(plans, threads)
    line = check_command_time(estimate, f"{len(unique)} distinct points", allow_long,
                              "use a smaller <samples>")
    if on_estimate is not None:
        on_estimate(line)


def _config(plan, method, ranges, samples, seed) -> dict:
    """The sweep folder's config: the run settings (`sweep.sweep_config`) and the design (method,
    ranges, N, seed)."""
    config = sweep.sweep_config(plan, [n for n, _, _ in ranges])
    config.update({
        "method": method,
        "ranges": [[lo, hi] for _, lo, hi in ranges],
        "samples": samples,
        "seed": seed,
    })
    return config


def _rows_by_point(out: Path, grid: list[dict], names: list[str]) -> list[dict]:
    """The sweep store's row of every sample point, in design order; a failed run is refused."""
    table = {sweep._variant_key(r, names): r for r in sweep.read_results(out)}
    rows_by_point = [table[sweep._variant_key(v, names)] for v in grid]
    failed = [r for r in rows_by_point if r.get("error")]
    if failed:
        raise RunFailure(
            f"{len(failed)} of {len(grid)} sample runs failed (first: {failed[0]['error']}); "
            "narrow the <ranges>"
        )
    return rows_by_point


def _index_rows(method, problem, points, rows_by_point, outputs, names, seed) -> list[dict]:
    """SALib's indices of every output for every parameter: one row (dict) per pair."""
    rows = []
    for output in outputs:
        values = np.array([np.nan if r[output] is None else r[output] for r in rows_by_point])
        if not np.all(np.isfinite(values)):
            raise RuntimeError(
                f"output {output!r} is empty for some samples (e.g. no take-off); choose "
                "another output or narrow the ranges"
            )
        indices = analyse(method, problem, points, values, seed)
        for k, name in enumerate(names):
            rows.append(
                {"output": output, "parameter": name,
                 **{c: float(indices[c][k]) for c in COLUMNS[method]}}
            )
    return rows


def _progress_bar(total: int, enabled: bool):
    if not enabled:
        return None
    from mtc_mujoco.core.progress import tqdm

    # disable=None: drawn on a terminal only, so logs and pipes stay clean
    return tqdm(total=total, desc="sensitivity runs", unit="run", disable=None)


def _write_table(path: Path, method: str, rows: list[dict]) -> None:
    columns = ["output", "parameter", *COLUMNS[method]]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([row[c] if isinstance(row[c], str) else repr(row[c]) for c in columns])
    with replacing(path) as (tmp,):
        Path(tmp).write_text(buffer.getvalue())


def _write_chart(path, method, rows, outputs, names, engine, scenario, runs) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.2 + 1.1 * len(names), 2.6 * len(outputs) + 0.6), dpi=110)
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(outputs), 1, squeeze=False)[:, 0]
    x = np.arange(len(names))
    for ax, output in zip(axes, outputs, strict=True):
        mine = {r["parameter"]: r for r in rows if r["output"] == output}

        def get(column, mine=mine):
            return np.array([mine[n][column] for n in names])

        first, second = OKABE_ITO["blue"], OKABE_ITO["orange"]
        if method == "sobol":
            ax.bar(x - 0.2, get("S1"), 0.4, yerr=get("S1_conf"), color=first,
                   label="S1 (first order)")
            ax.bar(x + 0.2, get("ST"), 0.4, yerr=get("ST_conf"), color=second, label="ST (total)")
            ax.set_ylabel("Sobol' index")
        else:
            unit = unit_of(output)  # mu* and sigma are in the output's own unit
            ax.bar(x - 0.2, get("mu_star"), 0.4, yerr=get("mu_star_conf"), color=first,
                   label="μ* (mean |elementary effect|)")
            ax.bar(x + 0.2, get("sigma"), 0.4, color=second, label="σ (its spread)")
            ax.set_ylabel(f"elementary effect [{unit}]" if unit else "elementary effect")
        ax.set_title(axis_label(output), fontsize=9)
        ax.set_xticks(x, [axis_label(n) for n in names], fontsize=7, rotation=15)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{method}, {engine} engine, {scenario} scenario, {runs} runs", fontsize=10)
    fig.tight_layout()
    with replacing(path) as (tmp,):
        fig.savefig(tmp, format="png")


def format_rows(rows: list[dict]) -> str:
    """The sensitivity table as aligned text."""
    if not rows:
        return ""
    stats = [k for k in rows[0] if k not in ("output", "parameter")]
    lines = [f"{'output':28} {'parameter':28} " + " ".join(f"{c:>12}" for c in stats)]
    for row in rows:
        cells = " ".join(f"{row[c]:12.4g}" for c in stats)
        lines.append(f"{row['output']:28} {row['parameter']:28} {cells}")
    return "\n".join(lines)
