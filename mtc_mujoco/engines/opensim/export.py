"""The exported .osim: the model of a plan with a description that says how long it is valid.

The toe hinge is a pin to the ground: it holds the toe down with whatever force it takes, where a
foot on a force plate leaves it (take-off, the toe reaction reaching zero) or stops at the end of
the plantar-flexion range (the package's runs end there, `core.takeoff`). The written model
stops the plate at that end (its CoordinateLimitForce, `limits`), but a forward run in OpenSim
goes on past take-off with the toe still held. So the free model's description (its `credits`,
shown with its properties in the GUI) names the take-off time of these parameters, found by the
OpenSim engine's own run of the same model; the paper scenario's held plate has no take-off, and
its description says so.
"""

from __future__ import annotations

import math
from pathlib import Path

from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.provenance import package_version

TAKEOFF_WORDS = {
    "toe_reaction": "the toe reaction reaches zero",
    "plantarflexion_limit": "the plate reaches the plantar-flexion limit",
}


def validity(plan: RunPlan) -> tuple[str, float | None]:
    """The sentence on how long the model is valid, and the take-off time [s] (None: none in
    the window, or the paper scenario). A free plan is run by the OpenSim engine to find it."""
    p = plan.params
    if plan.scenario == "paper":
        return (
            "The plate is held by the force plate's inertia (Table 1, "
            f"{p.force_plate_inertia_kg_m2:g} kg m^2 about the hinge): no take-off; valid over "
            f"Eq. 1 from 0 to pi/omega = {p.half_period_s:.4f} s and beyond.",
            None,
        )
    from mtc_mujoco.engines.opensim.engine import simulate_opensim

    summary = simulate_opensim(plan)[1]
    t_off = summary.get("takeoff_event_time_s")
    if t_off is None or not math.isfinite(t_off):
        return (
            f"Valid up to take-off; these parameters give none within {plan.duration_s:.4f} s "
            "(the toe reaction stays positive and the plate within the plantar-flexion limit "
            f"of {math.degrees(p.plantarflexion_limit_rad):.0f} deg); past that window the "
            "model is unchecked.",
            None,
        )
    why = TAKEOFF_WORDS.get(summary["takeoff_reason"], summary["takeoff_reason"])
    return (
        f"Valid up to take-off, at t = {t_off:.4f} s for these parameters ({why}); after it "
        "the toe hinge holds the toe to the ground, which a foot does not, so a forward run "
        "past that time is not the model's.",
        float(t_off),
    )


def describe(plan: RunPlan, validity_text: str) -> str:
    """The model's description (its credits): what it is, the muscle, and how long it is
    valid."""
    from mtc_mujoco.engines.opensim.limits import LIMIT_NAME

    p = plan.params
    muscle = (
        "Hill muscle: a DeGrooteFregly2016Muscle (the lumped triceps surae, De Groote's curves)"
        if p.muscle_model == "hill"
        else "Eq. 1 muscle: F(t) = C + A sin(omega t) as a prescribed actuator with a parallel "
        "spring"
    )
    return (
        f"Written by mtc_mujoco {package_version()}: the toe-pivot muscle-tendon model, "
        f"{plan.scenario} scenario, {p.tendon_law} Achilles tendon, {muscle}. Y up; the body "
        f"weight {p.body_weight_N:g} N is the PrescribedForce body_weight along -Y (gravity "
        f"zero). The CoordinateLimitForce {LIMIT_NAME} stops the plate at the plantar-flexion "
        f"limit, {math.degrees(p.plantarflexion_limit_rad):g} deg. {validity_text}"
    )


def export_osim(plan: RunPlan, path: str | Path) -> tuple[Path, float | None]:
    """Write the plan's model to ``path`` with its description; (path, take-off time [s] or
    None). In a fresh process where the casadi package is loaded here (`core.isolation`)."""
    from mtc_mujoco.core.isolation import run_apart

    return run_apart("opensim", _export_here, plan, path)


def _export_here(plan: RunPlan, path: str | Path) -> tuple[Path, float | None]:
    """`export_osim` in this process."""
    from mtc_mujoco.engines.opensim.model import write_osim

    text, t_off = validity(plan)
    path = write_osim(plan.params, plan.scenario, path, describe(plan, text), plan.duration_s,
                      plan.drive)
    return path, t_off
