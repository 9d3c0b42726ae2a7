"""The main job's task graph: the same bytes whatever the number of workers.

Quick: a part of the graph (the ankle-pivot runs and Fig. 8 drawn from them) on one and two
workers and in this process. Slow: the whole `reproduce` at --jobs 1 and --jobs 2, every file
compared."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from mtc_mujoco.core.report_section import RUNS_KEY
from mtc_mujoco.core.tasks import Task, run_here, run_tasks
from mtc_mujoco.outputs import figures, main_job
from mtc_mujoco.outputs.sections import sections


def _ankle(bondgraph_ankle, analytic_ankle) -> SimpleNamespace:
    """What Fig. 8 reads of the `MainRuns`."""
    return SimpleNamespace(bondgraph_ankle=bondgraph_ankle, analytic_ankle=analytic_ankle)


def _part(folder: Path) -> list[Task]:
    runs = {t.key: t for t in main_job.run_tasks_of_runs()}
    fig8 = next(f for f in figures.SECTION.figures if f.name == "fig8_ankle_pivot")
    return [runs["ankle.bondgraph"], runs["ankle.analytic"],
            Task(key=RUNS_KEY, call=_ankle, needs=("ankle.bondgraph", "ankle.analytic"),
                 here=True),
            Task(key="figure", call=main_job.draw_figure,
                 args=(fig8, folder, figures.DEFAULT_DPI, ("png", "svg")), needs=(RUNS_KEY,))]


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow  # the graph twice, on one and on two workers
def test_a_part_of_the_graph_writes_the_same_bytes_on_one_and_two_workers(tmp_path):
    written = {}
    for name, run in (("one", lambda t: run_tasks(t, 1)), ("two", lambda t: run_tasks(t, 2)),
                      ("here", run_here)):
        folder = tmp_path / name
        folder.mkdir()
        results = run(_part(folder))
        assert results["figure"] == ["fig8_ankle_pivot.png", "fig8_ankle_pivot.svg"]
        written[name] = _files(folder)
    assert set(written["one"]) == {"fig8_ankle_pivot.png", "fig8_ankle_pivot.svg"}
    assert written["one"] == written["two"] == written["here"]


def test_the_graph_has_every_sections_tasks_figures_and_the_clip():
    clip = dict(scenario="free", camera="side", fps=20.0, size="480x270", slowmo=8.0,
                out="clip_free.gif")
    tasks = main_job.graph(sections(), studies=True, folder=Path("unused"), clip=clip)
    keys = {t.key for t in tasks}
    assert {RUNS_KEY, "hill", "optimal", "clip"} <= keys
    assert {f"figure.{f.name}" for s in sections() for f in s.figures} <= keys
    # the optimal study's optimisations are tasks of their own, each with its global search:
    # the three problems and the tendon sweep's (each problem on seven tendons)
    jobs = [t for t in tasks if t.key.startswith("optimal.job")]
    assert len(jobs) == 3 + 3 * 7 and all(t.library == "casadi" for t in jobs)
    moco = next(t for t in tasks if t.key == "optimal.moco")
    assert moco.library == "opensim" and moco.fresh
    # without the main job's studies, the optimal section's data is its notice
    report = {t.key: t for t in main_job.graph(sections(), studies=False)}
    assert report["optimal"].here and not any(k.startswith("optimal.") for k in report)


@pytest.mark.slow  # the whole main job twice (minutes on two cores)
def test_reproduce_writes_the_same_files_on_one_and_two_workers(tmp_path):
    from mtc_mujoco.cli import main

    trees = {}
    for jobs in (1, 2):
        out = tmp_path / f"jobs{jobs}"
        assert main(["--quiet", "reproduce", "--out", str(out), "--jobs", str(jobs)]) == 0
        trees[jobs] = _files(out)
    assert len(trees[1]) > 30
    different = sorted(name for name in trees[1] if trees[1][name] != trees[2].get(name))
    assert different == [] and set(trees[1]) == set(trees[2])


def _workers(pid: int) -> set[int]:
    """The process's worker processes (Linux /proc: its spawned children, not multiprocessing's
    resource tracker, which ends once its parent has)."""
    found = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            if b"spawn_main" in Path(f"/proc/{child}/cmdline").read_bytes():
                found.add(int(child))
    return found


@pytest.mark.slow  # a process interrupted part-way through the main job (about 30 s)
@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130),
                                            (signal.SIGTERM, 128 + signal.SIGTERM)])
def test_an_interrupted_main_job_stops_its_workers_and_writes_nothing(tmp_path, signum, status):
    # Ctrl-C reaches the whole process group (the terminal's way); SIGTERM the command alone
    out = tmp_path / "job"
    out.mkdir()
    (out / "earlier.txt").write_text("kept")
    # SIGINT as a terminal gives it, even where the suite runs in the background (there the
    # shell starts it ignored, and a command started with Ctrl-C ignored keeps ignoring it)
    proc = subprocess.Popen([sys.executable, "-m", "mtc_mujoco", "reproduce", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    for line in proc.stderr:  # off a terminal: one line per task started
        if line.startswith("[reproduce 2/"):
            break
    workers = _workers(proc.pid)
    assert workers  # the graph runs on worker processes
    if signum == signal.SIGINT:
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == status
    assert "Traceback" not in rest and rest.strip().splitlines()[-1].startswith(
        "mtc-mujoco: interrupted" if signum == signal.SIGINT else "mtc-mujoco: terminated")
    assert sorted(p.name for p in out.iterdir()) == ["earlier.txt"]  # the folder as it was
    assert not [pid for pid in workers if Path(f"/proc/{pid}").exists()]  # no worker left
