"""Parameter sweeps: the full grid of some `Parameters` fields, one row per variant.

`mtc-mujoco sweep --engine mujoco --grid body_mass_kg=30:60:4 --grid junction_mass_kg=0.05,0.1
--out DIR` runs every combination. The pipeline is

  make variants (`expand_grid`, `variant_parameters`, `variant_plans`) -> split into batches
  -> run a batch (`batches.run_batch`: a pure function of its variants, picklable in and out,
  so any worker can run it) -> write the batch's rows to the sweep's database (`store`), in
  order.

Batches run side by side on worker processes (each keeps its own pool of MuJoCo models and one
MjData, `mtc_mujoco.engines.mujoco.batch`). Each variant's row is what `simulate(...)` gives
for it, bit for bit: the single MuJoCo run is a batch of one through the same functions.

A sweep runs under one drive (`core.drive`), held fixed: Eq. 1, whose constants may be swept,
or a table, under which they are not read (sweeping one is refused); a table is part of the
sweep's settings, by its content (`keys.sweep_config`).

A sweep resumes from its database (`DIR/sweep.sqlite`): variants already there (the same key:
settings and normalised values) are not rerun, and every batch goes in with one transaction, so
a killed sweep keeps each batch it finished. `sweep.csv` is exported from the database.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.invariants import check_plan
from mtc_mujoco.core.parameters import Parameters, check_scenario_fields
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.progress import tqdm
from mtc_mujoco.core.reads import EQ1_CONSTANTS
from mtc_mujoco.core.run_options import check_sweep_time
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.validation import count_text
from mtc_mujoco.engines.registry import (
    check_engine,
    estimate_plans_s,
    make_plan,
    plan_variant,
)
from mtc_mujoco.studies.sweep.batches import Advance, Variants, run_batches
from mtc_mujoco.studies.sweep.grid import (  # noqa: F401  (re-exported: part of this API)
    MAX_VARIANTS,
    GridSpec,
    Variant,
    check_swept_read,
    checked_specs,
    describe_variant,
    expand_grid,
    parse_param_spec,
    variant_key,
    variant_parameters,
)
from mtc_mujoco.studies.sweep.keys import check_unique, sweep_config
from mtc_mujoco.studies.sweep.options import DEFAULT_PLOTS, SweepOptions  # noqa: F401
from mtc_mujoco.studies.sweep.plots import (
    check_plot_columns,
    plot_names,
    unplotted,
    write_plots,
)
from mtc_mujoco.studies.sweep.store import (  # noqa: F401  (re-exported: part of this API)
    STORE_NAME,
    open_store,
    read_results,
)
from mtc_mujoco.studies.sweep.table import (  # noqa: F401  (re-exported: part of this API)
    CONFIG_NAME,
    CSV_NAME,
    STRING_COLUMNS,
    Row,
    columns_for,
    prepare_out,
    read_sweep_csv,
)
from mtc_mujoco.studies.sweep.workers import (  # noqa: F401  (LOCK_NAME: part of this API)
    LOCK_NAME,
    check_workers,
    one_writer,
)


def variant_plans(base: RunPlan, params_list: Sequence[Parameters],
                  grid: Sequence[Variant] | None = None) -> list[RunPlan]:
    """Each variant's plan (`registry.plan_variant`: its own window and step under the engine's
    rule), made before any run: a refused variant (a step above its stability bound, a run
    known to break an invariant, a choice the engine lacks) stops the sweep before any work,
    named by its number and its values (``grid``); so does a field ``grid`` varies that some
    variant does not read (`check_swept_read`)."""
    if grid:
        check_swept_read(base, params_list, list(grid[0]))
    out = []
    for i, params in enumerate(params_list):
        try:
            check_engine(base.engine, base.scenario, base.pivot, params, base.backend,
                         base.drive)
            check_plan(base.engine, base.scenario, params, base.drive)
            out.append(plan_variant(base, params))
        except ArgumentError as error:
            which = f" ({describe_variant(grid[i])})" if grid is not None else ""
            raise ArgumentError(
                f"variant {i + 1} of {len(params_list)}{which}: {error.template}"
            ) from None
    return out


@dataclass(frozen=True, kw_only=True)
class SweepReport:
    """What a sweep did: its CSV, variants in all, skipped (resumed), ran and failed, the plots
    it wrote and its notes (a CSV kept aside or rewritten, why no plots were written)."""

    csv_path: Path
    total: int
    skipped: int
    ran: int
    failed: int
    plots: tuple[Path, ...] = ()
    notes: tuple[str, ...] = ()


@dataclass(frozen=True, kw_only=True)
class GridRun:
    """What `run_grid` did: the sweep's CSV, how many variants ran now and failed, notes."""

    csv_path: Path
    ran: int
    failed: int
    notes: tuple[str, ...] = ()


