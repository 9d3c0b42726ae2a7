"""Engines side by side: the largest deviation of each output against the bond graph.

Tolerances, and why each is right:
  closed form vs bond graph, every tendon output: 1e-6 of the peak. Both solve the same equations;
  the graph's integrator runs at rtol 1e-10, and the held plate (1e8 inertia) moves by ~1e-7 rad,
  which changes the tendon by < 1e-9 of its peak.
  MuJoCo vs bond graph, tendon force and elongation: 0.5 % of the peak; speed and power: 5 % (the
  issue's tolerances). The light junction bead and the soft loop closure are MuJoCo's only
  departures from the graph; both ring at ~2 kHz after the start, which shows most in the speed.
  MuJoCo toe reaction and moment: 2 % of the peak. The soft loop closure lets the 40 kg body sag by
  a few micrometres at the start; the sag's ringing moves the toe force by up to ~4 N of 400 N.
  Body height: 0.1 mm absolute, the loop-closure tolerance. Foot angle: 1e-5 rad absolute.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtc_mujoco.simulate import simulate

# (column, relative-to-peak tolerance or None, absolute tolerance or None)
MUJOCO_TOLERANCES = {
    "tendon_force_N": (5e-3, None),
    "tendon_elongation_m": (5e-3, None),
    "tendon_velocity_m_per_s": (5e-2, None),
    "tendon_power_W": (5e-2, None),
    "toe_reaction_force_N": (2e-2, None),
    "toe_moment_Nm": (2e-2, None),
    "body_height_m": (None, 1e-4),
    "foot_angle_rad": (None, 1e-5),
}
ANALYTIC_TOLERANCES = {
    "tendon_force_N": (1e-6, None),
    "tendon_elongation_m": (1e-6, None),
    "tendon_velocity_m_per_s": (1e-6, None),
    "tendon_power_W": (1e-6, None),
    "toe_reaction_force_N": (1e-6, None),
    "toe_moment_Nm": (1e-6, None),
    "body_height_m": (None, 1e-6),
    "foot_angle_rad": (None, 1e-6),
}


@dataclass
class Deviation:
    engine: str
    reference: str
    column: str
    max_abs: float
    scale: float  # the reference's peak |value|, or 1 for absolute tolerances
    tolerance: float  # in units of `scale`

    @property
    def relative(self) -> float:
        return self.max_abs / self.scale

    @property
    def passed(self) -> bool:
        return bool(self.relative <= self.tolerance)


def deviations(result, reference, engine, reference_name, tolerances) -> list[Deviation]:
    rows = []
    for column, (rel, abs_tol) in tolerances.items():
        a, b = result.timeseries[column], reference.timeseries[column]
        n = min(len(a), len(b))
        max_abs = float(np.max(np.abs(a[:n] - b[:n])))
        if rel is not None:
            scale, tol = float(np.max(np.abs(b[:n]))), rel
        else:
            scale, tol = 1.0, abs_tol
        rows.append(Deviation(engine, reference_name, column, max_abs, scale, tol))
    return rows


def compare(scenario: str = "paper", timestep_s: float | None = None, **overrides):
    """Run the engines on one time grid and hold each against the bond graph."""
    if scenario != "paper":
        raise ValueError(
            "compare needs two engines; the free scenario runs on MuJoCo only so far. "
            "Use --scenario paper"
        )
    mujoco_result = simulate(scenario, "mujoco", timestep_s=timestep_s, **overrides)
    step = mujoco_result.summary["timestep_s"]
    duration = mujoco_result.summary["duration_s"]
    graph = simulate(scenario, "bondgraph", duration_s=duration, timestep_s=step, **overrides)
    closed = simulate(scenario, "analytic", duration_s=duration, timestep_s=step, **overrides)
    rows = deviations(closed, graph, "analytic", "bondgraph", ANALYTIC_TOLERANCES)
    rows += deviations(mujoco_result, graph, "mujoco", "bondgraph", MUJOCO_TOLERANCES)
    results = {"analytic": closed, "bondgraph": graph, "mujoco": mujoco_result}
    return rows, results


def format_rows(rows: list[Deviation]) -> str:
    lines = [
        f"{'engine':9} {'vs':10} {'output':24} {'max |dev|':>12} {'of peak':>10} "
        f"{'tolerance':>10}  result"
    ]
    for r in rows:
        unit = "of peak" if r.scale != 1.0 else "abs"
        lines.append(
            f"{r.engine:9} {r.reference:10} {r.column:24} {r.max_abs:12.4g} "
            f"{r.relative:10.3g} {r.tolerance:10.3g}  {'ok' if r.passed else 'FAIL'} ({unit})"
        )
    return "\n".join(lines)
