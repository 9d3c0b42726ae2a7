"""OpenSim's Hill muscle against the Hill bond graph with the same curves (De Groote's).

OpenSim's muscle is a DeGrooteFregly2016Muscle (`engines.opensim.muscle`), so it is held
against the bond graph run with `hill_curves` "degroote2016" and otherwise the same parameters
(the rigid pennation mapped exactly onto OpenSim's zero-pennation muscle, the same activation
mode), both sampled on a 1 ms grid (OpenSim's integrator and the graph's solver choose their own
steps; the grid only sets where they are compared). The reference is named "bg-degroote" in the
tables, beside MuJoCo's rows against the bond graph with MuJoCo's curves.

Tolerances, and why each is right: the one departure of the OpenSim model from the graph is the
0.05 kg junction bead between the tendon and the muscle, where the graph's junction is massless
(MuJoCo's Hill model has the same bead), and OpenSim's integrator runs at accuracy 1e-7. So the
tolerances are those held for MuJoCo's Hill muscle against the graph (`compare`): paper scenario,
tendon force and elongation 0.5 % of the peak, speeds and powers 5 %, toe reaction and moment
2 %, contractile force 1 %, activation 1e-3 (with activation dynamics the model prescribes their
solution as a spline, 1e-7 between its samples); free scenario, force, elongation, toe reaction
and body speed 1 % of the peak, body height 1 mm, foot angle 6.7e-3 rad, speeds and powers 5 %;
fibre length 0.5 % in both (MuJoCo's free tolerance of 1 % halved, as OpenSim's error control
resolves the bead where MuJoCo's step samples it).
The peaks are held at 1 % (tendon force and elongation), take-off at 2 ms and the jump height at
2 % where there is one, the muscle's work and the tendon's stored energy at 1 %. Measured at
Table 1: paper, 7e-6 of the peak force, 3e-4 in fibre speed; free from rest, 1e-3 in force and
2e-3 in body speed; counter-movement with activation dynamics, 1.2e-3 in force.
"""

from __future__ import annotations

from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.run_options import opensim_available
from mtc_mujoco.engines.registry import REGISTRY, make_plan
from mtc_mujoco.engines.simulate import run_plan
from mtc_mujoco.studies.compare.deviations import (
    MUJOCO_TOLERANCES,
    Deviation,
    Tolerance,
    deviations,
    summary_deviations,
)

REFERENCE = "bg-degroote"
SAMPLE_S = 1e-3
# The excitation modes' free jumps leave with a few millimetres of flight, which a take-off read
# on a 1 ms grid moves by a whole sample (2.3 % of the counter-movement's jump height): they are
# compared on MuJoCo's grid for them (`engines.mujoco.steps.HILL_JUMP_TIMESTEP_S`, 0.1 ms).
JUMP_SAMPLE_S = 1e-4
PAPER_TOLERANCES = MUJOCO_TOLERANCES  # those held for MuJoCo's Hill muscle (module docstring)
FREE_TOLERANCES: dict[str, Tolerance] = {
    "tendon_force_N": (1e-2, None),
    "tendon_elongation_m": (1e-2, None),
    "tendon_velocity_m_per_s": (5e-2, None),
    "tendon_power_W": (5e-2, None),
    "toe_reaction_force_N": (1e-2, None),
    "body_height_m": (None, 1e-3),
    "foot_angle_rad": (None, 6.7e-3),
    "body_velocity_m_per_s": (1e-2, None),
}
MUSCLE_TOLERANCES: dict[str, Tolerance] = {
    "fibre_length_m": (5e-3, None),
    "contractile_force_N": (1e-2, None),
    "fibre_velocity_m_per_s": (5e-2, None),
    "contractile_power_W": (5e-2, None),
    "activation": (1e-3, None),
}
PEAK_TOLERANCES: dict[str, Tolerance] = {
    "tendon_force_peak_N": (1e-2, None),
    "tendon_elongation_peak_mm": (1e-2, None),
}
JUMP_TOLERANCES: dict[str, Tolerance] = {
    "takeoff_time_s": (None, 2e-3),
    "jump_height_m": (2e-2, None),
    "takeoff_velocity_m_per_s": (1e-2, None),
}
ENERGY_TOLERANCES: dict[str, Tolerance] = {
    "muscle_work_J": (1e-2, None),
    "tendon_energy_stored_J": (1e-2, None),
}


def why_not(base: RunPlan) -> str | None:
    """Why OpenSim's Hill rows are left out of a comparison that did not ask for them (None:
    they are in): a tendon law or activation mode its model lacks, or OpenSim not installed."""
    capabilities = REGISTRY["opensim"].capabilities
    params = base.params.replace(hill_curves="degroote2016")
    refusal = capabilities.refusal(base.scenario, base.pivot, params, base.backend)
    if refusal is not None:
        return f"{refusal}; its rows are left out"
    if not opensim_available():
        return "OpenSim is not installed (pip install 'mtc_mujoco[opensim]'); its rows are left out"
    return None


def opensim_hill_rows(base: RunPlan) -> tuple[list[Deviation], dict[str, Result]]:
    """OpenSim's Hill muscle and the Hill bond graph with De Groote's curves on one grid (1 ms;
    0.1 ms for the excitation modes' jumps):
    the deviation rows and the two results (keys "opensim" and "bondgraph_degroote2016")."""
    params = base.params.replace(hill_curves="degroote2016")
    jump = base.scenario == "free" and params.hill_activation in ("excitation", "maximal")
    sample_s = JUMP_SAMPLE_S if jump else SAMPLE_S
    plans = {
        engine: make_plan(base.scenario, engine, timestep_s=sample_s, params=params,
                          check_reads=False)
        for engine in ("bondgraph", "opensim")
    }
    graph, osim = run_plan(plans["bondgraph"]), run_plan(plans["opensim"])
    free = base.scenario == "free"
    series = (FREE_TOLERANCES if free else PAPER_TOLERANCES) | MUSCLE_TOLERANCES
    rows = deviations(osim, graph, "opensim", REFERENCE, series)
    summary = dict(PEAK_TOLERANCES)
    if free:
        summary |= ENERGY_TOLERANCES
        takeoffs = [r.summary.get("takeoff_time_s") for r in (graph, osim)]
        if any(t is not None for t in takeoffs):  # none in either: no jump to hold
            summary |= JUMP_TOLERANCES
    rows += summary_deviations(osim, graph, "opensim", REFERENCE, summary)
    return rows, {"opensim": osim, "bondgraph_degroote2016": graph}
