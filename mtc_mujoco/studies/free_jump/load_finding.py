"""The finding: what Table 1 implies for the free jump, and what body load lets the paper's
2600 N be reached while the foot is still on the plate (a bisection over full runs)."""

from __future__ import annotations

from typing import Any, TypedDict

import numpy as np
from scipy.optimize import brentq

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_FORCE_N
from mtc_mujoco.core.results import Result
from mtc_mujoco.engines.simulate import simulate


class LoadFinding(TypedDict):
    """The body load that lets the tendon reach the paper's peak in contact (`load_for_paper_peak`):
    the engine, the weight [N] and mass [kg], the run's take-off (time [s], reason, height [m]),
    the contact's peak tendon force [N] against the paper's, its shortfall (relative) and how
    many runs the bisection took."""

    engine: str
    body_weight_N: float
    body_mass_kg: float
    takeoff_time_s: float | None
    takeoff_reason: str
    jump_height_m: float | None
    tendon_force_peak_in_contact_N: float
    paper_peak_N: float
    shortfall_relative: float
    evaluations: int


def contact_peak_tendon_force_N(result: Result) -> float:
    """The peak tendon force [N] of a run's timeseries."""
    return float(np.max(result.timeseries["tendon_force_N"]))


def table1_jump(engine: str = "bondgraph", **overrides: Any) -> dict[str, Any]:
    """Take-off time, reason, speed, height and the tendon force reached in contact."""
    s = simulate("free", engine, **overrides).summary
    keys = (
        "takeoff_time_s",
        "takeoff_reason",
        "takeoff_velocity_m_per_s",
        "jump_height_m",
        "contact_time_s",
        "muscle_work_J",
        "tendon_energy_stored_J",
        "tendon_energy_returned_J",
        "tendon_force_peak_N",
    )
    return {k: s[k] for k in keys}


def _load_overrides(weight_N: float, params: Parameters) -> dict[str, float]:
    """Body weight W and mass W / g, both given: gravity stays the base's (10 m/s^2 by default)
    and the run's weight is W exactly, not (W / g) g."""
    g = params.gravity_m_per_s2
    return {"body_weight_N": weight_N, "body_mass_kg": weight_N / g}


def load_for_paper_peak(
    engine: str = "bondgraph",
    params: Parameters | None = None,
    xtol_N: float = 0.05,
    bracket_N: tuple[float, float] | None = None,
    timestep_s: float | None = 8e-4,
) -> LoadFinding:
    """The smallest body weight (mass = W / g) whose contact lasts to the Eq. 1 peak.

    Contact that lasts to t = pi/(2 omega) lets the tendon reach the Eq. 1 peak (2600 N by
    default) less the muscle spring's share; a lighter body leaves the ground earlier and the
    tendon never gets there. The root of take-off time(W) - pi/(2 omega) is found by bisection
    (Brent) on W, each evaluation a full run of `engine` to take-off.
    """
    base = params or Parameters()
    peak_time = base.force_peak_time_s
    # A massless-plate balance gives the body a net T/3 - W: above F(0)/3 it first sinks, and
    # above (F(0) + A/2)/3 it sinks until t = pi/(6 omega): the upper end of the bracket.
    lo, hi = bracket_N or (
        base.body_weight_N,
        (base.force_offset_N + base.force_amplitude_N / 2) / 3,
    )
    runs: dict[float, Result] = {}

    def run(weight: float) -> Result:
        if weight not in runs:
            p = base.replace(**_load_overrides(weight, base))
            runs[weight] = simulate(
                "free", engine, params=p, duration_s=p.half_period_s, timestep_s=timestep_s
            )
        return runs[weight]

    def gap(weight: float) -> float:
        # The bond graph's exact event time keeps the function smooth for the root finder.
        s = run(weight).summary
        t = s.get("takeoff_event_time_s") or s["takeoff_time_s"]
        return (t if t is not None else base.half_period_s) - peak_time

    weight = brentq(gap, lo, hi, xtol=xtol_N)
    # Report the bracket end that is in contact at the peak (gap >= 0).
    if gap(weight) < 0:
        weight += xtol_N
    result = run(weight)
    s = result.summary
    peak = contact_peak_tendon_force_N(result)
    return {
        "engine": engine,
        "body_weight_N": weight,
        "body_mass_kg": weight / base.gravity_m_per_s2,
        "takeoff_time_s": s["takeoff_time_s"],
        "takeoff_reason": s["takeoff_reason"],
        "jump_height_m": s["jump_height_m"],
        "tendon_force_peak_in_contact_N": peak,
        "paper_peak_N": PAPER_PEAK_TENDON_FORCE_N,
        "shortfall_relative": 1.0 - peak / PAPER_PEAK_TENDON_FORCE_N,
        "evaluations": len(runs),
    }
