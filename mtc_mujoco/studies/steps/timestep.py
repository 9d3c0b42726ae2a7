"""Which MuJoCo step to use: the largest that keeps the MuJoCo-vs-bond-graph tolerances.

Every candidate step runs the paper scenario; its outputs are held against one fine bond-graph run
(interpolated onto the MuJoCo grid; at 0.1 ms sampling the interpolation error is < 1e-7 of each
peak) with the tolerances of `mtc_mujoco.studies.compare.engines`, plus the loop-closure limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core import progress
from mtc_mujoco.core.errors import ArgumentError, SimulationDiverged
from mtc_mujoco.core.invariants import MAX_LOOP_GAP_M
from mtc_mujoco.core.run_options import MAX_SAMPLES, exact_text
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.compare.engines import MUJOCO_TOLERANCES

STUDIED = ("tendon_force_N", "tendon_elongation_m", "tendon_velocity_m_per_s", "tendon_power_W")


@dataclass
class StudyRow:
    """One MuJoCo step [s]: its deviations from the bond graph and the pivot violation [mm]."""

    timestep_s: float
    deviations: dict  # column -> max |dev| / peak
    violation_mm: float
    wall_steps: int
    error: str = ""

    @property
    def passed(self) -> bool:
        """No error, and every deviation and the pivot violation within tolerance."""
        return not self.error and within_tolerances(self.deviations, self.violation_mm)


def within_tolerances(deviations: dict, violation_mm: float) -> bool:
    """The MuJoCo-vs-bond-graph tolerances of `compare` and the loop-closure limit."""
    within = all(deviations[c] <= MUJOCO_TOLERANCES[c][0] for c in STUDIED)
    return within and violation_mm <= MAX_LOOP_GAP_M["mujoco"] * 1e3


def parse_timesteps(text: str) -> list[float]:
    """``--timesteps 0.001,0.0005`` as seconds; one-line ArgumentError otherwise."""
    if not text.strip():
        raise ArgumentError("<timesteps> is empty; give e.g. <timesteps> 0.001,0.0005")
    try:
        steps = [float(s) for s in text.split(",")]
    except ValueError:
        raise ArgumentError(f"<timesteps> {text!r} must be comma-separated seconds") from None
    if not all(math.isfinite(s) and s > 0 for s in steps):
        raise ArgumentError(f"<timesteps> {text!r} must be positive numbers of seconds")
    return steps


def check_study_steps(timesteps: list[float], duration_s: float) -> None:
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


def reference_run(longest_step_s: float, params=None, **overrides) -> dict:
    """One bond-graph paper run long enough to cover the last MuJoCo sample of any step."""
    from mtc_mujoco.core.parameters import Parameters

    params = (params or Parameters()).replace(**overrides)
    duration = params.half_period_s + longest_step_s
    return simulate(
        "paper", "bondgraph", duration_s=duration, timestep_s=REFERENCE_SAMPLE_S, params=params
    ).timeseries


def deviations(ts: dict, reference: dict) -> dict:
    """Largest |MuJoCo - bond graph| / peak of each studied column, on MuJoCo's samples."""
    devs = {}
    for column in STUDIED:
        ref = np.interp(ts["time_s"], reference["time_s"], reference[column])
        devs[column] = float(np.max(np.abs(ts[column] - ref)) / np.max(np.abs(ref)))
    return devs


# The step of the 0.05 kg bead (the free scenario's; `bead_study` varies the bead itself).
STUDIED_BEAD = {"paper_junction_mass_kg": 0.05}


def run_study(timesteps: list[float], **overrides) -> tuple[list[StudyRow], float | None]:
    """Each step in the paper scenario with the 0.05 kg bead, against the bond graph."""
    overrides = {**STUDIED_BEAD, **overrides}
    from mtc_mujoco.core.parameters import Parameters

    check_study_steps(timesteps, Parameters().replace(**overrides).half_period_s)
    reference = reference_run(max(timesteps), **overrides)
    rows = []
    steps = sorted(timesteps, reverse=True)
    for dt in progress.bar(len(steps), "timestep study", unit="step").iterate(steps):
        try:
            run = simulate("paper", "mujoco", timestep_s=dt, **overrides)
        except (SimulationDiverged, ValueError) as error:
            rows.append(StudyRow(dt, {}, float("nan"), 0, str(error)))
            continue
        devs = deviations(run.timeseries, reference)
        # mj_step calls: one per sample, as the sensors are read before each step.
        steps = len(run.timeseries["time_s"])
        rows.append(StudyRow(dt, devs, run.summary["constraint_violation_max_mm"], steps))
    passing = [r.timestep_s for r in rows if r.passed]
    return rows, (max(passing) if passing else None)


def format_study(rows: list[StudyRow], chosen: float | None) -> str:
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
