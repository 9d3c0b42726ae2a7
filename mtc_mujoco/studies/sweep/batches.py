"""Running a sweep's variants: split into batches -> run a batch -> hand its rows to the writer.

`run_batch` is a pure function of its plans, picklable in and out, so any worker can run it (a
process of this machine, a Dask worker); `run_batches` runs them on worker processes or a Dask
cluster and hands each finished batch's rows to the sweep's one writer, in batch order.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.studies.sweep.grid import describe_variant
from mtc_mujoco.studies.sweep.options import DEFAULT_BATCH
from mtc_mujoco.studies.sweep.table import csv_rows
from mtc_mujoco.studies.sweep.workers import executor

# a batch's rows go to the sweep's one writer: (variant indices, each row's cells as text)
Write = Callable[[list[int], list[list[str]]], None]
Advance = Callable[[int], object]


@dataclass(frozen=True, kw_only=True)
class Variants:
    """A sweep's variants, every one planned before any run: the base plan, the swept
    fields' names, each variant's values and plan, and the CSV's columns."""

    base: RunPlan
    names: list[str]
    grid: list[dict[str, Any]]
    plans: list[RunPlan]
    columns: list[str]


def run_batch(plans: list[RunPlan]) -> list[BatchRow]:
    """Each variant's row: its summary (the CSV's output columns) or its error text.

    Each row is what `simulate` reports for the plan. MuJoCo batches run through
    `mtc_mujoco.engines.mujoco.batch` (one rollout call per batch on this thread), or, with the
    plan's backend "warp", as one MuJoCo Warp launch (`mtc_mujoco.engines.warp.batch`,
    float32: peaks within 1e-4 of C MuJoCo, not bit-identical); the other engines run one
    variant after another.
    """
    if not plans:
        return []
    if plans[0].backend == "warp":
        from mtc_mujoco.engines.warp.batch import run_warp_batch

        return list(run_warp_batch(plans))
    if plans[0].engine == "mujoco":
        from mtc_mujoco.engines.mujoco.batch import run_plans

        return list(run_plans(plans))
    return [_run_other(plan) for plan in plans]


def batch_rows(values_list: list[dict[str, Any]], plans: list[RunPlan],
               columns: list[str]) -> tuple[list[list[str]], int]:
    """A batch's CSV rows (cells as text) and how many of them are failures: `run_batch` and
    the formatting together, so that a worker process does both and the one writer only
    appends. `values_list` holds each variant's swept values (its row's first cells)."""
    results = run_batch(plans)
    rows = csv_rows(values_list, range(len(values_list)), results, columns)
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


def default_batch(engine: str, variants: int, workers: int) -> int:
    """Variants per batch when none is given: the engine's `DEFAULT_BATCH`, but small enough
    that every worker gets about four batches (a short sweep still runs on all cores, and the
    last batches do not leave a core idle for long)."""
    return max(1, min(DEFAULT_BATCH[engine], math.ceil(variants / (4 * workers))))


def _ordered_results(submit: Callable[[list[int]], Future], batches: list[list[int]],
                     workers: int) -> Iterator[tuple[list[int], Any]]:
    """(batch, results) in order, at most 2 x workers batches in flight."""
    pending: deque[tuple[list[int], Future]] = deque()
    for batch in batches:
        pending.append((batch, submit(batch)))
        if len(pending) >= 2 * workers:
            done, future = pending.popleft()
            yield done, future.result()
    while pending:
        done, future = pending.popleft()
        yield done, future.result()


def run_batches(variants: Variants, todo: list[int], write: Write, threads: int,
                batch: int | None, advance: Advance | None = None,
                dask: str | None = None) -> int:
    """Run the variants `todo` (indices into `variants`) in batches on `threads` workers, or
    as tasks on a Dask cluster (`dask`: an address or "local[:N]"), and hand each finished
    batch to `write(indices, rows)` (the store's one writer), in batch order (`advance(n)`
    after each); returns how many of the rows are failures."""
    base = variants.base
    if batch is None:  # a GPU backend wants its launches large; the CPU's workers, several each
        batch = DEFAULT_BATCH[base.engine] if base.backend != "cpu" else default_batch(
            base.engine, len(todo), threads
        )
    batches = split_batches(todo, batch)
    if dask is not None and batches:
        return _run_on_dask(dask, variants, batches, write, advance)
    if base.backend != "cpu" or threads == 1 or len(batches) <= 1:
        # here: a backend's one launch per batch on this process's device, or one worker
        stream: Iterable[tuple[list[int], Any]] = (
            (ix, batch_rows(*_arguments(variants, ix))) for ix in batches)
        return _write_stream(stream, variants, batches, write, advance)
    with executor(threads) as pool:  # its exit: pending batches cancelled, Ctrl-C kills
        submit = pool.submit
        stream = _ordered_results(lambda ix: submit(batch_rows, *_arguments(variants, ix)),
                                  batches, threads)
        return _write_stream(stream, variants, batches, write, advance)


def _arguments(variants: Variants, ix: list[int]) -> tuple[list[dict[str, Any]],
                                                            list[RunPlan], list[str]]:
    return [variants.grid[i] for i in ix], [variants.plans[i] for i in ix], variants.columns


def _write_stream(stream: Iterable[tuple[list[int], Any]], variants: Variants,
                  batches: list[list[int]], write: Write, advance: Advance | None) -> int:
    """Write each batch of the stream as it comes (in order); how many rows are failures. A
    refusal inside a batch names the batch's first variant."""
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
        which = describe_variant(variants.grid[first])
        # keep the argument marks of the API's message, so the CLI names its own options
        text = getattr(error, "template", str(error))
        raise ArgumentError(f"batch from variant {first + 1} ({which}): {text}") from None
    return failed


def _run_on_dask(dask: str, variants: Variants, batches: list[list[int]], write: Write,
                 advance: Advance | None) -> int:
    """The batches as tasks on a Dask cluster, the same `run_batch` on the workers; only this
    client writes rows, in batch order, so the store is a local sweep's and resumes like one (a
    worker lost mid-batch has its batch rerun elsewhere by Dask's scheduler). Returns how many
    rows are failures."""
    from mtc_mujoco.studies.sweep.distributed import dask_client, map_batches

    failed = 0

    def on_result(k: int, results: Any) -> None:
        nonlocal failed
        write(batches[k], csv_rows(variants.grid, batches[k], results, variants.columns))
        failed += sum(not result.ok for result in results)
        if advance is not None:
            advance(len(batches[k]))

    plan_lists = [[variants.plans[i] for i in ix] for ix in batches]
    with dask_client(dask) as client:
        map_batches(client, run_batch, plan_lists, on_result, args=(), ordered=True)
    return failed
