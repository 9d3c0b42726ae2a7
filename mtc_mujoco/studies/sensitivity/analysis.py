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

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.run_options import check_command_time
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.engines.registry import estimate_plans_s, make_plan
from mtc_mujoco.studies.sensitivity.design import (  # noqa: F401  (re-exported: this API)
    COLUMNS,
    MAX_RUNS,
    MORRIS_LEVELS,
    Range,
    SensitivityRow,
    analyse,
    check_design,
    check_outputs,
    check_seed_and_outputs,
    draw,
    parse_range,
    problem,
    run_count,
)
from mtc_mujoco.studies.sensitivity.files import (  # noqa: F401  (re-exported: this API)
    CSV_NAME,
    PLOT_NAME,
    format_rows,
    write_chart,
    write_table,
)
from mtc_mujoco.studies.sensitivity.options import (  # noqa: F401  (re-exported: this API)
    DEFAULT_OUTPUTS,
    METHODS,
    SensitivityOptions,
)
from mtc_mujoco.studies.sweep import run as sweep
from mtc_mujoco.studies.sweep.batches import Variants


@dataclass(frozen=True, kw_only=True)
class SensitivityReport:
    """What a sensitivity run wrote (CSV and chart paths), its design's points (``runs``, of
    which ``distinct`` are distinct; ``ran`` of those run now, the others were in the sweep's
    store already) and the rows of sensitivity.csv."""

    csv_path: Path
    plot_path: Path
    runs: int
    ran: int
    distinct: int
    rows: tuple[SensitivityRow, ...]


@dataclass(frozen=True, kw_only=True)
class Design:
    """The sample of the ranges: SALib's problem and points, each point's values, and the
    distinct points (a design may repeat one) as the sweep's variants, each planned."""

    problem: dict[str, Any]
    points: np.ndarray
    grid: list[dict[str, float]]
    variants: Variants


def sensitivity_arguments(options: SensitivityOptions | None, spec: RunSpec | str | None,
                          engine: str | None, given: dict[str, Any],
                          fields: dict[str, Any]) -> tuple[SensitivityOptions, RunSpec]:
    """The analysis's options (``given``: the fields passed by position, then those among
    ``fields``) and its base run's spec (the rest of ``fields``, `RunSpec.of`)."""
    mine, rest = SensitivityOptions.split(fields)
    chosen = {k: v for k, v in given.items() if v is not None}
    options = SensitivityOptions.make(options, **chosen, **mine)
    return options, RunSpec.of(spec, engine, default_engine="mujoco", **rest)


def run_sensitivity(
    spec: RunSpec | str | None = None,
    engine: str | None = None,
    /,
    method: str | None = None,
    ranges: Sequence[Range] = (),
    samples: int | None = None,
    outputs: Sequence[str] | None = None,
    out: str | os.PathLike | None = None,
    options: SensitivityOptions | None = None,
    *,
    progress: bool = True,
    allow_long: bool = True,
    on_estimate: Callable[[str], object] | None = None,
    force: bool = True,
    **fields: Any,
) -> SensitivityReport:
    """Sample, run every point through the sweep machinery, analyse, write table and chart.

    spec (a `RunSpec`, or the scenario's name with ``engine``, default "mujoco", and the
    spec's fields among ``fields``: timestep_s, params, counter_movement, drive, `Parameters`
    fields) is the base run, as for `simulate`; each point runs its own window (pi/omega).
    ranges: (field, low, high); out: the folder. ``options`` (a `SensitivityOptions`: method
    "sobol" or "morris", samples N, outputs the summary keys analysed, seed, threads, batch,
    dask), its fields also given by position (method, samples, outputs) or among ``fields``.
    The design's distinct points are planned before any work and their total time estimated
    (`registry.estimate_plans_s`); above half an hour it is refused unless `allow_long`, and
    `on_estimate(line)` is told the estimate. sensitivity.csv and sensitivity.png are one
    output set, checked before any run (`force=False` refuses them if they exist); the sweep's
    store beside them is resumed. Returns a SensitivityReport."""
    given = {"method": method, "samples": samples, "outputs": outputs}
    options, spec = sensitivity_arguments(options, spec, engine, given, fields)
    base, folder, threads, batch, analysed = _checked(options, spec, ranges, out)
    names = [n for n, _, _ in ranges]
    design = _design(base, options, ranges)
    check_design_time(design.variants, threads, allow_long, on_estimate)
    written = OutputSet(folder, [CSV_NAME, PLOT_NAME], force, owner="sensitivity")
    ran = _run_points(design.variants, folder, _config(base, options, ranges), threads, batch,
                      progress, options.dask)
    rows = _index_rows(options, design, _rows_by_point(folder, design.grid, names), analysed)
    title = (f"{options.method}, {base.engine} engine, {base.scenario} scenario, "
             f"{len(design.grid)} runs")
    with written as staging:
        write_table(staging / CSV_NAME, options.method, rows)
        write_chart(staging / PLOT_NAME, options.method, rows, analysed, names, title)
    return SensitivityReport(csv_path=folder / CSV_NAME, plot_path=folder / PLOT_NAME,
                             runs=len(design.grid), ran=ran,
                             distinct=len(design.variants.grid), rows=tuple(rows))


