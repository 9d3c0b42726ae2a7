"""Cost per accuracy: MuJoCo timesteps x integrators against the bond graph.

Every combination runs the paper scenario with the model's `opt.integrator` set through MjSpec
(`spec.option.integrator`); its tendon outputs are held against one fine bond-graph run
(0.1 ms sampling, interpolated onto the MuJoCo grid, as `timestep_study` does) with the
tolerances of `compare.MUJOCO_TOLERANCES` and the loop-closure limit. The plan's stability
bound (1.8 / omega_max) is bypassed here, so that steps above it show what happens: a run that
blows up is reported as "diverged".
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core import progress
from mtc_mujoco.core.errors import ArgumentError, RunFailure, SimulationDiverged
from mtc_mujoco.core.files import check_output_dir
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import check_count
from mtc_mujoco.engines.mujoco.batch import run_on_models
from mtc_mujoco.engines.mujoco.measure import MAX_CONSTRAINT_VIOLATION_M
from mtc_mujoco.engines.mujoco.model import spec_for
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.mujoco.steps import stability_limit_s
from mtc_mujoco.studies.compare.engines import MUJOCO_TOLERANCES, relative_tolerance
from mtc_mujoco.studies.steps.options import INTEGRATOR_NAMES, IntegratorStudyOptions
from mtc_mujoco.studies.steps.timestep import (
    STUDIED,
    check_study_steps,
    deviations,
    reference_run,
    within_tolerances,
)

INTEGRATORS = {
    name: getattr(mujoco.mjtIntegrator, f"mjINT_{name.upper()}") for name in INTEGRATOR_NAMES
}


def check_study_counts(integrators: Iterable[str], repeats: int) -> None:
    """The integrators (known names) and the timed repeats (1 to MAX_COUNT) of the study."""
    if not list(integrators):
        raise ArgumentError("<integrators> is empty; give e.g. <integrators> euler,rk4")
    for name in integrators:
        if name not in INTEGRATORS:
            raise ArgumentError(
                f"<integrators>: unknown integrator {name!r}; choose from {', '.join(INTEGRATORS)}"
            )
    check_count("repeats", repeats)


DEFAULT_INTEGRATOR, DEFAULT_TIMESTEP_S = "implicitfast", 8e-4
# The study's bead: 0.05 kg, the free scenario's (and the paper scenario's before the bead study,
# `mtc_mujoco.studies.steps.bead`, let the paper scenario carry 0.5 kg at 2.5 ms).
STUDIED_BEAD_KG = 0.05


@dataclass(frozen=True, kw_only=True)
class IntegratorRow:
    """One (step [s], integrator) point: its cost (steps; the best wall time [s] of one run,
    rollout and measurements, the model compiled) and its deviations from the bond graph
    (column -> max |dev| / peak of the reference), the pivot violation [mm], or its error."""

    timestep_s: float
    integrator: str
    steps: int = 0
    wall_s: float = math.nan
    deviations: dict[str, float] = field(default_factory=dict)
    violation_mm: float = math.nan
    error: str = ""

    @property
    def passed(self) -> bool:
        """No error, and every deviation and the pivot violation within tolerance."""
        return not self.error and within_tolerances(self.deviations, self.violation_mm)


def compiled_model(params: Parameters, timestep_s: float, integrator: str) -> mujoco.MjModel:
    """The paper-scenario model with the given step and integrator (no stability check)."""
    if integrator not in INTEGRATORS:
        raise ArgumentError(
            f"unknown integrator {integrator!r}; choose from {', '.join(INTEGRATORS)}"
        )
    spec = spec_for(params, "paper", timestep_s=timestep_s)
    spec.option.integrator = INTEGRATORS[integrator]
    return spec.compile()


def study_plan(params: Parameters, timestep_s: float,
               duration_s: float | None = None) -> RunPlan:
    """The paper run at this step [s], made directly: the study runs steps above the stability
    bound on purpose (the plan records the bound; `make_plan` would refuse such a step)."""
    return RunPlan("paper", "mujoco", params, duration_s or params.half_period_s, timestep_s,
                   stability_limit_s=stability_limit_s(params, "paper"), timestep_given=True)


def _run(plan: RunPlan, integrator: str) -> Any:
    """The plan on a fresh model with this integrator: the engine's own roll-out and
    measurement (`batch.run_on_models`)."""
    model = compiled_model(plan.params, plan.timestep_s, integrator)
    return run_on_models([plan], [model])[0]


def run_variant(params: Parameters, timestep_s: float, integrator: str,
                duration_s: float | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """One paper run with this step and integrator: (time series, summary); may raise
    SimulationDiverged."""
    with np.errstate(all="ignore"):
        row = _run(study_plan(params, timestep_s, duration_s), integrator)
    if row.error is not None:
        raise SimulationDiverged(row.error)
    ts = row.timeseries
    for name in STUDIED:
        if not np.all(np.isfinite(ts[name])):
            raise SimulationDiverged(f"non-finite {name}")
    return ts, row.summary


def run_integrator_study(options: IntegratorStudyOptions | None = None, /, *,
                         params: Parameters | None = None, **fields: Any) -> list[IntegratorRow]:
    """Run every step [s] of ``options`` (an `IntegratorStudyOptions`, or its fields as
    keywords) with every MuJoCo integrator of it on the paper model (``params``, default the
    0.05 kg bead); best wall time of ``repeats`` runs each."""
    chosen = IntegratorStudyOptions.make(options, **fields)
    params = params or Parameters(paper_junction_mass_kg=STUDIED_BEAD_KG)
    timesteps = [float(t) for t in chosen.timesteps]
    check_study_steps(timesteps, params.half_period_s)
    check_study_counts(chosen.integrators, chosen.repeats)
    reference = reference_run(max(timesteps), params=params)
    cases = [(dt, name) for dt in sorted(timesteps, reverse=True) for name in chosen.integrators]
    with progress.bar(len(cases), "integrator study", unit="variant") as bar:
        rows: list[IntegratorRow] = []
        for dt, name in bar.iterate(cases):
            bar.set_stage(f"{name}, {dt:g} s")
            rows.append(_row(params, dt, name, chosen.repeats, reference))
    return rows


def _row(params: Parameters, dt: float, name: str, repeats: int,
         reference: dict[str, np.ndarray]) -> IntegratorRow:
    """One (step, integrator) point: its measured run, then its best of ``repeats`` timings."""
    try:
        ts, extras = run_variant(params, dt, name)
    except (SimulationDiverged, FloatingPointError) as error:
        return IntegratorRow(timestep_s=dt, integrator=name, error=str(error))
    wall = float("inf")
    plan = study_plan(params, dt)
    for _ in range(repeats):  # the model is compiled again each time, but not timed
        model = compiled_model(params, dt, name)
        start = time.perf_counter()
        run_on_models([plan], [model])
        wall = min(wall, time.perf_counter() - start)
    return IntegratorRow(timestep_s=dt, integrator=name, steps=len(ts["time_s"]), wall_s=wall,
                         deviations=deviations(ts, reference),
                         violation_mm=extras["constraint_violation_max_mm"])


def format_table(rows: Sequence[IntegratorRow]) -> str:
    """The integrator-study rows as a printable table."""
    cols = " ".join(f"{c.split('_')[1]:>11}" for c in STUDIED)
    lines = [
        f"{'dt [ms]':>7} {'integrator':12} {'steps':>6} {'wall [ms]':>9} {cols} "
        f"{'gap [mm]':>9}  result"
    ]
    for r in rows:
        head = f"{r.timestep_s * 1e3:7.3g} {r.integrator:12}"
        if r.error:
            lines.append(f"{head} {'-':>6} {'-':>9}  diverged: {r.error}")
            continue
        cells = " ".join(f"{r.deviations[c]:11.2e}" for c in STUDIED)
        lines.append(
            f"{head} {r.steps:6d} {r.wall_s * 1e3:9.2f} {cells} {r.violation_mm:9.4f}  "
            f"{'ok' if r.passed else 'FAIL'}"
        )
    tol = ", ".join(f"{c.split('_')[1]} {MUJOCO_TOLERANCES[c][0]:g}" for c in STUDIED)
    lines.append(
        f"deviation: largest |MuJoCo - bond graph| over the run / peak; tolerances {tol}; "
        f"loop gap {MAX_CONSTRAINT_VIOLATION_M * 1e3:g} mm"
    )
    passing = [r for r in rows if r.passed]
    if passing:
        cheapest = min(passing, key=lambda r: r.wall_s)
        lines.append(
            f"cheapest passing: {cheapest.integrator} at {cheapest.timestep_s * 1e3:g} ms "
            f"({cheapest.wall_s * 1e3:.2f} ms a run)"
        )
    else:
        lines.append("no combination passed")
    return "\n".join(lines)


PLOT_NAME = "integrator_study.png"


def check_plot_folder(out: str | os.PathLike) -> Path:
    """The plot's folder, checked; nothing is created (the plot is regenerated by design)."""
    return check_output_dir(out, [PLOT_NAME], force=True)  # the plot is regenerated by design


