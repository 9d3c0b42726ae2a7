"""The OpenSim engine: the same mechanism built as an OpenSim model, run by OpenSim's Manager,
and written as `.osim`. Importing this package does not import opensim (an optional extra)."""

from __future__ import annotations

import math

from mtc_mujoco.core import reads
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import Capabilities, RunPlan
from mtc_mujoco.core.results import Result, build_result
from mtc_mujoco.core.run_options import DEFAULT_SAMPLE_S, SCENARIOS

# The Manager's integrator accuracy (relative; 1e-5 to 1e-9 give the same peaks to 1e-9)
INTEGRATOR_ACCURACY = 1e-7

# the mechanism's bodies; the paper scenario holds the plate, the free one starts it; the Hill
# muscle has its own passive curve in place of Eq. 1's parallel spring
_BODIES = reads.LEVERS | reads.WEIGHT | reads.GEOMETRY | {"junction_mass_kg"}
_READS = {
    "paper": _BODIES | {"force_plate_inertia_kg_m2", "muscle_compliance_m_per_N"},
    "free": _BODIES | reads.START | {"muscle_compliance_m_per_N"},
    "paper/hill": _BODIES | {"force_plate_inertia_kg_m2"},
    "free/hill": _BODIES | reads.START,
}


class OpenSimEngine:
    """OpenSim as an engine (`core.engine.Engine`): the Eq. 1 muscle or the Hill muscle (a
    DeGrooteFregly2016Muscle, De Groote's curves) with the quadratic or linear tendon, both
    scenarios; needs the optional `opensim` package."""

    name = "opensim"
    capabilities = Capabilities(
        label="OpenSim model",
        scenarios=SCENARIOS,
        hill_activations=("derived", "dynamics", "excitation", "maximal"),
        hill_curves=("degroote2016",),
        # the Hill muscle follows its own activation (`engines.opensim.muscle`): force tables only
        drive_kinds=("muscle_force_N",),
        # the Achilles tendon is an ExpressionBasedPointToPointForce: an expression of its
        # length; the Thelen curve's two regions are not written as one
        tendon_laws=("quadratic", "linear"),
        requires="opensim",
        reads=_READS,
        advice={
            "backend": "<backend> warp runs the MuJoCo engine; use <engine> mujoco with it",
            "pivot": "the OpenSim model is the toe-pivot mechanism; <pivot> ankle is a reading "
            "of the paper's graph, available with <engine> bondgraph or analytic",
            "tendon_law": "the bond-graph and MuJoCo engines have it",
            "hill_curves": "OpenSim's DeGrooteFregly2016Muscle evaluates De Groote's curves; "
            "MuJoCo's run on <engine> bondgraph or mujoco",
            "hill_activation": "the bond-graph and MuJoCo engines have it",
        },
    )

    def default_timestep_s(self, scenario: str, params: Parameters) -> float:
        """The output grid [s] (DEFAULT_SAMPLE_S); the integrator chooses its own steps."""
        return DEFAULT_SAMPLE_S

    def stability_limit_s(self, scenario: str, params: Parameters,
                          drive: Drive = EQUATION_ONE) -> float:
        """No bound: an error-controlled integrator."""
        return math.inf

    def run(self, plan: RunPlan) -> Result:
        """OpenSim's Manager over the plan's grid (`engine.simulate_opensim`), in a fresh
        process where the casadi package is loaded here (`core.isolation`; the Result then
        comes back without the OpenSim model in its extras)."""
        from mtc_mujoco.core.isolation import run_apart

        return run_apart("opensim", _run_here, plan)


def _run_here(plan: RunPlan) -> Result:
    """`OpenSimEngine.run` in this process."""
    from mtc_mujoco.engines.opensim.engine import simulate_opensim

    ts, entries, extras = simulate_opensim(plan)
    return build_result(plan, ts, entries, extras)


ENGINE = OpenSimEngine()
