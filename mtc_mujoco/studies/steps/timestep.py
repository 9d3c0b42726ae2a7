"""Which MuJoCo step to use: the largest that keeps the MuJoCo-vs-bond-graph tolerances.

Every candidate step runs the paper scenario; its outputs are held against one fine bond-graph run
(interpolated onto the MuJoCo grid; at 0.1 ms sampling the interpolation error is < 1e-7 of each
peak) with the tolerances of `mtc_mujoco.studies.compare.engines`, plus the loop-closure limit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtc_mujoco.core import progress
from mtc_mujoco.core.errors import ArgumentError, SimulationDiverged
from mtc_mujoco.core.invariants import MAX_LOOP_GAP_M
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.run_options import MAX_SAMPLES, exact_text
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.compare.engines import MUJOCO_TOLERANCES, relative_tolerance
from mtc_mujoco.studies.steps.options import (  # noqa: F401  (parse_timesteps: this API)
    TimestepStudyOptions,
    parse_timesteps,
)

STUDIED = ("tendon_force_N", "tendon_elongation_m", "tendon_velocity_m_per_s", "tendon_power_W")
Series = Mapping[str, np.ndarray]  # a run's time series, by column


@dataclass(frozen=True, kw_only=True)
class StudyRow:
    """One MuJoCo step [s]: its deviations from the bond graph (column -> max |dev| / peak),
    the pivot violation [mm], the steps it took, or the error that refused or ended it."""

    timestep_s: float
    deviations: dict[str, float] = field(default_factory=dict)
    violation_mm: float = math.nan
    wall_steps: int = 0
    error: str = ""

    @property
    def passed(self) -> bool:
        """No error, and every deviation and the pivot violation within tolerance."""
        return not self.error and within_tolerances(self.deviations, self.violation_mm)


def within_tolerances(deviations: Mapping[str, float], violation_mm: float) -> bool:
    """The MuJoCo-vs-bond-graph tolerances of `compare` and the loop-closure limit."""
    within = all(deviations[c] <= relative_tolerance(MUJOCO_TOLERANCES, c) for c in STUDIED)
    return within and violation_mm <= MAX_LOOP_GAP_M["mujoco"] * 1e3


def check_study_steps(timesteps: Sequence[float], duration_s: float) -> None:
    """Each studied step [s] against the studied run of `duration_s` [s] (pi/omega): not
    longer than it, and not more than MAX_SAMPLES steps of it (ArgumentError, one line)."""
    for dt in timesteps:
        if not (math.isfinite(dt) and dt > 0):
            raise ArgumentError(f"<timesteps>: {dt!r} is not a positive number of seconds")
        if dt > duration_s:
            raise ArgumentError(
                f"<timesteps>: the step {exact_text(dt)} s is longer than the studied run "
                f"({duration_s:.4g} s, pi/omega); give steps below it"
            )
        if duration_s / dt > MAX_SAMPLES:
            steps = "over 1e308" if not math.isfinite(duration_s / dt) else f"{duration_s / dt:.0f}"
            raise ArgumentError(
                f"<timesteps>: the step {exact_text(dt)} s makes {steps} steps of the "
                f"{duration_s:.4g} s run, more than {MAX_SAMPLES}; give larger steps"
            )


REFERENCE_SAMPLE_S = 1e-4  # the bond graph's sampling; interpolation error < 1e-7 of each peak


def reference_run(longest_step_s: float, params: Parameters | None = None,
                  **overrides: Any) -> dict[str, np.ndarray]:
    """One bond-graph paper run long enough to cover the last MuJoCo sample of any step."""
    params = (params or Parameters()).replace(**overrides)
    duration = params.half_period_s + longest_step_s
    return simulate(
        "paper", "bondgraph", duration_s=duration, timestep_s=REFERENCE_SAMPLE_S, params=params
    ).timeseries


def deviations(ts: Series, reference: Series) -> dict[str, float]:
    """Largest |MuJoCo - bond graph| / peak of each studied column, on MuJoCo's samples."""
    devs = {}
    for column in STUDIED:
        ref = np.interp(ts["time_s"], reference["time_s"], reference[column])
        devs[column] = float(np.max(np.abs(ts[column] - ref)) / np.max(np.abs(ref)))
    return devs


# The step of the 0.05 kg bead (the free scenario's; `bead_study` varies the bead itself).
STUDIED_BEAD = {"paper_junction_mass_kg": 0.05}


def run_study(options: TimestepStudyOptions | None = None, /,
              **fields: Any) -> tuple[list[StudyRow], float | None]:
    """Each step of ``options`` (a `TimestepStudyOptions`, or its fields among ``fields``) in
    the paper scenario with the 0.05 kg bead, against the bond graph; the other ``fields`` are
    `Parameters` overrides. Returns the rows, largest step first, and the largest passing step
    (None if none passes)."""
    mine, overrides = TimestepStudyOptions.split(fields)
    timesteps = [float(t) for t in TimestepStudyOptions.make(options, **mine).timesteps]
    overrides = {**STUDIED_BEAD, **overrides}
    check_study_steps(timesteps, Parameters().replace(**overrides).half_period_s)
    reference = reference_run(max(timesteps), **overrides)
    rows = []
    steps = sorted(timesteps, reverse=True)
    for dt in progress.bar(len(steps), "timestep study", unit="step").iterate(steps):
        try:
            run = simulate("paper", "mujoco", timestep_s=dt, **overrides)
        except (SimulationDiverged, ValueError) as error:
            rows.append(StudyRow(timestep_s=dt, error=str(error)))
            continue
        # mj_step calls: one per sample, as the sensors are read before each step.
        rows.append(StudyRow(timestep_s=dt, deviations=deviations(run.timeseries, reference),
                             violation_mm=run.summary["constraint_violation_max_mm"],
                             wall_steps=len(run.timeseries["time_s"])))
    passing = [r.timestep_s for r in rows if r.passed]
    return rows, (max(passing) if passing else None)


def format_study(rows: Sequence[StudyRow], chosen: float | None) -> str:
    """The timestep-study rows as a printable table, the chosen step marked."""
    head = f"{'dt [s]':>9} {'steps':>6} " + " ".join(f"{c.split('_')[1]:>11}" for c in STUDIED)
    lines = [head + f" {'violation':>10}  result"]
    for r in rows:
        if r.error:
            lines.append(f"{r.timestep_s:9.2e} {'-':>6}  refused or diverged: {r.error}")
            continue
        cells = " ".join(f"{r.deviations[c]:11.2e}" for c in STUDIED)
        lines.append(
            f"{r.timestep_s:9.2e} {r.wall_steps:6d} {cells} {r.violation_mm:8.4f}mm  "
            f"{'ok' if r.passed else 'FAIL'}"
        )
    tol = ", ".join(f"{c.split('_')[1]} {MUJOCO_TOLERANCES[c][0]:g}" for c in STUDIED)
    gap_mm = MAX_LOOP_GAP_M["mujoco"] * 1e3
    lines.append(f"tolerances (of peak): {tol}; violation {gap_mm:g} mm")
    lines.append(f"largest passing step: {chosen:g} s" if chosen else "no step passed")
    return "\n".join(lines)