def write_plot(rows: Sequence[IntegratorRow], out: str | os.PathLike) -> Path:
    """Deviation against wall time per run, one line per integrator, for force and speed."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    out = check_plot_folder(out)
    fig = Figure(figsize=(10.0, 4.2), dpi=120)
    FigureCanvasAgg(fig)
    for k, column in enumerate(("tendon_force_N", "tendon_velocity_m_per_s")):
        ax = fig.add_subplot(1, 2, k + 1)
        for name in INTEGRATORS:
            done = sorted(
                (r for r in rows if r.integrator == name and not r.error), key=lambda r: r.wall_s
            )
            if not done:
                continue
            x = [r.wall_s * 1e3 for r in done]
            y = [max(r.deviations[column], 1e-16) for r in done]
            ax.loglog(x, y, marker="o", label=name)
            for r, xi, yi in zip(done, x, y, strict=True):
                ax.annotate(
                    f"{r.timestep_s * 1e3:g}",
                    (xi, yi),
                    fontsize=7,
                    textcoords="offset points",
                    xytext=(3, 3),
                )
        ax.axhline(relative_tolerance(MUJOCO_TOLERANCES, column), color="k", ls="--", lw=0.8,
                   label="tolerance")
        ax.set_xlabel("wall time per run [ms]")
        ax.set_ylabel(f"max |dev| / peak, {column}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("MuJoCo vs bond graph, paper scenario (labels: dt in ms)", fontsize=10)
    fig.tight_layout()
    path = out / PLOT_NAME
    try:
        with OutputSet(out, [PLOT_NAME], force=True) as staging:
            fig.savefig(staging / PLOT_NAME, format="png")
    except OSError as error:
        raise RunFailure(
            f"<out> {out} cannot be written ({error.strerror or error}); choose a writable folder"
        ) from None
    return path