def check_backend(base: RunPlan, dask: str | None) -> None:
    """Refuse a bad <dask> before work (the plan's backend was checked when it was made)."""
    if dask is not None:
        from mtc_mujoco.studies.sweep.distributed import parse_dask_address

        parse_dask_address(dask)


def check_run_settings(threads: int | None, batch: int | None) -> tuple[int, int | None]:
    """Refuse bad sweep settings before any work; (threads with its default filled, batch or
    None for `batches.default_batch`)."""
    threads = (os.cpu_count() or 1) if threads is None else check_workers("threads", threads)
    if batch is not None and batch < 1:
        raise ArgumentError(f"<batch> {count_text(batch)} must be at least 1")
    return threads, batch


def check_swept(base: RunPlan, names: Sequence[str]) -> None:
    """Refuse swept fields the base run does not read: a junction bead of another scenario
    (`check_scenario_fields`), an Eq. 1 constant under a drive table (`check_swept_drive`)."""
    check_scenario_fields(base.scenario, names, None if "muscle_model" in names else "eq1")
    check_swept_drive(base, names)


def run_grid(variants: Variants, out: Path, config: dict[str, Any], threads: int,
             batch: int | None, *, progress_stream: IO[str] | None = None,
             advance: Advance | None = None, dask: str | None = None) -> GridRun:
    """Run the variants (each planned, `check_swept` done by the caller) not yet in
    `out`/sweep.sqlite and append their rows. `config` is kept beside the CSV (sweep.json) and
    a folder holding another run's is refused; `advance(n)` replaces the built-in progress
    bar. Used by `run_sweep` and by the sensitivity study."""
    keys = check_unique(config, variants.grid, variants.names)
    prepare_out(out)
    with one_writer(out):
        store = open_store(out, config, variants.columns, variants.names)
        try:
            done = store.done_keys()
            todo = [i for i, key in enumerate(keys) if key not in done]

            def write(indices: list[int], rows: list[list[str]]) -> None:
                store.append([keys[i] for i in indices], rows)

            failed = _run_todo(variants, todo, write, threads, batch, progress_stream,
                               advance, dask)
        finally:
            store.close()
    return GridRun(csv_path=store.csv_path, ran=len(todo), failed=failed,
                   notes=tuple(store.notes))


def _run_todo(variants: Variants, todo: list[int],
              write: Callable[[list[int], list[list[str]]], None], threads: int,
              batch: int | None, progress_stream: IO[str] | None, advance: Advance | None,
              dask: str | None) -> int:
    bar = None
    if advance is None:
        # A bar in a terminal or a Jupyter notebook, nothing in a log file (core.progress).
        bar = tqdm(
            total=len(todo), desc="sweep", unit="variant", file=progress_stream, disable=None
        )
        advance = bar.update
    try:
        return run_batches(variants, todo, write, threads, batch, advance, dask)
    finally:
        if bar is not None:
            bar.close()


def sweep_arguments(options: SweepOptions | None, spec: RunSpec | str | None,
                    engine: str | None, fields: dict[str, Any]) -> tuple[SweepOptions, RunSpec]:
    """A sweep's options and its base run's spec from a call's arguments: ``fields`` sorted
    between the options' fields and the spec's (`Options.split`, `RunSpec.of`)."""
    mine, rest = SweepOptions.split(fields)
    return SweepOptions.make(options, **mine), RunSpec.of(spec, engine, default_engine="mujoco",
                                                           **rest)


