"""Batches of variants as tasks on a dask.distributed cluster; the client alone writes the rows.

`--dask ADDRESS` is a running scheduler (``tcp://host:8786`` or ``host:8786``); `--dask local` or
`--dask local:N` starts a `LocalCluster` of N single-threaded worker processes on this machine
(N = the CPU count by default). `map_batches` submits one task per batch and hands each batch's
rows to `on_result` in the client as the tasks finish, so only the client writes the CSV: a task
that runs twice cannot write twice, and a batch whose worker dies is rerun on another worker by
the scheduler (up to `distributed.scheduler.allowed-failures` times, 3 by default) before its
rows are written. The rows are those of the batch function, wherever it ran.

dask is an optional extra (``pip install 'mtc_mujoco[dask]'``); every dask import is inside the
functions, so importing this module needs no dask. A remote worker must have mtc_mujoco (and
mujoco) installed: the batch function is sent by reference, its module imported on the worker.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from mtc_mujoco.core.errors import ArgumentError, MissingDependency, RunFailure

DASK_EXTRA = "pip install 'mtc_mujoco[dask]'"
_ADDRESS = re.compile(r"^(?:(tcp|tls|ucx|inproc|ws|wss)://)?([A-Za-z0-9_.\-\[\]:]+):(\d{1,5})$")


@dataclass(frozen=True)
class DaskSpec:
    """Where batches run: a LocalCluster of `workers` processes, or the scheduler at `address`."""

    address: str | None  # None: a LocalCluster on this machine
    workers: int | None = None  # LocalCluster size

    @property
    def is_local(self) -> bool:
        """True for a LocalCluster on this machine, False for a scheduler address."""
        return self.address is None

    def describe(self) -> str:
        """For messages and logs: "local:4" or the scheduler's address."""
        return f"local:{self.workers}" if self.is_local else str(self.address)


def parse_dask_address(text: str) -> DaskSpec:
    """``local``, ``local:N`` or a scheduler address ``[tcp://]host:port``; one-line
    ArgumentError naming the option otherwise."""
    raw = text.strip()
    if raw == "local" or raw.startswith("local:"):
        count = raw.partition(":")[2]
        if not count:
            return DaskSpec(None, os.cpu_count() or 1)
        if not count.isdigit() or int(count) < 1:
            raise ArgumentError(
                f"<dask> {text!r}: N in local:N must be a whole number >= 1, e.g. <dask> local:4"
            )
        from mtc_mujoco.studies.sweep.workers import check_workers

        return DaskSpec(None, check_workers("dask", int(count)))
    match = _ADDRESS.match(raw)
    if not match or not 0 < int(match.group(3)) < 65536:
        raise ArgumentError(
            f"<dask> {text!r} is neither local[:N] nor a scheduler address; write e.g. "
            "<dask> local:4 or <dask> tcp://scheduler-host:8786"
        )
    scheme = match.group(1) or "tcp"
    return DaskSpec(f"{scheme}://{match.group(2)}:{match.group(3)}")


def _distributed() -> ModuleType:
    try:
        import distributed
    except ImportError:
        raise MissingDependency(
            f"<dask> needs dask.distributed, which is not installed; {DASK_EXTRA}"
        ) from None
    return distributed


@contextlib.contextmanager
def dask_client(spec: DaskSpec | str, timeout_s: float = 30.0) -> Iterator[Any]:
    """A connected `distributed.Client` for the spec (a DaskSpec or --dask text); a LocalCluster
    it started is closed on exit. A scheduler that does not answer within `timeout_s` is a
    one-line RunFailure naming the option."""
    if isinstance(spec, str):
        spec = parse_dask_address(spec)
    distributed = _distributed()
    if spec.is_local:
        # One thread per worker process: MuJoCo and numpy would otherwise share a process's
        # cores between tasks; processes (not threads) so a killed worker takes only its batch.
        cluster = distributed.LocalCluster(
            n_workers=spec.workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,  # no web server (nor a clash on port 8787)
            silence_logs=logging.ERROR,
        )
        try:
            with distributed.Client(cluster) as client:
                yield client
        finally:
            cluster.close()
        return
    try:
        client = distributed.Client(spec.address, timeout=timeout_s)
    except (OSError, TimeoutError) as error:
        raise RunFailure(
            f"<dask> {spec.address}: no scheduler answered within {timeout_s:g} s ({error}); "
            "start one with `dask scheduler` or check the address"
        ) from None
    with client:
        yield client


class BatchLost(RunFailure):
    """A batch's task failed on every worker the scheduler tried (workers killed repeatedly)."""


def map_batches(
    client: Any,
    batch_fn: Callable[..., Any],
    batches: Sequence[Any],
    on_result: Callable[[int, Any], None],
    args: tuple[Any, ...] = (),
    kwargs: dict[str, Any] | None = None,
    ordered: bool = False,
) -> None:
    """Run ``batch_fn(batch, *args, **kwargs)`` for every batch as one task and call
    ``on_result(batch_index, rows)`` here, in the client, once per batch.

    `ordered=False` hands batches over as they finish (`as_completed`); `ordered=True` in batch
    order (finished batches wait in the client's memory for the ones before them), so that a
    CSV is laid out as a local run lays it out. Every batch reaches on_result exactly once.
    A killed worker's batch is rerun by the scheduler; one that killed `allowed-failures + 1`
    workers raises BatchLost. An exception raised by batch_fn is raised here (its own type,
    noted with the batch), after the tasks not yet finished are cancelled.
    """
    distributed = _distributed()
    kwargs = kwargs or {}
    token = uuid.uuid4().hex[:8]  # keys unique to this call on a shared scheduler
    futures = {}
    for index, batch in enumerate(batches):
        future = client.submit(
            batch_fn, batch, *args, key=f"mtc-batch-{index}-{token}", pure=False, **kwargs
        )
        futures[future.key] = (index, future)
    completed = distributed.as_completed([f for _, f in futures.values()])
    waiting: dict[int, object] = {}
    next_index = 0
    try:
        for future in completed:
            index = futures.pop(future.key)[0]  # dropped here: the cluster frees its result
            rows = _result(distributed, future, index)
            if not ordered:
                on_result(index, rows)
                continue
            waiting[index] = rows
            while next_index in waiting:
                on_result(next_index, waiting.pop(next_index))
                next_index += 1
    finally:
        client.cancel([f for _, f in futures.values() if not f.done()])  # after an error


def _result(distributed: ModuleType, future: Any, index: int) -> Any:
    try:
        return future.result()
    except distributed.KilledWorker as error:
        raise BatchLost(
            f"batch {index} was lost: every worker that ran it died ({error}); the workers may "
            "be short of memory, or see distributed.scheduler.allowed-failures"
        ) from None
    except Exception as error:
        error.add_note(f"in batch {index} (dask task {future.key})")
        raise
