"""Solvers that cannot share a process: the casadi package and OpenSim's Moco.

OpenSim's wheels bundle their own CasADi library under the same file name as the casadi
package's (libcasadi.so.3.7) but of another version (3.6.5 in OpenSim 4.6, 3.8 in casadi 3.8):
the dynamic loader keeps whichever a process loads first, and the other's extension then fails
to load (an undefined symbol). So a job that needs one of the two runs in a fresh process
(multiprocessing's "spawn" start) whenever the other is already imported here, and in this
process otherwise; its result comes back pickled, its exceptions re-raised as they were.

Importing opensim also puts its own folder first on LD_LIBRARY_PATH and PATH (and sets
SIMBODY_HOME) for the process and its children; a spawned process would then load OpenSim's
CasADi library again. The workers start with those entries taken out (`without_opensim_paths`).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

Result = TypeVar("Result")

# The import name of each side, and the one it cannot load beside
CONFLICTS = {"casadi": "opensim", "opensim": "casadi"}

__all__ = ["CONFLICTS", "map_apart", "needs_fresh_process", "run_apart", "without_opensim_paths"]


def needs_fresh_process(library: str) -> bool:
    """True when ``library`` ("casadi" or "opensim") cannot load in this process, because the
    other is imported here (and ``library`` itself is not)."""
    if library not in CONFLICTS:
        raise ValueError(f"library must be one of {', '.join(CONFLICTS)}, got {library!r}")
    return CONFLICTS[library] in sys.modules and library not in sys.modules


def run_apart(library: str, job: Callable[..., Result], *args: Any, **kwargs: Any) -> Result:
    """``job(*args, **kwargs)``, in a fresh process when `needs_fresh_process` (``job`` then
    a module-level function, its arguments and result picklable); returns its result."""
    if not needs_fresh_process(library):
        return job(*args, **kwargs)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        with without_opensim_paths():  # the worker starts here, with this environment
            future = pool.submit(job, *args, **kwargs)
        with _workers_stopped_on_interrupt(pool):
            return future.result()


def map_apart(job: Callable[[Any], Result], items: Iterable[Any], workers: int) -> list[Result]:
    """``[job(item) for item in items]`` on ``workers`` fresh processes (spawned, so each can
    load either library whatever this process imported); results in the items' order."""
    items = list(items)
    if not items:
        return []
    with ProcessPoolExecutor(max(1, min(workers, len(items))),
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        with without_opensim_paths():  # the workers start here, with this environment
            futures = [pool.submit(job, item) for item in items]
        with _workers_stopped_on_interrupt(pool):
            return [future.result() for future in futures]


@contextlib.contextmanager
def _workers_stopped_on_interrupt(pool: ProcessPoolExecutor) -> Iterator[None]:
    """On Ctrl-C (or SIGTERM's exception) while waiting, end the pool's workers at once rather
    than wait for their jobs (a solve of minutes), then let the interrupt go on."""
    try:
        yield
    except (KeyboardInterrupt, SystemExit):
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise


@contextlib.contextmanager
def without_opensim_paths() -> Iterator[None]:
    """os.environ without the opensim package's folder on LD_LIBRARY_PATH and PATH and without
    its SIMBODY_HOME, restored on leaving (a no-op where opensim is not imported)."""
    module = sys.modules.get("opensim")
    folder = os.path.dirname(getattr(module, "__file__", "") or "")
    if not folder:
        yield
        return
    saved = {name: os.environ.get(name) for name in ("LD_LIBRARY_PATH", "PATH", "SIMBODY_HOME")}
    try:
        for name in ("LD_LIBRARY_PATH", "PATH"):
            value = saved[name]
            if value is not None:
                kept = [p for p in value.split(os.pathsep) if p != folder]
                os.environ[name] = os.pathsep.join(kept)
        if saved["SIMBODY_HOME"] == folder:
            del os.environ["SIMBODY_HOME"]
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