def run_sweep(spec: RunSpec | str | None = None, engine: str | None = None, /,
              specs: Sequence[GridSpec] | Mapping[str, Sequence[Any]] = (),
              out: str | os.PathLike | None = None,
              options: SweepOptions | None = None, *,
              progress_stream: IO[str] | None = None, allow_long: bool = True,
              on_estimate: Callable[[str], object] | None = None,
              **fields: Any) -> SweepReport:
    """Run the full grid of `specs` and write one CSV row per variant (see the module doc).

    Args:
        spec: the base run, a `RunSpec` or the scenario's name ("paper" or "free"), with
            ``engine`` (default "mujoco") and the spec's fields among ``fields`` (timestep_s,
            duration_s: the same for every variant, default each variant's own; backend "cpu"
            or "warp"; params, counter_movement, drive; `Parameters` fields of the base run),
            as for `simulate`.
        specs: (field name, values) pairs, or a dict of each name's values; every
            combination runs, the last varying fastest (`parse_param_spec` reads
            ``NAME=START:STOP:N`` and ``NAME=v1,v2``).
        out: the sweep folder (sweep.sqlite, sweep.csv, sweep.json, plots); a folder of the
            same sweep is resumed, one of another is refused.
        options: a `SweepOptions` (threads, batch, plots, dask); its fields may be given among
            ``fields`` instead.
        progress_stream: where the progress bar is drawn (default stderr, on a terminal).
        allow_long: run a sweep estimated at more than half an hour (refused when False);
            ``on_estimate(line)`` is told the estimate before any run.

    Returns a SweepReport (the CSV's path, variants in all, skipped, ran, failed, plots).
    """
    options, spec = sweep_arguments(options, spec, engine, fields)
    pairs = checked_specs(specs)
    if out is None:
        raise ArgumentError("give <out>, the sweep's folder")
    base = make_plan(spec)
    threads, batch = check_run_settings(options.threads, options.batch)
    check_backend(base, options.dask)
    variants = _variants(base, pairs, spec.overrides, options.plots)
    line = check_sweep_time(estimate_plans_s(variants.plans, threads), len(variants.grid),
                            allow_long)
    if on_estimate is not None:
        on_estimate(line)
    folder = Path(out)
    check_output_dir(folder, plot_names(options.plots or ()), force=True)  # a plot's name
    done = run_grid(variants, folder, sweep_config(base, variants.names), threads, batch,
                    progress_stream=progress_stream, dask=options.dask)
    return _report(variants, done, pairs, options.plots, folder)


def _report(variants: Variants, done: GridRun, specs: Sequence[GridSpec],
            plots: Sequence[str] | None, out: Path) -> SweepReport:
    """The sweep's plots, notes and report once its variants have run."""
    total = len(variants.grid)
    # (the rows are read back for the plots, or to count a resumed sweep's failures)
    drawn = bool(plots) and unplotted(specs) is None
    rows = read_results(out) if drawn or done.ran < total else []
    written, note = write_plots(rows, specs, plots, out) if plots else ([], "")
    notes = [*done.notes, *([note] if note else [])]
    failed = done.failed
    if done.ran < total:  # resumed: the failures among the rows already there count too
        failed = _failures(rows, variants.grid, variants.names)
    return SweepReport(csv_path=done.csv_path, total=total, skipped=total - done.ran,
                       ran=done.ran, failed=failed, plots=tuple(written), notes=tuple(notes))


def _variants(base: RunPlan, specs: Sequence[GridSpec], overrides: Any,
              plots: Sequence[str] | None) -> Variants:
    """The sweep's variants, each planned, its plots checked: a refused value or variant stops
    the sweep before any work."""
    names = _swept_names(specs, overrides)
    grid = expand_grid(specs)
    params_list = variant_parameters(grid, base.params)
    columns = columns_for(names, base.engine, base.scenario)
    check_plot_columns(plots, columns, names)
    check_swept(base, names)
    plans = variant_plans(base, params_list, grid)
    return Variants(base=base, names=names, grid=grid, plans=plans, columns=columns)




def check_swept_drive(base: RunPlan, names: Sequence[str]) -> None:
    """Refuse sweeping an Eq. 1 constant under a drive table, which does not read them (an
    excitation table reads force_offset_N, the start force)."""
    read = {"force_offset_N"} if base.drive.kind == "excitation_1" else set()
    swept = [name for name in names if name in EQ1_CONSTANTS - read]
    if swept and base.drive.is_table:
        raise ArgumentError(
            f"{swept[0]} is swept, but under a drive table the Eq. 1 constants are not read "
            "(the table is held fixed over the sweep); sweep another field or drop the table"
        )


def _swept_names(specs: Sequence[GridSpec], overrides: Any) -> list[str]:
    """The swept fields' names; refused: no spec, or a field both swept and set."""
    if not specs:
        raise ArgumentError(
            "give at least one swept field in <specs> (NAME=START:STOP:N or NAME=v1,v2)"
        )
    names = [name for name, _ in specs]
    fixed = sorted(set(names) & set(overrides))
    if fixed:
        raise ArgumentError(
            f"{fixed[0]} is both swept and set; sweep it or set it (<fixed>), not both"
        )
    return names


def _failures(rows: Sequence[Row], grid: Sequence[Variant], names: Sequence[str]) -> int:
    """How many of the grid's variants have an error row among the sweep's rows."""
    wanted = {variant_key(values, names) for values in grid}
    return sum(1 for row in rows if row.get("error") and variant_key(row, names) in wanted)
