"""The task graph (core.tasks): real spawned workers, results by key whatever their number,
casadi and opensim kept apart, a task's error raised as it was, bad graphs refused."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.tasks import Task, check_graph, critical_path, ranks, run_here, run_tasks


def _square(x: int) -> int:
    return x * x


def _total(*values: int) -> int:
    return sum(values)


def _pid(*_: object) -> int:
    return os.getpid()


def _fails(x: int) -> int:
    raise ArgumentError(f"<x> {x} is not allowed; give another")


def _loads(name: str, *_: object) -> tuple[str, ...]:
    """Import ``name`` and report which of the two libraries this process holds."""
    importlib.import_module(name)
    return tuple(lib for lib in ("casadi", "opensim") if lib in sys.modules)


def _graph() -> list[Task]:
    squares = [Task(key=f"s{i}", call=_square, args=(i,), cost_s=float(i)) for i in range(5)]
    return [*squares,
            Task(key="sum", call=_total, needs=tuple(t.key for t in squares)),
            Task(key="here", call=_total, args=(100,), needs=("sum", "s4"), here=True)]


def test_results_by_key_are_the_same_for_one_and_two_workers_and_in_process():
    expected = {"s0": 0, "s1": 1, "s2": 4, "s3": 9, "s4": 16, "sum": 30, "here": 146}
    assert run_tasks(_graph(), 1) == expected
    assert run_tasks(_graph(), 2) == expected
    assert run_here(_graph()) == expected


def test_workers_are_processes_apart_from_this_one_and_here_tasks_are_not():
    tasks = [Task(key=f"p{i}", call=_pid) for i in range(3)]
    tasks.append(Task(key="mine", call=_pid, here=True))
    results = run_tasks(tasks, 2)
    assert results["mine"] == os.getpid()
    workers = {results[f"p{i}"] for i in range(3)}
    assert os.getpid() not in workers and 1 <= len(workers) <= 2


def test_a_fresh_task_gets_a_worker_that_ran_nothing_before():
    tasks = [Task(key="a", call=_pid), Task(key="b", call=_pid, needs=("a",)),
             Task(key="c", call=_pid, needs=("b",), fresh=True)]
    results = run_tasks(tasks, 1)
    assert results["a"] == results["b"] != results["c"]  # one worker kept, then a new one


def test_a_task_error_is_raised_as_it_was():
    tasks = [Task(key="ok", call=_square, args=(2,)), Task(key="bad", call=_fails, args=(3,))]
    with pytest.raises(ArgumentError, match="x 3 is not allowed") as raised:
        run_tasks(tasks, 2)
    assert raised.value.template.startswith("<x> 3")  # the template, to be rendered by the CLI


@pytest.mark.skipif(importlib.util.find_spec("casadi") is None
                    or importlib.util.find_spec("opensim") is None,
                    reason="needs both casadi and opensim")
def test_one_worker_runs_casadi_and_opensim_tasks_in_turn():
    # one worker: the opensim task must get a fresh process after the casadi one (they cannot
    # share one), and the last casadi task another
    tasks = [Task(key="c", call=_loads, args=("casadi",), library="casadi"),
             Task(key="o", call=_loads, args=("opensim",), library="opensim", needs=("c",)),
             Task(key="c2", call=_loads, args=("casadi",), library="casadi", needs=("o",))]
    assert run_tasks(tasks, 1) == {"c": ("casadi",), "o": ("opensim",), "c2": ("casadi",)}


def test_bad_graphs_are_refused_naming_the_task():
    one = Task(key="a", call=_square, args=(1,))
    with pytest.raises(ArgumentError, match="task 'a' is given twice"):
        check_graph([one, one])
    with pytest.raises(ArgumentError, match="task 'b' needs 'x', which no task gives"):
        check_graph([one, Task(key="b", call=_total, needs=("x",))])
    with pytest.raises(ArgumentError, match="depends on itself"):
        check_graph([Task(key="a", call=_total, needs=("b",)),
                     Task(key="b", call=_total, needs=("a",))])
    with pytest.raises(ArgumentError, match="library must be one of casadi, opensim"):
        check_graph([Task(key="a", call=_square, library="numpy")])
    with pytest.raises(ArgumentError, match="jobs 0 must be at least 1"):
        run_tasks([one], 0)


def test_the_critical_path_is_the_chain_of_largest_summed_cost():
    # s4 (cost 4) -> sum (1) -> here (1): 6 s; every other start is cheaper
    path, cost = critical_path(_graph())
    assert path == ["s4", "sum", "here"] and cost == 6.0
    assert ranks(_graph())["s0"] == 2.0  # its own 0 s and the 2 s after it


def test_a_worker_that_dies_is_a_run_failure():
    tasks = [Task(key="exit", call=os._exit, args=(3,))]
    with pytest.raises(RunFailure, match="'exit' ended without a result .exit status 3."):
        run_tasks(tasks, 1)


LOST_INTERRUPT = """
import signal, sys, time
from mtc_mujoco.core.tasks import Task, run_tasks

def lose_an_interrupt():
    # what the interpreter does to a Ctrl-C landing in a fork's at-fork callback (logging's
    # lock, at every worker start): the signal arrives, its handler's exception goes nowhere
    signal.signal(signal.SIGINT, lambda signum, frame: None)
    signal.raise_signal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)

if __name__ == "__main__":
    tasks = [Task(key="lost", call=lose_an_interrupt, here=True),
             Task(key="sleep", call=time.sleep, args=(20.0,))]
    start = time.monotonic()
    try:
        run_tasks(tasks, 1)
        print("finished")
    except KeyboardInterrupt:
        print(f"interrupted after {time.monotonic() - start:.1f} s")
"""


def test_a_ctrl_c_whose_exception_was_lost_still_stops_the_graph(tmp_path):
    # A process of its own: the signal and the wake-up descriptor are process-wide. Without
    # the redelivery the graph sleeps its 20 s and finishes.
    script = tmp_path / "lost.py"
    script.write_text(LOST_INTERRUPT)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=120, check=True)
    words = out.stdout.split()
    assert words[0] == "interrupted", out.stdout + out.stderr
    assert float(words[2]) < 10.0  # it stopped before the worker's task ended
