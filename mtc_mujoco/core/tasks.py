"""A task graph on worker processes: each task a call whose inputs are other tasks' results,
run on ``jobs`` spawned workers, the task on the longest remaining path first.

    tasks = [Task(key="a", call=f, args=(1,)), Task(key="b", call=g, needs=("a",))]
    results = run_tasks(tasks, jobs=2)      # {"a": f(1), "b": g(f(1))}

Each worker is a fresh interpreter (the spawn start) that runs many tasks: a task sees only its
own arguments and inputs, so the results are the same whatever the number of workers. casadi
and opensim cannot share a process (`core.isolation`): a task that loads one of them names it
(``library``) and goes to a worker that has not loaded the other, which is replaced by a fresh
one when none is free. Workers ignore Ctrl-C and exit when their parent is gone; the parent
stops them when a task fails, on Ctrl-C and on SIGTERM (`transactions.Terminated`), and raises
the task's own exception.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import pickle
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from mtc_mujoco.core import progress
from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.interrupts import redeliver, signals_noticed
from mtc_mujoco.core.isolation import CONFLICTS, without_opensim_paths
from mtc_mujoco.core.validation import check_count

log = logging.getLogger(__name__)
STOP_WAIT_S = 5.0  # a stopped worker's time to end before it is killed


@dataclass(frozen=True, kw_only=True)
class Task:
    """One task: ``call(*args, *inputs)``, the inputs the results of the tasks ``needs`` names.

    call: a module-level function (it is pickled by name to the worker); its arguments and
        result must pickle.
    library: "casadi" or "opensim" where the task loads one of them (it then runs apart from
        the other).
    label: the task in words, for the progress display.
    cost_s: its rough duration [s] on one core; the longest path of costs goes first.
    here: run in this process (cheap work on other results, loading neither library).
    fresh: run in a worker that has run no other task (a library that keeps state from its
        first use in a process: `studies.optimal.moco_model.check_activation_dynamics`).
    """

    key: str
    call: Callable[..., Any]
    args: tuple[Any, ...] = ()
    needs: tuple[str, ...] = ()
    library: str | None = None
    label: str = ""
    cost_s: float = 1.0
    here: bool = False
    fresh: bool = False


def check_graph(tasks: Sequence[Task]) -> None:
    """Refuse a graph with a repeated key, an input no task gives, an unknown library or a
    cycle (ArgumentError, naming the task)."""
    keys = [t.key for t in tasks]
    seen: set[str] = set()
    for key in keys:
        if key in seen:
            raise ArgumentError(f"task {key!r} is given twice; each task needs its own key")
        seen.add(key)
    for task in tasks:
        missing = [k for k in task.needs if k not in seen]
        if missing:
            raise ArgumentError(f"task {task.key!r} needs {missing[0]!r}, which no task gives")
        if task.library is not None and task.library not in CONFLICTS:
            raise ArgumentError(f"task {task.key!r}: library must be one of "
                                f"{', '.join(CONFLICTS)}, got {task.library!r}")
    ranks(tasks)  # raises on a cycle


def ranks(tasks: Sequence[Task]) -> dict[str, float]:
    """Each task's cost plus the longest chain of costs after it [s] (its upward rank)."""
    by_key = {t.key: t for t in tasks}
    after: dict[str, list[str]] = {t.key: [] for t in tasks}
    for task in tasks:
        for need in task.needs:
            after[need].append(task.key)
    rank: dict[str, float] = {}
    state: dict[str, int] = {}

    def visit(key: str) -> float:  # depth first; the graphs are tens of tasks
        if state.get(key) == 1:
            raise ArgumentError(f"task {key!r} depends on itself through its inputs")
        if key not in rank:
            state[key] = 1
            rank[key] = by_key[key].cost_s + max((visit(k) for k in after[key]), default=0.0)
            state[key] = 2
        return rank[key]

    for task in tasks:
        visit(task.key)
    return rank


def critical_path(tasks: Sequence[Task]) -> tuple[list[str], float]:
    """The chain of tasks with the largest summed cost, and that sum [s]: no number of workers
    finishes the graph sooner."""
    if not tasks:
        return [], 0.0
    rank = ranks(tasks)
    after: dict[str, list[str]] = {t.key: [] for t in tasks}
    for task in tasks:
        for need in task.needs:
            after[need].append(task.key)
    key = max((t.key for t in tasks if not t.needs), key=lambda k: rank[k])
    path = [key]
    while after[key]:
        key = max(after[key], key=lambda k: rank[k])
        path.append(key)
    return path, rank[path[0]]


def check_jobs(jobs: int | None) -> int:
    """The number of workers: ``jobs``, or every core for None (ArgumentError unless a whole
    number of at least 1)."""
    if jobs is None:
        return os.cpu_count() or 1
    return check_count("jobs", jobs, 1)


