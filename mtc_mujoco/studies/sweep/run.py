"""Parameter sweeps: the full grid of some `Parameters` fields, one row per variant.

`mtc-mujoco sweep --engine mujoco --grid body_mass_kg=30:60:4 --grid junction_mass_kg=0.05,0.1
--out DIR` runs every combination. The pipeline is

  make variants (`expand_grid`, `variant_parameters`) -> split into batches (`split_batches`)
  -> run a batch (`run_batch`: a pure function of its variants, picklable in and out, so any
  worker can run it) -> write the batch's rows to the sweep's database (`sweep_store`), in order.

Batches run side by side on `--threads` worker processes (each keeps its own pool of MuJoCo
models and one MjData, `mtc_mujoco.engines.mujoco.batch`). Each variant's row is what
`simulate(...)` gives for it, bit for bit: the single MuJoCo run is a batch of one through the
same functions (the free scenario's chunked rollouts included, see `engines.mujoco.batch`).

A sweep runs under one drive (`core.drive`), held fixed: Eq. 1, whose constants may be swept,
or a table, under which they are not read (sweeping one is refused); a table is part of the
sweep's settings, by its content (`sweep_store.sweep_config`).

A sweep resumes from its database (`mtc_mujoco.studies.sweep.store`, `DIR/sweep.sqlite`):
variants already there (the same key: settings and normalised values) are not rerun, and every
batch goes in with one transaction, so a killed sweep keeps each batch it finished. `sweep.csv`
is exported from the database, never read back.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.invariants import check_plan
from mtc_mujoco.core.parameters import Parameters, check_scenario_fields
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.progress import tqdm
from mtc_mujoco.core.reads import EQ1_CONSTANTS
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.core.validation import count_text
from mtc_mujoco.engines.registry import check_engine, make_plan, plan_variant
from mtc_mujoco.studies.sweep import table as sweep_csv
from mtc_mujoco.studies.sweep.grid import (  # noqa: F401  (re-exported: part of this API)
    MAX_VARIANTS,
    check_swept_read,
    checked_specs,
    describe_variant,
    expand_grid,
    parse_param_spec,
    variant_parameters,
)
from mtc_mujoco.studies.sweep.plots import check_plot_columns, plot_names, unplotted, write_plots
from mtc_mujoco.studies.sweep.store import (  # noqa: F401  (re-exported: part of this API)
    STORE_NAME,
    check_unique,
    open_store,
    read_results,
    sweep_config,
)
from mtc_mujoco.studies.sweep.table import (  # noqa: F401  (re-exported: part of this API)
    CSV_NAME,
    STRING_COLUMNS,
    _prepare_out,
    _rows,
    _variant_key,
    columns_for,
    read_sweep_csv,
)
from mtc_mujoco.studies.sweep.workers import (  # noqa: F401  (LOCK_NAME: part of this API)
    LOCK_NAME,
    check_workers,
    executor,
    one_writer,
)

# Re-exported: the CSV's names are part of this module's API (defined in `sweep_csv`).
CONFIG_NAME = sweep_csv.CONFIG_NAME
HEADER_KEYS = sweep_csv.HEADER_KEYS
SUMMARY_KEYS = sweep_csv.SUMMARY_KEYS
MUJOCO_KEYS = sweep_csv.MUJOCO_KEYS
OPENSIM_KEYS = sweep_csv.OPENSIM_KEYS
FREE_KEYS = sweep_csv.FREE_KEYS

DEFAULT_PLOTS = ("tendon_force_peak_N", "tendon_elongation_peak_mm")
# Variants per batch: MuJoCo batches share one rollout call (256 paper variants are ~0.3 s of
# stepping, so a killed sweep loses little, and each batch costs one fsync); the bond graph
# appends every run (~1.5 s each).
DEFAULT_BATCH = {"mujoco": 256, "bondgraph": 1, "analytic": 16, "opensim": 1}


def variant_plans(base: RunPlan, params_list: list[Parameters],
                  grid: list[dict] | None = None) -> list[RunPlan]:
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


# --------------------------------------------------------------------------------------------
# Running variants: make plans -> split into batches -> run a batch -> append its rows
# --------------------------------------------------------------------------------------------
def run_batch(plans: list[RunPlan]) -> list[BatchRow]:
    """Each variant's row: its summary (the CSV's output columns) or its error text.

    A pure function of its plans, picklable in and out, so a batch can run on any worker (a
    thread, a process, a remote machine): each row is what `simulate` reports for the plan.
    MuJoCo batches run through `mtc_mujoco.engines.mujoco.batch` (one rollout call per batch on
    this thread), or, with the plan's backend "warp", as one MuJoCo Warp launch
    (`mtc_mujoco.engines.warp.batch`, float32: peaks within 1e-4 of C MuJoCo, not
    bit-identical); the other engines run one variant after another.
    """
    if not plans:
        return []
    if plans[0].backend == "warp":
        from mtc_mujoco.engines.warp.batch import run_warp_batch

        return run_warp_batch(plans)
    if plans[0].engine == "mujoco":
        from mtc_mujoco.engines.mujoco.batch import run_plans

        return run_plans(plans)
    return [_run_other(plan) for plan in plans]


def batch_rows(values_list, plans, columns) -> tuple[list[list[str]], int]:
    """A batch's CSV rows (cells as text) and how many of them are failures: `run_batch` and
    the formatting together, so that a worker process does both and the one writer only
    appends. `values_list` holds each variant's swept values (its row's first cells)."""
    results = run_batch(plans)
    rows = _rows(values_list, range(len(values_list)), results, columns)
    return rows, sum(not result.ok for result in results)


def _run_other(plan: RunPlan) -> BatchRow:
    from mtc_mujoco.engines.simulate import run_plan

    try:
        summary = run_plan(plan).summary
    except RunFailure as error:  # a run's failure, not the sweep's
        return BatchRow.failed(plan, error.template)
    except (FloatingPointError, RuntimeError) as error:
        return BatchRow(plan, error=str(error))
    summary.pop("parameters", None)
    return BatchRow(plan, summary=summary)


def split_batches(indices: list[int], batch: int) -> list[list[int]]:
    """Consecutive slices of at most `batch` indices."""
    return [indices[start : start + batch] for start in range(0, len(indices), batch)]


def _ordered_results(submit, batches: list, workers: int):
    """(batch, results) in order, at most 2 x workers batches in flight."""
    from collections import deque

    pending: deque = deque()
    for batch in batches:
        pending.append((batch, submit(batch)))
        if len(pending) >= 2 * workers:
            done, future = pending.popleft()
            yield done, future.result()
    while pending:
        done, future = pending.popleft()
        yield done, future.result()


def run_batches(
    base: RunPlan, grid, plans, todo, write, columns, threads, batch, advance=None,
    dask=None,
) -> int:
    """Run the variants `todo` (indices into grid / plans)
    in batches on `threads` workers, or as tasks on a Dask cluster (`dask`: an address or
    "local[:N]"), and hand each finished batch to `write(indices, rows)` (the store's one
    writer), in batch order (`advance(n)` after each); returns how many of the rows are
    failures."""
    if batch is None:  # a GPU backend wants its launches large; the CPU's workers, several each
        batch = DEFAULT_BATCH[base.engine] if base.backend != "cpu" else default_batch(
            base.engine, len(todo), threads
        )
    batches = split_batches(todo, batch)
    if dask is not None and batches:
        return _run_on_dask(dask, grid, plans, batches, write, columns, advance)

    def arguments(ix):
        return ([grid[i] for i in ix], [plans[i] for i in ix], columns)

    pool = None
    if base.backend != "cpu" or threads == 1 or len(batches) <= 1:
        # here: a backend's one launch per batch on this process's device, or one worker
        stream = ((ix, batch_rows(*arguments(ix))) for ix in batches)
    else:
        pool = executor(threads)
        stream = _ordered_results(lambda ix: pool.submit(batch_rows, *arguments(ix)), batches,
                                  threads)
    done = failed = 0  # batches come back in order, so the one that fails is batches[done]
    try:
        for current, (rows, errors) in stream:
            write(current, rows)
            done += 1
            failed += errors
            if advance is not None:
                advance(len(current))
    except ValueError as error:
        first = batches[done][0]
        which = describe_variant(grid[first])
        # keep the argument marks of the API's message, so the CLI names its own options
        text = getattr(error, "template", str(error))
        raise ArgumentError(f"batch from variant {first + 1} ({which}): {text}") from None
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    return failed


def _run_on_dask(dask, grid, plans, batches, write, columns, advance) -> int:
    """The batches as tasks on a Dask cluster, the same `run_batch` on the workers; only this
    client writes rows, in batch order, so the store is a local sweep's and resumes like one (a
    worker lost mid-batch has its batch rerun elsewhere by Dask's scheduler). Returns how many
    rows are failures."""
    from mtc_mujoco.studies.sweep.distributed import dask_client, map_batches

    failed = 0

    def on_result(k: int, results) -> None:
        nonlocal failed
        write(batches[k], _rows(grid, batches[k], results, columns))
        failed += sum(not result.ok for result in results)
        if advance is not None:
            advance(len(batches[k]))

    plan_lists = [[plans[i] for i in ix] for ix in batches]
    with dask_client(dask) as client:
        map_batches(client, run_batch, plan_lists, on_result, args=(), ordered=True)
    return failed


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------
@dataclass
class SweepReport:
    """What a sweep did: its CSV, variants in all, skipped (resumed), ran and failed, its plots."""

    csv_path: Path
    total: int
    skipped: int
    ran: int
    failed: int
    plots: list[Path]
    notes: list[str] = field(default_factory=list)


def check_backend(base: RunPlan, dask: str | None) -> None:
    """Refuse a bad --dask before work (the plan's backend was checked when it was made)."""
    if dask is not None:
        from mtc_mujoco.studies.sweep.distributed import parse_dask_address

        parse_dask_address(dask)


def check_run_settings(threads, batch):
    """Refuse bad sweep settings before any work; (threads with its default filled, batch or
    None for `default_batch`)."""
    threads = (os.cpu_count() or 1) if threads is None else check_workers("threads", threads)
    if batch is not None and batch < 1:
        raise ArgumentError(f"<batch> {count_text(batch)} must be at least 1")
    return threads, batch


def default_batch(engine: str, variants: int, workers: int) -> int:
    """Variants per batch when none is given: the engine's `DEFAULT_BATCH`, but small enough
    that every worker gets about four batches (a short sweep still runs on all cores, and the
    last batches do not leave a core idle for long)."""
    return max(1, min(DEFAULT_BATCH[engine], math.ceil(variants / (4 * workers))))


def run_grid(
    base: RunPlan,
    names: list[str],
    grid: list[dict],
    out: Path,
    config: dict,
    threads: int,
    batch: int | None,
    progress_stream=None,
    advance=None,
    params_list: list[Parameters] | None = None,
    dask: str | None = None,
    announce=None,
) -> tuple[Path, int, int, list[str]]:
    """Run the variants of `grid` (dicts of `names` applied to the base plan's parameters) not
    yet in `out`/sweep.csv and append their rows; (csv path, how many ran, how many of those
    failed, notes). `config` is kept beside the CSV (sweep.json) and a folder holding another
    run's is refused; `advance(n)` replaces the built-in progress bar; `announce(plans)` is
    called with every variant's plan before any work (it may refuse them). Used by
    `run_sweep` and by the sensitivity study."""
    check_scenario_fields(base.scenario, names, None if "muscle_model" in names else "eq1")
    check_swept_drive(base, names)
    if params_list is None:
        params_list = variant_parameters(grid, base.params)
    plans = variant_plans(base, params_list, grid)  # every refusal before any folder is made
    if announce is not None:
        announce(plans)
    keys = check_unique(config, grid, names)
    columns = columns_for(names, base.engine, base.scenario)
    _prepare_out(out)
    with one_writer(out):
        return _run_grid_locked(
            base, names, grid, out, config, threads, batch, progress_stream, advance, plans,
            dask, columns, keys,
        )


def _run_grid_locked(
    base, names, grid, out, config, threads, batch, progress_stream, advance, plans, dask,
    columns, keys,
):
    """`run_grid`'s work, with the folder's writer lock held."""
    store = open_store(out, config, columns, names)
    try:
        done = store.done_keys()
        todo = [i for i, key in enumerate(keys) if key not in done]
        failed = _run_todo(base, grid, plans, todo, store, keys, columns, threads, batch,
                           progress_stream, advance, dask)
    finally:
        store.close()
    return store.csv_path, len(todo), failed, store.notes


def _run_todo(base, grid, plans, todo, store, keys, columns, threads, batch, progress_stream,
              advance, dask) -> int:
    def write(indices, rows):
        store.append([keys[i] for i in indices], rows)

    bar = None
    if advance is None:
        # A bar in a terminal or a Jupyter notebook, nothing in a log file (core.progress).
        bar = tqdm(
            total=len(todo), desc="sweep", unit="variant", file=progress_stream, disable=None
        )
        advance = bar.update
    try:
        return run_batches(
            base, grid, plans, todo, write, columns, threads, batch, advance, dask
        )
    finally:
        if bar is not None:
            bar.close()


def run_sweep(
    scenario: str,
    engine: str,
    specs: list[tuple[str, list]],
    out: str | os.PathLike,
    threads: int | None = None,
    batch: int | None = None,
    timestep_s: float | None = None,
    duration_s: float | None = None,
    plots: tuple[str, ...] | list[str] | None = DEFAULT_PLOTS,
    progress_stream=None,
    dask: str | None = None,
    backend: str = "cpu",
    *,
    params: Parameters | None = None,
    counter_movement: bool = False,
    announce=None,
    **overrides,
) -> SweepReport:
    """Run the full grid of `specs` and write one CSV row per variant (see the module doc).

    Args:
        scenario: as for `simulate`, "paper" or "free".
        engine: as for `simulate`, "analytic", "bondgraph", "mujoco" or "opensim".
        specs: (field name, values) pairs, or a dict of each name's values; every
            combination runs, the last varying fastest (`parse_param_spec` reads
            ``NAME=START:STOP:N`` and ``NAME=v1,v2``).
        out: the sweep folder (sweep.csv, sweep.json, plots); a folder of the same sweep is
            resumed, one of another is refused.
        threads: worker processes (default: every core).
        batch: variants per batch (default: sized so each worker gets about four).
        timestep_s: as for `simulate` [s], the same for every variant (default: each
            variant's own).
        duration_s: as for `simulate` [s], the same for every variant (default: each
            variant's own).
        plots: summary keys to plot against the swept fields.
        dask: run the batches on a Dask cluster ("local[:N]" or a scheduler address).
        backend: "cpu" (C MuJoCo) or "warp" (MuJoCo Warp, MuJoCo engine only).
        params: the base `Parameters` every variant changes, as for `simulate`.
        counter_movement: the free scenario's counter-movement start, as for `simulate`.
        announce: called with every variant's `RunPlan` once they are made, before any work
            (the command line states the sweep's estimate there, and may refuse it).
        **overrides: `Parameters` fields of the base run, as for `simulate` (e.g.
            ``muscle_model="hill"``).

    Returns a SweepReport (the CSV's path, variants in all, skipped, ran, failed, plots).
    """
    specs = checked_specs(specs)
    base = make_plan(scenario, engine, duration_s=duration_s, timestep_s=timestep_s,
                     params=params, counter_movement=counter_movement, backend=backend,
                     **overrides)
    threads, batch = check_run_settings(threads, batch)
    check_backend(base, dask)
    names, grid, params_list = _checked_grid(base, specs, overrides, plots)
    out = Path(out)
    check_output_dir(out, plot_names(plots or ()), force=True)  # a folder at a plot's name
    csv_path, ran, failed, notes = run_grid(
        base, names, grid, out, sweep_config(base, names),
        threads, batch, progress_stream, params_list=params_list, dask=dask, announce=announce,
    )
    # (the rows are read back for the plots, or to count a resumed sweep's failures)
    drawn = bool(plots) and unplotted(specs) is None
    rows = read_results(out) if drawn or ran < len(grid) else []
    written = _plots_and_notes(rows, specs, plots, out, notes)
    if ran < len(grid):  # resumed: the failures among the rows already there count too
        failed = _failures(rows, grid, names)
    return SweepReport(csv_path, len(grid), len(grid) - ran, ran, failed, written, notes)


def _checked_grid(base: RunPlan, specs, overrides: dict, plots):
    """(swept names, the grid, each variant's Parameters) of a sweep, its plots checked; a
    refused value stops the sweep before any work."""
    names = _swept_names(specs, overrides)
    grid = expand_grid(specs)
    params_list = variant_parameters(grid, base.params)
    columns = columns_for(names, base.engine, base.scenario)
    check_plot_columns(plots, columns, names)
    return names, grid, params_list




def check_swept_drive(base: RunPlan, names: list[str]) -> None:
    """Refuse sweeping an Eq. 1 constant under a drive table, which does not read them (an
    excitation table reads force_offset_N, the start force)."""
    read = {"force_offset_N"} if base.drive.kind == "excitation_1" else set()
    swept = [name for name in names if name in EQ1_CONSTANTS - read]
    if swept and base.drive.is_table:
        raise ArgumentError(
            f"{swept[0]} is swept, but under a drive table the Eq. 1 constants are not read "
            "(the table is held fixed over the sweep); sweep another field or drop the table"
        )


def _swept_names(specs: list[tuple[str, list]], overrides: dict) -> list[str]:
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


def _plots_and_notes(rows: list[dict], specs, plots, out: Path, notes: list[str]) -> list[Path]:
    """The sweep's plots (none unless asked); a plot's note joins ``notes``."""
    if not plots:
        return []
    written, note = write_plots(rows, specs, plots, out)
    if note:
        notes.append(note)
    return written


def _failures(rows: list[dict], grid: list[dict], names: list[str]) -> int:
    """How many of the grid's variants have an error row among the sweep's rows."""
    wanted = {_variant_key(values, names) for values in grid}
    return sum(1 for row in rows if row.get("error") and _variant_key(row, names) in wanted)


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------
