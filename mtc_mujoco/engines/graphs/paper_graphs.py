"""The paper's bond graphs, rebuilt from its words with the library in `mtc_mujoco.bondgraph`.

Force-effort analogy: efforts are forces (moments on the plate), flows are velocities (angular
velocity on the plate). Velocities are positive upward, the plate's rotation positive when the
heel rises (plantar flexion), forces in the muscle-tendon complex are tensions.

Toe-pivot graph (Fig. 10-12, section 2.5), the paper reading: the muscle (Eq. 1's source and the
parallel spring on a 1-junction) in series with the tendon, pulling the heel (TF 1/l2) and the
knee (TF 1/l1 through the rigid tibia) onto the plate's 1-junction with the force plate's I = 1e8;
I_body and C_muscle get derivative causality, which the library resolves. Ankle-pivot graph
(Fig. 6-7, section 2.3): the plate balanced about the ankle, the weight on it ignored (Sf_knee =
0), the heel through TF 1/(l2 - l1), the toe through TF l1 on the force plate I = 1e8 kg, "the
earth mass". Both graphs drawn: the docs' bond-graph page.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mtc_mujoco.bondgraph import BondGraph, LinearC, LinearI, Symbolic
from mtc_mujoco.bondgraph.elements import Element
from mtc_mujoco.bondgraph.simulation import SimulationResult
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tendon_law import tendon_law


def _eq1(t: Any, p: dict[str, Any]) -> Any:  # sympy's expressions: untyped
    import sympy as sp  # only the compiled path builds the symbolic form

    return p["F_C"] + p["F_A"] * sp.sin(p["omega_F"] * t)


def muscle_force_symbolic(params: Parameters) -> Symbolic:
    """Eq. 1, F(t) = F_C + F_A sin(omega_F t), symbolically: its three numbers are parameters, so
    graphs that differ only in them share one derivation (`Parameters.muscle_force_N`)."""
    return Symbolic(
        _eq1,
        {
            "F_C": params.force_offset_N,
            "F_A": params.force_amplitude_N,
            "omega_F": params.force_frequency_rad_per_s,
        },
    )


def muscle_source(g: BondGraph, params: Parameters, drive: Drive = EQUATION_ONE) -> Element:
    """Se_muscle, the drive's force F(t): Eq. 1 with its symbolic form (one derivation for
    every Eq. 1), or a table's spline with its derivative as the exact rate."""
    if not drive.is_table:
        return g.Se(
            "Se_muscle",
            effort=lambda t: float(params.muscle_force_N(t)),
            symbolic=muscle_force_symbolic(params),
        )
    return g.Se(
        "Se_muscle",
        effort=lambda t: drive.force_N(params, t),
        rate=lambda t: drive.force_rate_N_per_s(params, t),
    )


def _muscle_tendon(g: BondGraph, params: Parameters, drive: Drive = EQUATION_ONE) -> Element:
    """Se_muscle and C_muscle on J1_muscle, in series with C_tendon on J0_mtc."""
    se = muscle_source(g, params, drive)
    j1_muscle = g.one("J1_muscle")  # common flow: the muscle's shortening speed
    c_muscle = g.C("C_muscle", law=LinearC(compliance_m_per_N=params.muscle_compliance_m_per_N))
    j0 = g.zero("J0_mtc")  # common effort: the muscle-tendon force T
    c_tendon = g.C("C_tendon", law=tendon_law(params))
    g.bond(se, j1_muscle, name="b_contractile")
    g.bond(j1_muscle, c_muscle, name="b_parallel_spring")
    g.bond(j1_muscle, j0, name="b_muscle_to_tendon")
    g.bond(j0, c_tendon, name="b_tendon")
    return j0


def attach_lever(g: BondGraph, params: Parameters, pivot: str, j0: Element) -> list[str]:
    """The lever of a pivot (Fig. 12 toe, Fig. 7 ankle) on the muscle-tendon 0-junction j0;
    returns the preferred causality order of its storage elements and the tendon's."""
    if pivot == "toe":
        j1_knee = g.one("J1_knee")  # knee = ankle B through the rigid tibia
        se_w = g.Se("Se_weight", effort=-params.body_weight_N)  # the weight, downward
        i_body = g.I("I_body", law=LinearI(inertia_kg=params.body_mass_kg))
        j1_heel = g.one("J1_heel")
        tf_ankle = g.TF("TF_ankle", modulus=1.0 / params.toe_to_ankle_m)  # 6.7
        tf_heel = g.TF("TF_heel", modulus=1.0 / params.toe_to_heel_m)  # 5.0
        j1_plate = g.one("J1_plate")  # the plate's angular velocity about the toe
        i_plate = g.I("I_plate", law=LinearI(inertia_kg=params.force_plate_inertia_kg_m2))
        g.bond(se_w, j1_knee, name="b_weight")
        b_body = g.bond(j1_knee, i_body, name="b_body")
        g.bond(j1_knee, j0, name="b_knee")
        g.bond(j0, j1_heel, name="b_heel")
        g.bond(j1_heel, tf_heel, name="b_heel_lever")
        g.bond(tf_heel, j1_plate, name="b_heel_moment")
        g.bond(j1_knee, tf_ankle, name="b_ankle")
        g.bond(tf_ankle, j1_plate, name="b_ankle_moment")
        b_plate = g.bond(j1_plate, i_plate, name="b_plate")
        g.displacement("foot_angle", bond=b_plate)
        g.displacement("body_height", bond=b_body)
        return ["I_plate", "C_tendon", "I_body"]
    sf_knee = g.Sf("Sf_knee", flow=0.0)  # weight ignored: the ankle pivot and the knee are still
    j1_heel = g.one("J1_heel")
    tf_heel = g.TF("TF_heel", modulus=1.0 / params.heel_arm_about_ankle_m)  # 1/0.05
    j1_plate = g.one("J1_plate")  # the plate's angular velocity about the ankle
    tf_toe = g.TF("TF_toe", modulus=params.toe_to_ankle_m)  # toe speed (downward) = l1 omega
    j1_toe = g.one("J1_toe")
    i_fp = g.I("I_forceplate", law=LinearI(inertia_kg=params.force_plate_inertia_kg_m2))
    g.bond(sf_knee, j0, name="b_knee")
    g.bond(j0, j1_heel, name="b_heel")
    g.bond(j1_heel, tf_heel, name="b_heel_lever")
    g.bond(tf_heel, j1_plate, name="b_heel_moment")
    b_rotation = g.bond(j1_plate, tf_toe, name="b_plate")
    g.bond(tf_toe, j1_toe, name="b_toe")
    g.bond(j1_toe, i_fp, name="b_force_plate")
    g.displacement("foot_angle", bond=b_rotation)
    return ["I_forceplate", "C_tendon"]