def run_tasks(tasks: Sequence[Task], jobs: int | None = None, desc: str = "tasks",
              timings: dict[str, tuple[float, float]] | None = None) -> dict[str, Any]:
    """Every task's result by key, run on ``jobs`` workers (default every core), with one
    progress display of ``desc`` (`core.progress.bar` over the worker tasks: the running
    ones' labels).
    timings: filled with each task's (start, end) [s] from the graph's start."""
    tasks = list(tasks)
    check_graph(tasks)
    jobs = check_jobs(jobs)
    with progress.bar(sum(not t.here for t in tasks), desc, unit="task", rate=False) as display:
        return _Scheduler(tasks, jobs, display, timings).run()


def run_here(tasks: Sequence[Task]) -> dict[str, Any]:
    """Every task's result by key, run one after another in this process (the caller keeps
    casadi and opensim apart: `core.isolation`)."""
    tasks = list(tasks)
    check_graph(tasks)
    rank = ranks(tasks)
    results: dict[str, Any] = {}
    order = {t.key: i for i, t in enumerate(tasks)}
    waiting = sorted(tasks, key=lambda t: (-rank[t.key], order[t.key]))
    while waiting:
        task = next(t for t in waiting if all(n in results for n in t.needs))
        waiting.remove(task)
        results[task.key] = task.call(*task.args, *(results[k] for k in task.needs))
    return results


class _Worker:
    """A spawned worker process and its end of the pipe; `libraries` it has loaded."""

    def __init__(self, context: Any) -> None:
        self.connection, child = context.Pipe()
        level = logging.getLogger("mtc_mujoco").getEffectiveLevel()
        self.process = context.Process(target=_work, args=(child, os.getpid(), level),
                                       name="mtc-mujoco-worker")
        with without_opensim_paths():  # the worker starts with this environment
            self.process.start()
        child.close()
        self.libraries: frozenset[str] = frozenset()
        self.task: Task | None = None
        self.ran = 0

    def takes(self, task: Task) -> bool:
        """Whether this worker may run ``task``: it has not loaded the other library, and has
        run nothing if the task must be the first."""
        if task.fresh and self.ran:
            return False
        return task.library is None or CONFLICTS[task.library] not in self.libraries

    def stop(self, wait_s: float = 0.0) -> None:
        """End the process: its pipe closed (an idle worker then returns within ``wait_s``),
        then SIGTERM, then SIGKILL after `STOP_WAIT_S`."""
        self.connection.close()
        self.process.join(wait_s)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(STOP_WAIT_S)
            if self.process.is_alive():
                self.process.kill()
        self.process.join()


