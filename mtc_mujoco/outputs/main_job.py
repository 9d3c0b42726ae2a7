"""The main job as one task graph on every core: the runs every report makes (`MainRuns`), each
registered section's tasks (`outputs.sections`), the figures and the clip.

`graph` builds the tasks, `run` runs them (`core.tasks.run_tasks`: spawned workers, casadi and
opensim kept apart, the longest remaining path first) and returns a `MainJob`: the runs and
each section's data. A figure or the clip is a task that writes its files into the folder it
is given (an output set's staging folder).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mtc_mujoco.core.report_section import RUNS_KEY, FigureSpec, MainRuns, ReportSection
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.tasks import Task, run_tasks
from mtc_mujoco.outputs.figures import DEFAULT_DPI, DEFAULT_FORMATS
from mtc_mujoco.outputs.sections import figure_names, sections

if TYPE_CHECKING:  # the studies' runs are imported in the tasks that make them
    from mtc_mujoco.studies.compare.engines import Comparison

# Rough durations [s] on one core of the development machine, for the order of the tasks
# (the longest remaining path first); a wrong one changes the order, never a result.
RUN_TASKS = (
    ("compare.paper", "compare, paper scenario: closed form, bond graph, MuJoCo, OpenSim", 6.0),
    ("ankle.bondgraph", "bond graph, ankle pivot", 2.0),
    ("ankle.analytic", "closed form, ankle pivot", 0.5),
    ("compare.free", "compare, free scenario: MuJoCo, OpenSim, bond graph", 8.0),
    ("cm.mujoco", "MuJoCo, free scenario, counter-movement start", 1.0),
    ("cm.bondgraph", "bond graph, free scenario, counter-movement start", 4.0),
    ("cm.opensim", "OpenSim, free scenario, counter-movement start", 4.0),
    ("load", "the body load that reaches 2600 N in contact (MuJoCo, bisection)", 8.0),
)
FIGURE_COST_S = 4.0
CLIP_COST_S = 20.0


@dataclass(frozen=True, kw_only=True)
class MainJob:
    """What the main job collected: the `MainRuns` and each section's data by its name."""

    runs: MainRuns
    data: dict[str, Any]


def run_tasks_of_runs() -> list[Task]:
    """The tasks of the `MainRuns` and the one (`RUNS_KEY`) that assembles them."""
    calls: dict[str, tuple[Callable[..., Any], tuple[Any, ...]]] = {
             "compare.paper": (_compare, ("paper",)),
             "ankle.bondgraph": (_simulate, ("paper", "bondgraph", "ankle", False)),
             "ankle.analytic": (_simulate, ("paper", "analytic", "ankle", False)),
             "compare.free": (_compare, ("free",)),
             "cm.mujoco": (_simulate, ("free", "mujoco", "toe", True)),
             "cm.bondgraph": (_simulate, ("free", "bondgraph", "toe", True)),
             "cm.opensim": (_opensim_counter_movement, ()),
             "load": (_load_finding, ())}
    opensim = {"compare.paper", "compare.free", "cm.opensim"}
    tasks = [Task(key=key, call=calls[key][0], args=calls[key][1], label=label, cost_s=cost,
                  library="opensim" if key in opensim else None)
             for key, label, cost in RUN_TASKS]
    return [*tasks, Task(key=RUNS_KEY, call=_main_runs, needs=tuple(k for k, _, _ in RUN_TASKS),
                         here=True)]


def graph(sections: tuple[ReportSection, ...], *, studies: bool, folder: Path | None = None,
          dpi: float = 110.0, formats: tuple[str, ...] = ("png", "svg"),
          clip: dict[str, Any] | None = None) -> list[Task]:
    """The main job's tasks: the runs, each section's tasks (a `main_job_only` section's
    only with ``studies``, else its skipped data), and with a ``folder`` each section's figures
    in ``formats`` at ``dpi`` and, with ``clip`` options (their "out" the clip's file name),
    the clip."""
    tasks = run_tasks_of_runs()
    for section in sections:
        if section.tasks is None:
            continue
        if section.main_job_only and not studies:
            tasks.append(Task(key=section.name, call=_skipped, args=(section,), here=True))
        else:
            tasks += section.tasks()
    if folder is not None:
        for section in sections:
            tasks += [Task(key=f"figure.{figure.name}", call=draw_figure,
                           args=(figure, folder, dpi, formats), needs=(figure.data,),
                           label=f"figure {figure.name}", cost_s=FIGURE_COST_S)
                      for figure in section.figures]
        if clip is not None:
            source = "compare.free" if clip["scenario"] == "free" else "compare.paper"
            tasks.append(Task(key="clip", call=_clip, args=(clip, folder), needs=(source,),
                              label=f"clip of the {clip['scenario']} scenario",
                              cost_s=CLIP_COST_S))
    return tasks


def run(sections: tuple[ReportSection, ...], jobs: int | None = None, *, studies: bool = False,
        folder: Path | None = None, dpi: float = 110.0,
        formats: tuple[str, ...] = ("png", "svg"), clip: dict[str, Any] | None = None,
        desc: str = "main job") -> MainJob:
    """`graph`'s tasks on ``jobs`` workers (default every core): the `MainJob`."""
    tasks = graph(sections, studies=studies, folder=folder, dpi=dpi, formats=formats, clip=clip)
    results = run_tasks(tasks, jobs, desc=desc)
    data = {s.name: results[s.name] for s in sections if s.tasks is not None}
    return MainJob(runs=results[RUNS_KEY], data=data)


