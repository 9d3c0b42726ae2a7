"""The report as a registry of sections, and the main job's runs that every section reads.

A study adds its part of the report by defining ``SECTION = ReportSection(...)`` (or a tuple
``SECTIONS``) in its package's ``report`` module; the outputs layer finds them there, orders
them by `ReportSection.order`, runs their tasks in the main job's task graph (`core.tasks`)
and writes their figures and text. Nothing else lists them.

`MainRuns` holds the runs every report makes (the engines on the paper and free scenarios, the
ankle pivot, the counter-movement starts, the load finding); a section's own runs are its
`tasks`, whose task keyed by the section's name gives the section's data.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any

from mtc_mujoco.core.results import Result
from mtc_mujoco.core.tasks import Task

RUNS_KEY = "runs"  # the task whose result is the `MainRuns`


@dataclass(frozen=True, kw_only=True)
class MainRuns:
    """The runs of every report: each engine on the paper scenario (``analytic``...
    ``opensim``) with compare's deviation ``rows``; the ankle pivot; the free scenario against
    the free bond graph (``free_rows``); the counter-movement starts (``*_free_cm``); the body
    load that reaches the paper's peak in contact. OpenSim's runs are None where it is not
    installed, and ``opensim_skipped`` says why."""

    rows: list[Any]
    analytic: Result
    bondgraph: Result
    mujoco: Result
    opensim: Result | None
    analytic_ankle: Result
    bondgraph_ankle: Result
    free_rows: list[Any]
    mujoco_free: Result
    bondgraph_free: Result
    opensim_free: Result | None
    mujoco_free_cm: Result
    bondgraph_free_cm: Result
    opensim_free_cm: Result | None
    load_finding: dict[str, Any]
    opensim_skipped: str | None = None

    def run(self, key: str) -> Result | None:
        """The run named ``key`` ("mujoco_free", ...), None where there is none."""
        value = getattr(self, key, None) if key in _RUN_FIELDS else None
        return value if isinstance(value, Result) else None

    def runs(self) -> dict[str, Result]:
        """Every run made, by name."""
        return {key: run for key in _RUN_FIELDS if (run := self.run(key)) is not None}


_RUN_FIELDS = tuple(f.name for f in fields(MainRuns)
                    if f.name not in ("rows", "free_rows", "load_finding", "opensim_skipped"))


@dataclass(frozen=True, kw_only=True)
class FigureSpec:
    """One figure of a section: ``draw(data, figure)`` onto a matplotlib Figure of ``size_in``
    inches, written as ``name``.png and .svg; ``data`` the key of what it draws (`RUNS_KEY`
    or its section's name)."""

    name: str
    draw: Callable[[Any, Any], None]
    size_in: tuple[float, float]
    data: str = RUNS_KEY


@dataclass(frozen=True, kw_only=True)
class ReportSection:
    """One section of report.md.

    name: its key (its data's task key, where it has tasks).
    heading: the "## " heading.
    order: its place in the report (smaller first).
    text: ``text(runs, data)``, the markdown below the heading, from the `MainRuns` and the
        section's data (None for a section without tasks).
    tasks: ``tasks()``, its runs as tasks of the main job; the one keyed ``name`` gives its
        data. None: the section reads the `MainRuns` only.
    figures: the figures it writes (its text shows them, or the Figures section lists them).
    main_job_only: its tasks run in `reproduce` only (minutes on every core); elsewhere its
        data is ``skipped()``.
    skipped: the data when its tasks are not run (for ``main_job_only``).
    """

    name: str
    heading: str
    order: int
    text: Callable[[MainRuns, Any], str]
    tasks: Callable[[], Sequence[Task]] | None = None
    figures: tuple[FigureSpec, ...] = ()
    main_job_only: bool = False
    skipped: Callable[[], Any] | None = None

    def files(self, formats: Sequence[str] = ("png", "svg")) -> list[str]:
        """The files the section writes: each figure in each format."""
        return [f"{figure.name}.{ext}" for figure in self.figures for ext in formats]

    def collect(self, jobs: int | None = None) -> Any:
        """The section's data, its tasks run on their own (``jobs`` workers)."""
        from mtc_mujoco.core.tasks import run_tasks

        if self.tasks is None:
            return None
        return run_tasks(self.tasks(), jobs, desc=self.name)[self.name]