def _checked(options: SensitivityOptions, spec: RunSpec, ranges: Sequence[Range],
             out: str | os.PathLike | None
             ) -> tuple[RunPlan, Path, int, int | None, tuple[str, ...]]:
    """(the base plan, the folder, threads, batch, the outputs analysed): every choice checked
    before any work."""
    check_seed_and_outputs(options.seed, options.outputs)
    if out is None:
        raise ArgumentError("give <out>, the analysis's folder")
    base = make_plan(spec)
    threads, batch = sweep.check_run_settings(options.threads, options.batch)
    sweep.check_backend(base, options.dask)
    check_design(options.method, options.samples, ranges)
    names = [n for n, _, _ in ranges]
    sweep.check_swept(base, names)
    analysed = check_outputs(options.outputs or DEFAULT_OUTPUTS[base.scenario], names,
                             base.engine, base.scenario)
    return base, Path(out), threads, batch, analysed


def _design(base: RunPlan, options: SensitivityOptions, ranges: Sequence[Range]) -> Design:
    """The design of the ranges (`Design`); a bound the base run refuses, or a point whose
    run is refused, stops it here, before any folder is made."""
    names = [n for n, _, _ in ranges]
    salib = problem(ranges)
    points = draw(options.method, salib, options.samples, options.seed)
    grid = [dict(zip(names, map(float, row), strict=True)) for row in points]
    unique = list({sweep.variant_key(v, names): v for v in grid}.values())
    for values in ({n: lo for n, lo, _ in ranges}, {n: hi for n, _, hi in ranges}):
        base.params.replace(**values)
    plans = sweep.variant_plans(base, sweep.variant_parameters(unique, base.params), unique)
    columns = sweep.columns_for(names, base.engine, base.scenario)
    variants = Variants(base=base, names=names, grid=list(unique), plans=plans, columns=columns)
    return Design(problem=salib, points=points, grid=grid, variants=variants)


def _run_points(variants: Variants, out: Path, config: dict[str, Any], threads: int,
                batch: int | None, progress: bool, dask: str | None) -> int:
    """Run the design's distinct points through the sweep machinery (resumed); how many ran."""
    bar = _progress_bar(len(variants.grid), progress)
    try:
        done = sweep.run_grid(variants, out, config, threads, batch,
                              advance=bar.update if bar is not None else None, dask=dask)
    finally:
        if bar is not None:
            bar.close()
    return done.ran


def check_design_time(variants: Variants, threads: int, allow_long: bool,
                      on_estimate: Callable[[str], object] | None) -> None:
    """The distinct points' total estimated time (each its own window and step), refused
    above half an hour (or half the memory) unless `allow_long`."""
    estimate = estimate_plans_s(variants.plans, threads)
    line = check_command_time(estimate, f"{len(variants.grid)} distinct points", allow_long,
                              "use a smaller <samples>")
    if on_estimate is not None:
        on_estimate(line)


def _config(plan: RunPlan, options: SensitivityOptions, ranges: Sequence[Range]) -> dict[str, Any]:
    """The sweep folder's config: the run settings (`sweep.sweep_config`) and the design (method,
    ranges, N, seed)."""
    config = sweep.sweep_config(plan, [n for n, _, _ in ranges])
    config.update({
        "method": options.method,
        "ranges": [[lo, hi] for _, lo, hi in ranges],
        "samples": options.samples,
        "seed": options.seed,
    })
    return config


def _rows_by_point(out: Path, grid: list[dict[str, float]],
                   names: list[str]) -> list[sweep.Row]:
    """The sweep store's row of every sample point, in design order; a failed run is refused."""
    table = {sweep.variant_key(r, names): r for r in sweep.read_results(out)}
    rows_by_point = [table[sweep.variant_key(v, names)] for v in grid]
    failed = [r for r in rows_by_point if r.get("error")]
    if failed:
        raise RunFailure(
            f"{len(failed)} of {len(grid)} sample runs failed (first: {failed[0]['error']}); "
            "narrow the <ranges>"
        )
    return rows_by_point


def _index_rows(options: SensitivityOptions, design: Design, rows_by_point: list[sweep.Row],
                outputs: Sequence[str]) -> list[SensitivityRow]:
    """SALib's indices of every output for every parameter: one row per pair."""
    rows = []
    columns = COLUMNS[options.method]
    for output in outputs:
        values = np.array([np.nan if r[output] is None else r[output] for r in rows_by_point])
        if not np.all(np.isfinite(values)):
            raise RunFailure(
                f"output {output!r} is empty for some samples (e.g. no take-off); choose "
                "another output or narrow the <ranges>"
            )
        indices = analyse(options.method, design.problem, design.points, values, options.seed)
        for k, name in enumerate(design.variants.names):
            rows.append(SensitivityRow(output=output, parameter=name,
                                       indices={c: float(indices[c][k]) for c in columns}))
    return rows


def _progress_bar(total: int, enabled: bool) -> Any:
    if not enabled:
        return None
    from mtc_mujoco.core.progress import tqdm

    # disable=None: drawn on a terminal only, so logs and pipes stay clean
    return tqdm(total=total, desc="sensitivity runs", unit="run", disable=None)
