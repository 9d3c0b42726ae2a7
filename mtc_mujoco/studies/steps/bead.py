"""Fewer MuJoCo steps for the same accuracy: the junction bead's mass against the step.

The muscle-tendon junction is a massless node in the bond graph; MuJoCo needs a body there, and
that bead between the tendon and the muscle's spring is the model's stiffest mode, so it sets the
explicit stability bound 2 / omega, omega = sqrt((g'(x_max) + k_m) / m_bead), and through it the
step. A heavier bead allows a longer step (omega falls as 1 / sqrt(m)) but adds inertia the graph
does not have. Each candidate (bead mass, step) runs `mtc_mujoco.studies.compare.engines` in both
scenarios, with every tolerance it holds; the table shows the steps per run, the worst held
deviation (as a fraction of its tolerance), the reported-not-held tendon-speed ringing of the
free scenario, and pass or fail.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from mtc_mujoco.core import progress
from mtc_mujoco.core.parameters import JUNCTION_MASS_FIELD, Parameters
from mtc_mujoco.studies.steps.options import BEAD_CANDIDATES, BeadStudyOptions

CANDIDATES = BEAD_CANDIDATES  # (bead mass kg, step s), `options.BEAD_CANDIDATES`
# A default must hold the tolerances for the sweeps' variants too, not only at Table 1: the
# recommended candidate keeps every held deviation within this fraction of its tolerance.
MARGIN = 0.5
LOOP_CLOSURE_TOLERANCE_MM = 0.1  # the loop closure's held gap, as compare holds it


@dataclass(frozen=True, kw_only=True)
class BeadRow:
    """One candidate of the bead study: bead mass [kg] and step [s] against the held
    tolerances: its steps, the bound 1.8 / omega_max [s], the held output closest to (or past)
    its tolerance and that fraction, each held output's deviation / tolerance, the free
    scenario's tendon-speed ringing (of its peak, reported), or the error that refused it."""

    scenario: str
    bead_kg: float
    timestep_s: float
    steps: int = 0
    bound_s: float = math.nan
    worst: str = ""
    worst_fraction: float = math.nan
    deviations: dict[str, float] = field(default_factory=dict)
    ringing: float = math.nan
    error: str = ""

    @property
    def passed(self) -> bool:
        """No error and every held deviation within its tolerance."""
        return not self.error and self.worst_fraction <= 1.0


def run_candidate(scenario: str, bead_kg: float, timestep_s: float) -> BeadRow:
    """One (bead, step) in one scenario, through `compare` with its tolerances."""
    from mtc_mujoco.core.errors import SimulationDiverged
    from mtc_mujoco.engines.mujoco.steps import stability_limit_s
    from mtc_mujoco.studies.compare.engines import compare

    bead: dict[str, Any] = {JUNCTION_MASS_FIELD[scenario]: bead_kg}
    row: dict[str, Any] = {"scenario": scenario, "bead_kg": bead_kg, "timestep_s": timestep_s,
                           "bound_s": stability_limit_s(Parameters(**bead), scenario)}
    try:
        rows, results = compare(scenario, timestep_s=timestep_s, **bead)
    except (SimulationDiverged, ValueError, RuntimeError) as error:
        return BeadRow(**row, error=str(error))
    mj = [r for r in rows if r.engine == "mujoco"]
    held = {r.column: r.relative / r.tolerance for r in mj if math.isfinite(r.tolerance)}
    violation = results["mujoco"].summary["constraint_violation_max_mm"]
    held["loop_closure_mm"] = violation / LOOP_CLOSURE_TOLERANCE_MM
    worst = max(held, key=lambda name: held[name])
    ringing = [r.relative for r in mj
               if r.column == "tendon_velocity_m_per_s" and not math.isfinite(r.tolerance)]
    return BeadRow(**row, steps=len(results["mujoco"].timeseries["time_s"]), worst=worst,
                   worst_fraction=held[worst], deviations=held,
                   ringing=ringing[-1] if ringing else math.nan)


def run_bead_study(options: BeadStudyOptions | None = None, /, **fields: Any) -> list[BeadRow]:
    """Run every (bead mass [kg], step [s]) candidate of ``options`` (a `BeadStudyOptions`,
    or its fields as keywords) on every scenario of it; one row each."""
    chosen = BeadStudyOptions.make(options, **fields)
    cases = [(s, m, dt) for s in chosen.scenarios for m, dt in chosen.candidates]
    with progress.bar(len(cases), "bead study", unit="run") as bar:
        return [run_candidate(s, m, dt) for s, m, dt in bar.iterate(cases)]


def cheapest_passing(rows: Sequence[BeadRow], scenario: str,
                     margin: float = 1.0) -> BeadRow | None:
    """The candidate of `scenario` with the fewest steps whose every held deviation is within
    `margin` of its tolerance (1: passing; `MARGIN`: the recommended default)."""
    passing = [
        r for r in rows if r.scenario == scenario and r.passed and r.worst_fraction <= margin
    ]
    return min(passing, key=lambda r: r.steps) if passing else None


def format_bead_study(rows: Sequence[BeadRow]) -> str:
    """The bead-study rows as a markdown table."""
    lines = [
        "| scenario | bead kg | dt ms | bound 1.8/w ms | steps | worst held output "
        "| dev / tol | free speed ringing (reported) | result |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r.error:
            lines.append(
                f"| {r.scenario} | {r.bead_kg:g} | {r.timestep_s * 1e3:g} | "
                f"{r.bound_s * 1e3:.3f} | - | - | - | - | refused: {r.error[:60]} |"
            )
            continue
        ringing = f"{r.ringing:.0%}" if math.isfinite(r.ringing) else "-"
        lines.append(
            f"| {r.scenario} | {r.bead_kg:g} | {r.timestep_s * 1e3:g} | {r.bound_s * 1e3:.3f} | "
            f"{r.steps} | {r.worst} | {r.worst_fraction:.2f} | {ringing} | "
            f"{'ok' if r.passed else 'FAIL'} |"
        )
    return "\n".join(lines)
