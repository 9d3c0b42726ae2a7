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
A process that inherited that path (a command started from a notebook or a test run that had
imported opensim) finds OpenSim's CasADi library before the casadi package's own, since the
loader searches LD_LIBRARY_PATH first and reads it once, at the process's start: there casadi
runs in a fresh process too, started without the entry.
"""

from __future__ import annotations

import contextlib
import importlib.util
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

from mtc_mujoco.core.interrupts import ignore_interrupts, workers_stopped_on_interrupt

Result = TypeVar("Result")

# The import name of each side, and the one it cannot load beside
CONFLICTS = {"casadi": "opensim", "opensim": "casadi"}

__all__ = ["CONFLICTS", "map_apart", "needs_fresh_process", "run_apart", "without_opensim_paths"]


def needs_fresh_process(library: str) -> bool:
    """True when ``library`` ("casadi" or "opensim") cannot load in this process, because the
    other is imported here (and ``library`` itself is not)."""
    if library not in CONFLICTS:
        raise ValueError(f"library must be one of {', '.join(CONFLICTS)}, got {library!r}")
    if library in sys.modules:
        return False
    if CONFLICTS[library] in sys.modules:
        return True
    return library == "casadi" and _opensim_on_loader_path()


def _opensim_folder() -> str:
    """The opensim package's folder (where its CasADi library lies), "" where it is absent;
    found without importing it."""
    module = sys.modules.get("opensim")
    origin = getattr(module, "__file__", None) if module is not None else None
    if origin is None:
        try:
            spec = importlib.util.find_spec("opensim")
        except (ImportError, ValueError):
            return ""
        origin = spec.origin if spec is not None else None
    return os.path.dirname(origin) if origin else ""


def _same_folder(entry: str, folder: str) -> bool:
    return bool(entry) and os.path.realpath(entry) == os.path.realpath(folder)


def _opensim_on_loader_path() -> bool:
    """Whether LD_LIBRARY_PATH names the opensim package's folder (inherited, as this process
    has not imported opensim): its CasADi library would be the one casadi's extension loads."""
    folder = _opensim_folder()
    entries = os.environ.get("LD_LIBRARY_PATH", "").split(os.pathsep)
    return bool(folder) and any(_same_folder(entry, folder) for entry in entries)


def run_apart(library: str, job: Callable[..., Result], *args: Any, **kwargs: Any) -> Result:
    """``job(*args, **kwargs)``, in a fresh process when `needs_fresh_process` (``job`` then
    a module-level function, its arguments and result picklable); returns its result."""
    if not needs_fresh_process(library):
        return job(*args, **kwargs)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                             initializer=ignore_interrupts) as pool:
        with workers_stopped_on_interrupt(pool):
            with without_opensim_paths():  # the worker starts here, with this environment
                future = pool.submit(job, *args, **kwargs)
            return future.result()


def map_apart(job: Callable[[Any], Result], items: Iterable[Any], workers: int) -> list[Result]:
    """``[job(item) for item in items]`` on ``workers`` fresh processes (spawned, so each can
    load either library whatever this process imported); results in the items' order."""
    items = list(items)
    if not items:
        return []
    with ProcessPoolExecutor(max(1, min(workers, len(items))),
                             mp_context=multiprocessing.get_context("spawn"),
                             initializer=ignore_interrupts) as pool:
        with workers_stopped_on_interrupt(pool):
            with without_opensim_paths():  # the workers start here, with this environment
                futures = [pool.submit(job, item) for item in items]
            return [future.result() for future in futures]


@contextlib.contextmanager
def without_opensim_paths() -> Iterator[None]:
    """os.environ without the opensim package's folder on LD_LIBRARY_PATH and PATH and without
    its SIMBODY_HOME (whether this process's own import put them there or it inherited them),
    restored on leaving (a no-op where opensim is not installed)."""
    folder = _opensim_folder()
    if not folder:
        yield
        return
    saved = {name: os.environ.get(name) for name in ("LD_LIBRARY_PATH", "PATH", "SIMBODY_HOME")}
    try:
        for name in ("LD_LIBRARY_PATH", "PATH"):
            value = saved[name]
            if value is not None:
                kept = [p for p in value.split(os.pathsep) if not _same_folder(p, folder)]
                os.environ[name] = os.pathsep.join(kept)
        if saved["SIMBODY_HOME"] and _same_folder(saved["SIMBODY_HOME"], folder):
            del os.environ["SIMBODY_HOME"]
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