def build_toe_pivot(params: Parameters, drive: Drive = EQUATION_ONE) -> BondGraph:
    """The toe-pivot bond graph of the paper's Fig. 12, causality assigned."""
    g = BondGraph("toe_pivot_fig12")
    j0 = _muscle_tendon(g, params, drive)
    order = attach_lever(g, params, "toe", j0)
    g.assign_causality(preferred_order=order + ["C_muscle"])
    return g


def build_ankle_pivot(params: Parameters, drive: Drive = EQUATION_ONE) -> BondGraph:
    """The ankle-pivot bond graph of the paper's Fig. 7, causality assigned."""
    g = BondGraph("ankle_pivot_fig7")
    j0 = _muscle_tendon(g, params, drive)
    order = attach_lever(g, params, "ankle", j0)
    g.assign_causality(preferred_order=order + ["C_muscle"])
    return g


def build(params: Parameters, pivot: str = "toe", drive: Drive = EQUATION_ONE) -> BondGraph:
    """The paper bond graph for ``pivot`` ("toe" or "ankle") under ``drive``, causality
    assigned."""
    if pivot == "toe":
        return build_toe_pivot(params, drive)
    return build_ankle_pivot(params, drive)


def describe(g: BondGraph) -> str:
    """A graph's bonds, causality and state equations as printable text."""
    return "\n\n".join(
        [
            f"== {g.name}: bonds (power direction, causal stroke) ==",
            g.describe_bonds(),
            "== causality (SCAP) ==",
            str(g.causality),
            "== state equations ==",
            g.state_equations(),
        ]
    )


def lever_outputs(params: Parameters, v: dict[str, np.ndarray], pivot: str,
                  t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Toe reaction [N], toe moment [N m] and body height [m] from a paper graph's variables."""
    if pivot == "toe":
        # Vertical balance of the massless plate: T (heel) + e_ankle (ankle) + R (toe) = 0.
        toe_reaction = -v["e_C_tendon"] - v["e_b_ankle"]
        toe_moment = v["e_I_plate"]  # net moment about the toe, taken up by the force plate
        return toe_reaction, toe_moment, v["body_height"]
    toe_reaction = v["e_I_forceplate"]
    return toe_reaction, toe_reaction * params.toe_to_ankle_m, np.zeros_like(t)


def solve(params: Parameters, times: np.ndarray, pivot: str = "toe", compiled: bool = True,
          drive: Drive = EQUATION_ONE) -> tuple[dict[str, np.ndarray], BondGraph]:
    """Integrate a paper graph from the equilibrium at F(0) under ``drive`` and return the
    schema's columns.

    ``compiled`` (default): the generated code of the symbolic state equations; False: the
    library's numeric engine (how closely the two agree: the docs' bond-graph page)."""
    g = build(params, pivot, drive)
    x0_m = drive.start_elongation_m(params)
    x0 = {"q_C_tendon": x0_m}
    # The tendon's tolerance and finite-difference scale follow its own stretch: a stiff tendon
    # stretches by nanometres, which a fixed 1e-12 m tolerance or 1e-6 m probe would swamp.
    sim = g.simulate(
        float(times[-1]),
        x0=x0,
        t_eval=times,
        atol={"q_C_tendon": min(1e-12, 1e-10 * x0_m)},
        scales={"q_C_tendon": x0_m},
        compiled=compiled,
    )
    return lever_timeseries(params, sim, pivot, np.asarray(drive.force_N(params, sim.t))), g


def lever_timeseries(params: Parameters, sim: SimulationResult, pivot: str,
                     muscle_force_N: np.ndarray) -> dict[str, np.ndarray]:
    """The schema's columns of a paper graph's run (`sim`: its SimulationResult), with the
    muscle's force [N] over the samples as given (Eq. 1's F(t), or the Hill muscle's)."""
    v = sim.values
    force, velocity = v["e_C_tendon"], v["f_C_tendon"]
    toe_reaction, toe_moment, height = lever_outputs(params, v, pivot, sim.t)
    return {
        "time_s": sim.t,
        "muscle_force_N": muscle_force_N,
        "tendon_force_N": force,
        "tendon_elongation_m": v["q_C_tendon"],
        "tendon_velocity_m_per_s": velocity,
        "tendon_power_W": force * velocity,
        "toe_reaction_force_N": toe_reaction,
        "toe_moment_Nm": toe_moment,
        "body_height_m": height,
        "foot_angle_rad": v["foot_angle"],
        "tendon_energy_J": np.asarray(tendon_law(params).energy(v["q_C_tendon"])),
    }