class _Scheduler:
    """Hands ready tasks to idle workers, highest rank first, until every task is done."""

    def __init__(self, tasks: list[Task], jobs: int, display: Any,
                 timings: dict[str, tuple[float, float]] | None) -> None:
        self.tasks = {t.key: t for t in tasks}
        self.order = {t.key: i for i, t in enumerate(tasks)}
        self.rank = ranks(tasks)
        self.jobs = min(jobs, sum(not t.here for t in tasks)) or 1
        self.display = display
        self.results: dict[str, Any] = {}
        self.waiting = set(self.tasks)
        self.workers: list[_Worker] = []
        self.context = multiprocessing.get_context("spawn")
        self.timings = {} if timings is None else timings
        self.started: dict[str, float] = {}
        self.clock = time.monotonic()
        self.signals: int | None = None  # `interrupts.signals_noticed`'s pipe, while running

    def run(self) -> dict[str, Any]:
        done = False
        # (a Ctrl-C or SIGTERM whose exception was lost while a worker started wakes
        # `_receive`'s wait through the pipe, which delivers it again: `interrupts.redeliver`)
        with signals_noticed() as self.signals:
            try:
                while len(self.results) < len(self.tasks):
                    self._run_here()
                    self._assign()
                    if len(self.results) < len(self.tasks):
                        self._receive()
                done = True
            finally:  # idle workers end on their own; any other (an error, Ctrl-C) is stopped
                self.signals = None
                for worker in self.workers:
                    worker.stop(STOP_WAIT_S if done else 0.0)
        return self.results

    def _ready(self) -> list[Task]:
        ready = [self.tasks[k] for k in self.waiting
                 if all(n in self.results for n in self.tasks[k].needs)]
        return sorted(ready, key=lambda t: (-self.rank[t.key], self.order[t.key]))

    def _inputs(self, task: Task) -> tuple[Any, ...]:
        return (*task.args, *(self.results[k] for k in task.needs))

    def _run_here(self) -> None:
        ready = [t for t in self._ready() if t.here]
        while ready:
            for task in ready:
                self.waiting.discard(task.key)
                start = time.monotonic() - self.clock
                self.results[task.key] = task.call(*self._inputs(task))
                self.timings[task.key] = (start, time.monotonic() - self.clock)
            ready = [t for t in self._ready() if t.here]

    def _assign(self) -> None:
        """Give each idle worker the best ready task it may run (`_choose`); where none may,
        start a new worker (up to ``jobs``) or replace an idle one that holds the other
        library."""
        ready = [t for t in self._ready() if not t.here]
        while ready:
            idle = [w for w in self.workers if w.task is None]
            choice = self._choose(ready, idle)
            if choice is None:
                if len(self.workers) < self.jobs:
                    self.workers.append(_Worker(self.context))
                    continue
                if not idle:
                    return
                worker = idle[0]
                worker.stop(STOP_WAIT_S)  # idle: it ends on its own
                fresh = _Worker(self.context)
                self.workers[self.workers.index(worker)] = fresh
                choice = ready[0], fresh
            task, worker = choice
            ready.remove(task)
            self._send(worker, task)

    def _choose(self, ready: list[Task], idle: list[_Worker]) -> tuple[Task, _Worker] | None:
        """The first (highest-rank) ready task an idle worker may run, and that worker; None
        when there is none within half the top task's rank (then a worker is made for it)."""
        top = ready[0]
        for task in ready:
            if self.rank[task.key] * 2 < self.rank[top.key]:
                return None
            worker = next((w for w in idle if w.takes(task)), None)
            if worker is not None:
                return task, worker
        return None

    def _send(self, worker: _Worker, task: Task) -> None:
        self.waiting.discard(task.key)
        worker.task = task
        labels = [w.task.label or w.task.key for w in self.workers if w.task is not None]
        self.display.set_stage(" | ".join(labels), line=task.label or task.key,
                               index=len(self.started) + 1)
        self.started[task.key] = time.monotonic() - self.clock
        worker.connection.send((task.key, task.call, self._inputs(task)))

    def _receive(self) -> None:
        busy = {w.connection: w for w in self.workers if w.task is not None}
        sentinels = {w.process.sentinel: w for w in busy.values()}
        signals = [] if self.signals is None else [self.signals]
        for ready in wait([*busy, *sentinels, *signals]):
            if self.signals is not None and ready == self.signals:
                redeliver(self.signals)  # raises if a signal's exception was lost
                continue
            worker = busy.get(ready) or sentinels[ready]
            if worker.task is None:
                continue  # its result came in through the pipe this round
            try:
                key, ok, value, libraries, cpu_s = worker.connection.recv()
            except (EOFError, OSError):
                worker.process.join(STOP_WAIT_S)
                raise RunFailure(f"the worker process running {worker.task.key!r} ended "
                                 f"without a result (exit status {worker.process.exitcode}: "
                                 "it crashed or was killed)") from None
            worker.task, worker.libraries = None, libraries
            worker.ran += 1
            if not ok:
                raise value
            self.results[key] = value
            self.timings[key] = (self.started[key], time.monotonic() - self.clock)
            log.debug("task %s: %.1f s, %.1f s of CPU", key,
                      self.timings[key][1] - self.timings[key][0], cpu_s)
            self.display.update(1)


def _work(connection: Connection, parent: int, level: int) -> None:
    """A worker's loop: run each task sent, send back (key, ok, result or error, the libraries
    loaded, the task's CPU time [s])."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    # A worker's results come back through the pipe; what its libraries print on stdout (the
    # solvers' banners) is not a result, and Python's own prints go to stderr.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)
    sys.stdout = sys.stderr
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    progress.set_quiet(True)  # one display: the parent's
    logger = logging.getLogger("mtc_mujoco")
    logger.setLevel(level)
    if not logger.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        logger.addHandler(handler)
    import warnings

    warnings.showwarning = _log_warning
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        key, call, inputs = message
        cpu = time.process_time()
        try:
            reply = (key, True, call(*inputs))
        except BaseException as error:  # sent back and raised by the parent
            reply = (key, False, _picklable(error))
        libraries = frozenset(name for name in CONFLICTS if name in sys.modules)
        connection.send((*reply, libraries, time.process_time() - cpu))


def _picklable(error: BaseException) -> BaseException:
    """``error`` with its traceback as a note, or a RunFailure of its text if it cannot be
    pickled."""
    text = "".join(traceback.format_exception(error))
    try:
        error.add_note(f"in the worker process:\n{text}")
        pickle.loads(pickle.dumps(error))
        return error
    except Exception:
        return RunFailure(f"{type(error).__name__}: {error}")


def _watch_parent(parent: int) -> None:
    """End this worker when its parent is gone (killed without stopping it)."""
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


def _log_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                 file: object = None, line: str | None = None) -> None:
    """A library's warning in a worker: one debug line, as the command line logs it."""
    logging.getLogger("mtc_mujoco").debug("%s (%s:%d): %s", category.__name__,
                                          os.path.basename(filename), lineno, message)