def figure_files(formats: Sequence[str] = DEFAULT_FORMATS) -> list[str]:
    """Every file `make_figures` writes into its folder in these formats (checked before any
    work by the commands): every registered section's figures (`outputs.sections`)."""
    return [f"{name}.{ext}" for name in figure_names() for ext in formats]


def write_figures(out: str | os.PathLike[str] = "renders", dpi: float = DEFAULT_DPI,
                  formats: Iterable[str] = DEFAULT_FORMATS, force: bool = False,
                  jobs: int | None = None) -> list[Path]:
    """Run what the figures need and write them into `out`, as one output set.

    dpi: the PNGs' resolution [dots per inch] (the report's default 110; 300 for print).
    formats: any of "png", "svg", "pdf" (default png and svg).
    force: replace figures `out` already holds (without it they are refused before any run).
    jobs: worker processes (default every core; `outputs.main_job`).
    Returns the paths written, every figure in every format.
    """
    from mtc_mujoco.core.transactions import OutputSet
    from mtc_mujoco.outputs.figures import check_figure_options

    dpi, formats = check_figure_options(dpi, formats)
    names = figure_files(formats)
    outputs = OutputSet(Path(out), names, force, owner="figures")
    with outputs as staging:
        run(sections(), jobs, folder=staging, dpi=dpi, formats=formats, desc="figures")
    return [Path(out) / name for name in names]


def make_figures(out_dir: str | os.PathLike[str], job: MainJob, dpi: float = DEFAULT_DPI,
                 formats: Iterable[str] = DEFAULT_FORMATS) -> list[Path]:
    """Write every section's figures from a collected `outputs.main_job.MainJob` into
    out_dir in `formats` (png, svg, pdf), PNGs at `dpi`, in this process; the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = {RUNS_KEY: job.runs, **job.data}
    paths = []
    for section in sections():
        for figure in section.figures:
            names = draw_figure(figure, out, dpi, tuple(formats), data[figure.data])
            paths += [out / name for name in names]
    return paths


def draw_figure(figure: FigureSpec, folder: Path, dpi: float, formats: tuple[str, ...],
                data: Any) -> list[str]:
    """Draw ``figure`` from ``data`` and write it into ``folder`` in each format; the names."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from mtc_mujoco.outputs.figures import save

    fig = Figure(figsize=figure.size_in, layout="constrained")
    FigureCanvasAgg(fig)
    figure.draw(data, fig)
    names = [f"{figure.name}.{ext}" for ext in formats]
    for name in names:
        save(fig, Path(folder) / name, dpi)
    return names


def _skipped(section: ReportSection) -> Any:
    return section.skipped() if section.skipped is not None else None


def _compare(scenario: str) -> Comparison:
    from mtc_mujoco.studies.compare.engines import compare

    return compare(scenario)


def _simulate(scenario: str, engine: str, pivot: str, counter_movement: bool) -> Result:
    from mtc_mujoco.engines.simulate import simulate

    return simulate(scenario, engine, pivot=pivot, counter_movement=counter_movement)


def _opensim_counter_movement() -> Result | None:
    """OpenSim's counter-movement start, None where OpenSim is not installed."""
    from mtc_mujoco.core.run_options import opensim_available

    return _simulate("free", "opensim", "toe", True) if opensim_available() else None


def _load_finding() -> dict[str, Any]:
    """The load finding (a `LoadFinding`) as the plain dict `MainRuns` holds (core cannot name
    the study's type)."""
    from mtc_mujoco.studies.free_jump.load_finding import load_for_paper_peak

    return dict(load_for_paper_peak("mujoco"))


def _main_runs(paper: Comparison, bondgraph_ankle: Result, analytic_ankle: Result,
               free: Comparison, mujoco_cm: Result, bondgraph_cm: Result,
               opensim_cm: Result | None, load: dict[str, Any]) -> MainRuns:
    """The `MainRuns` from the run tasks' results (`RUN_TASKS`' order)."""
    engines, free_runs = paper.results, free.results
    return MainRuns(
        rows=paper.rows, analytic=engines["analytic"], bondgraph=engines["bondgraph"],
        mujoco=engines["mujoco"], opensim=engines.get("opensim"),
        analytic_ankle=analytic_ankle, bondgraph_ankle=bondgraph_ankle, free_rows=free.rows,
        mujoco_free=free_runs["mujoco"], bondgraph_free=free_runs["bondgraph"],
        opensim_free=free_runs.get("opensim"), mujoco_free_cm=mujoco_cm,
        bondgraph_free_cm=bondgraph_cm,
        opensim_free_cm=opensim_cm if "opensim" in engines else None,
        load_finding=load, opensim_skipped=paper.skipped)


def _clip(clip: dict[str, Any], folder: Path, comparison: Comparison) -> str:
    """The clip of the comparison's MuJoCo run into ``folder`` (its name is clip["out"])."""
    from mtc_mujoco.outputs import rendering

    options = {k: v for k, v in clip.items() if k != "out"}
    rendering.render_clip(result=comparison.results["mujoco"], out=Path(folder) / clip["out"],
                          progress=False, **options)
    return str(clip["out"])
