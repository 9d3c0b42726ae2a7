"""The free reading as a bond graph with the real (tilting) geometry, integrated to take-off.

Same mechanism and numbers as the MuJoCo `free` scenario (see `mtc_mujoco.core.geometry`
for the geometry): the plate turns about the toe (angle theta, rate omega), the tibia slides
vertically and meets the plate's ankle through a pin in a horizontal slot (rigid loop closure),
the tendon runs from the heel to a junction bead, the muscle from the bead to the knee. Every
lever arm and line direction changes with the motion, so each transformer is an MTF modulated
by states. SCAP (preferred order I_plate, I_bead_x, I_bead_z, C_tendon, C_muscle) gives I_body
and I_pin_x derivative causality: the rigid loop closure, which the library eliminates. The
graph's structure and its toe reaction: the docs' free-jump page.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np

from mtc_mujoco.bondgraph import BondGraph, LinearC, LinearI, Symbolic
from mtc_mujoco.bondgraph.elements import Element
from mtc_mujoco.bondgraph.simulation import outputs_over_samples
from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.energy import cumulative_trapezoid
from mtc_mujoco.core.geometry import (
    FreeStart,
    free_start,
    jump_summary,
    plate_inertia_about_toe_kg_m2,
)
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.takeoff import Takeoff, find_takeoff
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.engines.graphs.paper_graphs import muscle_source
from mtc_mujoco.engines.graphs.takeoff_ivp import Rhs, integrate_to_takeoff

PREFERRED_ORDER = ["I_plate", "I_bead_x", "I_bead_z", "C_tendon", "C_muscle"]


class _Lines:
    """Direction cosines of the tendon and muscle lines from the states (memoised per dict)."""

    def __init__(self, params: Parameters) -> None:
        self.params = params
        self._key: tuple[float, float, float] | None = None  # None matches no states
        self._value = (0.0, 0.0, 0.0, 0.0)

    def __call__(self, s: dict[str, float]) -> tuple[float, float, float, float]:
        theta, jx, jz = s["foot_angle"], s["junction_x"], s["junction_z"]
        key = (theta, jx, jz)
        if key != self._key:
            p = self.params
            cx, cz = -p.toe_to_heel_m * math.cos(theta), p.toe_to_heel_m * math.sin(theta)
            kx, kz = -p.toe_to_heel_m, p.shank_length_m + p.toe_to_ankle_m * math.sin(theta)
            tx, tz = jx - cx, jz - cz
            lt = math.hypot(tx, tz)
            mx, mz = kx - jx, kz - jz
            lm = math.hypot(mx, mz)
            self._key, self._value = key, (tx / lt, tz / lt, mx / lm, mz / lm)
        return self._value


def _lines_symbolic(s: dict[str, Any], p: dict[str, Any]) -> tuple[Any, Any, Any, Any]:
    """`_Lines` in sympy: (u_tx, u_tz, u_mx, u_mz) of the states' symbols ``s``."""
    import sympy as sp  # only the compiled path builds the symbolic forms

    theta, jx, jz = s["foot_angle"], s["junction_x"], s["junction_z"]
    cx, cz = -p["l2"] * sp.cos(theta), p["l2"] * sp.sin(theta)
    kx, kz = -p["l2"], p["L_shank"] + p["l1"] * sp.sin(theta)
    tx, tz = jx - cx, jz - cz
    lt = sp.sqrt(tx**2 + tz**2)
    mx, mz = kx - jx, kz - jz
    lm = sp.sqrt(mx**2 + mz**2)
    return tx / lt, tz / lt, mx / lm, mz / lm


def _symbolic_moduli(params: Parameters) -> dict[str, Symbolic]:
    """The symbolic form of every MTF modulus of `build` (the same formulas, in sympy), with the
    geometry's three lengths as parameters."""
    import sympy as sp

    geometry = {
        "l1": params.toe_to_ankle_m,
        "l2": params.toe_to_heel_m,
        "L_shank": params.shank_length_m,
    }

    def heel(s: dict[str, Any], p: dict[str, Any]) -> Any:  # sympy: untyped
        utx, utz, _, _ = _lines_symbolic(s, p)
        th = s["foot_angle"]
        return -p["l2"] * (utx * sp.sin(th) + utz * sp.cos(th))

    forms = {
        "MTF_ankle_z": lambda s, p: p["l1"] * sp.cos(s["foot_angle"]),
        "MTF_ankle_x": lambda s, p: p["l1"] * sp.sin(s["foot_angle"]),
        "MTF_heel": heel,
        "MTF_tendon_x": lambda s, p: _lines_symbolic(s, p)[0],
        "MTF_tendon_z": lambda s, p: _lines_symbolic(s, p)[1],
        "MTF_muscle_x": lambda s, p: _lines_symbolic(s, p)[2],
        "MTF_muscle_z": lambda s, p: _lines_symbolic(s, p)[3],
        "MTF_knee": lambda s, p: -_lines_symbolic(s, p)[3],
    }
    return {
        name: Symbolic((lambda f: lambda t, s, p: f(s, p))(form), geometry)
        for name, form in forms.items()
    }


def attach_plate_and_body(g: BondGraph, params: Parameters,
                          symbolic: dict[str, Symbolic] | None = None) -> tuple[Element, Element]:
    """The plate about the toe, the tibia with the body and the pin in its slot (the rigid loop
    closure); returns the plate's and the body's 1-junctions. ``symbolic``: the MTFs' symbolic
    moduli (`_symbolic_moduli`), for the compiled path."""
    l1 = params.toe_to_ankle_m
    symbolic = symbolic or _symbolic_moduli(params)

    # Plate about the toe.
    j_plate = g.one("J1_plate")
    i_plate = g.I("I_plate", law=LinearI(inertia_kg=plate_inertia_about_toe_kg_m2(params)))
    b_plate = g.bond(j_plate, i_plate, name="b_plate")
    g.displacement("foot_angle", bond=b_plate)

    # Ankle: vertical (tibia and body) and horizontal (pin in the slot).
    mtf_az = g.MTF(
        "MTF_ankle_z",
        modulus=lambda t, s: l1 * math.cos(s["foot_angle"]),
        symbolic=symbolic["MTF_ankle_z"],
    )
    mtf_ax = g.MTF(
        "MTF_ankle_x",
        modulus=lambda t, s: l1 * math.sin(s["foot_angle"]),
        symbolic=symbolic["MTF_ankle_x"],
    )
    j_body = g.one("J1_body")
    j_pin = g.one("J1_pin_x")
    g.bond(j_plate, mtf_az, name="b_ankle_z_in")
    g.bond(mtf_az, j_body, name="b_ankle_z")
    g.bond(j_plate, mtf_ax, name="b_ankle_x_in")
    g.bond(mtf_ax, j_pin, name="b_ankle_x")
    g.bond(g.Se("Se_weight", effort=-params.body_weight_N), j_body, name="b_weight")
    # The ankle pin rides on the tibia vertically: its vertical inertia joins the body's on
    # J1_body (two I's on one rigid 1-junction would both be in derivative causality).
    vertical = params.body_mass_kg + params.ankle_slot_mass_kg
    g.bond(j_body, g.I("I_body", law=LinearI(inertia_kg=vertical)), name="b_body")
    g.bond(j_pin, g.I("I_pin_x", law=LinearI(inertia_kg=params.ankle_slot_mass_kg)), name="b_px")
    return j_plate, j_body


def build(params: Parameters, drive: Drive = EQUATION_ONE) -> BondGraph:
    """The free reading's bond graph (see the module docstring) under ``drive``, causality
    assigned."""
    l2 = params.toe_to_heel_m
    lines = _Lines(params)
    symbolic = _symbolic_moduli(params)
    g = BondGraph("free_reading")
    j_plate, j_body = attach_plate_and_body(g, params, symbolic)

    # Junction bead, two planar degrees of freedom.
    j_bx, j_bz = g.one("J1_bead_x"), g.one("J1_bead_z")
    b_bx = g.bond(j_bx, g.I("I_bead_x", law=LinearI(inertia_kg=params.junction_mass_kg)), "b_bx")
    b_bz = g.bond(j_bz, g.I("I_bead_z", law=LinearI(inertia_kg=params.junction_mass_kg)), "b_bz")

    # Tendon: heel to bead; its lengthening rate u_t . (v_J - v_C).
    j0_t = g.zero("J0_tendon")

    def heel_projection(t: float, s: dict[str, float]) -> float:
        utx, utz, _, _ = lines(s)
        th = s["foot_angle"]
        return -l2 * (utx * math.sin(th) + utz * math.cos(th))

    for name, src, modulus in (
        ("MTF_heel", j_plate, heel_projection),
        ("MTF_tendon_x", j_bx, lambda t, s: lines(s)[0]),
        ("MTF_tendon_z", j_bz, lambda t, s: lines(s)[1]),
    ):
        mtf = g.MTF(name, modulus=modulus, symbolic=symbolic[name])
        g.bond(src, mtf, name=f"b_{name}_in")
        g.bond(mtf, j0_t, name=f"b_{name}")
    g.bond(j0_t, g.C("C_tendon", law=tendon_law(params)), name="b_tendon")

    # Muscle: bead to knee; its shortening speed u_m . (v_J - v_K), v_K = (0, v_h).
    j0_m = g.zero("J0_muscle")
    for name, src, modulus in (
        ("MTF_muscle_x", j_bx, lambda t, s: lines(s)[2]),
        ("MTF_muscle_z", j_bz, lambda t, s: lines(s)[3]),
        ("MTF_knee", j_body, lambda t, s: -lines(s)[3]),
    ):
        mtf = g.MTF(name, modulus=modulus, symbolic=symbolic[name])
        g.bond(src, mtf, name=f"b_{name}_in")
        g.bond(mtf, j0_m, name=f"b_{name}")
    j1_m = g.one("J1_muscle")
    g.bond(j0_m, j1_m, name="b_muscle")
    g.bond(muscle_source(g, params, drive), j1_m, "b_ce")
    c_muscle = g.C("C_muscle", law=LinearC(compliance_m_per_N=params.muscle_compliance_m_per_N))
    g.bond(j1_m, c_muscle, name="b_parallel_spring")

    g.displacement("junction_x", bond=b_bx)
    g.displacement("junction_z", bond=b_bz)
    g.assign_causality(preferred_order=PREFERRED_ORDER)
    return g


def initial_states(params: Parameters, start: FreeStart,
                   drive: Drive = EQUATION_ONE) -> dict[str, float]:
    """The graph's integral states at t = 0 from the shared start (MuJoCo's keyframe); the
    muscle spring's rest length is the ``drive``'s."""
    m_bead = params.junction_mass_kg
    vx, vz = start.junction_velocity_xz_m_per_s
    return {
        "p_I_plate": plate_inertia_about_toe_kg_m2(params) * start.foot_rate_rad_per_s,
        "p_I_bead_x": m_bead * vx,
        "p_I_bead_z": m_bead * vz,
        "q_C_tendon": start.tendon_elongation_m,
        "q_C_muscle": float(drive.muscle_rest_length_m(params) - start.muscle_length_m),
        "foot_angle": start.foot_angle_rad,
        "junction_x": start.junction_xz_m[0],
        "junction_z": start.junction_xz_m[1],
    }


def _reaction(params: Parameters, theta: Real, jx: Real, jz: Real,
              v: Mapping[str, Real]) -> tuple[Real, Real]:
    """The toe reaction (plate's vertical balance) and the tendon's length, on arrays or floats.

    m a_com,z = R + (-F_ankle,z) + T u_tz, where F_ankle,z is the force the plate exerts up on
    the tibia (the effort on b_ankle_z).
    """
    l2 = params.toe_to_heel_m
    omega = v["f_I_plate"]
    alpha = v["e_I_plate"] / plate_inertia_about_toe_kg_m2(params)
    cx, cz = -l2 * np.cos(theta), l2 * np.sin(theta)
    tz = jz - cz
    tendon_length = np.hypot(jx - cx, tz)
    a_com_z = 0.5 * l2 * (np.cos(theta) * alpha - np.sin(theta) * omega**2)
    reaction = params.foot_mass_kg * a_com_z + v["e_b_ankle_z"] - v["e_C_tendon"] * tz / (
        tendon_length
    )
    return reaction, tendon_length


def _columns(params: Parameters, names: list[str], t: np.ndarray, x: np.ndarray,
             v: dict[str, np.ndarray], drive: Drive = EQUATION_ONE) -> dict[str, Real]:
    """The schema's columns (and the energy terms) over all samples: states ``x`` (n_states x
    n_samples) and the graph's variables ``v`` (arrays over the samples)."""
    s = dict(zip(names, x, strict=True))
    l1 = params.toe_to_ankle_m
    theta = s["foot_angle"]
    reaction, tendon_length = _reaction(params, theta, s["junction_x"], s["junction_z"], v)
    omega, tension = v["f_I_plate"], v["e_C_tendon"]
    body_velocity, slot_rate = v["f_b_ankle_z"], v["f_b_ankle_x"]
    m_pin, m_bead = params.ankle_slot_mass_kg, params.junction_mass_kg
    kinetic = (
        0.5 * plate_inertia_about_toe_kg_m2(params) * omega**2
        + 0.5 * (params.body_mass_kg + m_pin) * body_velocity**2
        + 0.5 * m_pin * slot_rate**2
        + 0.5 * m_bead * (v["f_I_bead_x"] ** 2 + v["f_I_bead_z"] ** 2)
    )
    q_muscle = s["q_C_muscle"]
    return {
        "time_s": t,
        "muscle_force_N": drive.force_N(params, t),
        "tendon_force_N": tension,
        "tendon_elongation_m": s["q_C_tendon"],
        "tendon_velocity_m_per_s": v["f_C_tendon"],
        "tendon_power_W": tension * v["f_C_tendon"],
        "toe_reaction_force_N": reaction,
        "toe_moment_Nm": np.zeros_like(t),  # a free hinge passes no moment about its axis
        "body_height_m": l1 * np.sin(theta),
        "foot_angle_rad": theta,
        "body_velocity_m_per_s": body_velocity,
        "muscle_shortening_speed_m_per_s": v["f_b_ce"],
        "muscle_tension_N": -v["e_b_muscle"],
        "kinetic_energy_J": kinetic,
        "gravity_energy_J": params.body_weight_N * l1 * np.sin(theta),
        "tendon_energy_J": tendon_law(params).energy(s["q_C_tendon"]),
        "muscle_spring_energy_J": 0.5 * params.muscle_stiffness_N_per_m * q_muscle**2,
        # The C's integrated elongation against the geometry's |J - C| - L0 (integration drift).
        "tendon_geometry_error_m": tendon_length - params.tendon_slack_length_m - s["q_C_tendon"],
    }


_EVENT_VARIABLES = ["f_I_plate", "e_I_plate", "e_C_tendon", "e_b_ankle_z"]


_Variables: TypeAlias = Callable[[float, np.ndarray], Mapping[str, float]]
_Outputs: TypeAlias = Callable[[np.ndarray, np.ndarray], dict[str, np.ndarray]]


def _system(params: Parameters, compiled: bool,
            drive: Drive = EQUATION_ONE) -> tuple[BondGraph, Rhs, list[str], _Variables, _Outputs]:
    """(graph, rhs, state names, event variables (t, x) -> dict, all variables over samples)."""
    g = build(params, drive)
    # The tendon's finite-difference scale follows its stretch (nanometres for a stiff tendon).
    scales = {"q_C_tendon": float(drive.start_elongation_m(params))}
    if compiled:
        system = g.compile_symbolic(scales)
        return g, system.rhs, system.state_names, system.evaluator(_EVENT_VARIABLES), (
            system.outputs
        )
    numeric = g.compile(scales)

    def outputs(t: np.ndarray, x: np.ndarray) -> dict[str, np.ndarray]:
        return outputs_over_samples(numeric, t, x)

    return g, numeric.rhs, numeric.state_names, numeric.variables, outputs


@dataclass(frozen=True)
class _System:
    """The (rhs, state names) pair `integrate_to_takeoff` reads, for the compiled path."""

    rhs: Rhs
    state_names: list[str]


def solve(
    params: Parameters,
    times: np.ndarray,
    start: FreeStart | None = None,
    compiled: bool = True,
    drive: Drive = EQUATION_ONE,
) -> tuple[dict[str, np.ndarray], Takeoff, BondGraph]:
    """Integrate the free graph on `times` under ``drive`` until take-off; return (time series,
    takeoff, graph).

    See `integrate_to_takeoff` for where the series ends. ``compiled`` (default): the generated
    code of the symbolic state equations; False: the numeric engine.
    """
    start = start or free_start(params, drive)
    g, rhs, names, event_variables, outputs = _system(params, compiled, drive)
    i_theta, i_jx, i_jz = (names.index(n) for n in ("foot_angle", "junction_x", "junction_z"))

    def columns(t: float, x: np.ndarray) -> dict[str, Real]:
        reaction, _ = _reaction(params, x[i_theta], x[i_jx], x[i_jz], event_variables(t, x))
        return {"toe_reaction_force_N": reaction, "foot_angle_rad": x[i_theta]}

    samples_t, samples_x, t_event = integrate_to_takeoff(
        params, _System(rhs, names), initial_states(params, start, drive), times, columns,
        float(drive.start_elongation_m(params)),
    )
    times_s, states = np.asarray(samples_t, dtype=float), np.column_stack(samples_x)
    columns_out = _columns(params, names, times_s, states, outputs(times_s, states), drive)
    ts = {key: np.asarray(col, dtype=float) for key, col in columns_out.items()}
    ts["muscle_work_J"] = cumulative_trapezoid(
        ts["muscle_force_N"] * ts["muscle_shortening_speed_m_per_s"], ts["time_s"]
    )
    takeoff = find_takeoff(params, ts["time_s"], ts["toe_reaction_force_N"], ts["foot_angle_rad"])
    if takeoff.index is not None:
        ts = {key: col[: takeoff.index + 1] for key, col in ts.items()}
        takeoff.event_time_s = t_event
    return ts, takeoff, g


def run(params: Parameters, times: np.ndarray, compiled: bool = True,
        drive: Drive = EQUATION_ONE
        ) -> tuple[dict[str, np.ndarray], dict[str, float | str | None], BondGraph]:
    """`solve` under ``drive``, plus the summary entries of the jump: (time series, summary,
    graph)."""
    start = free_start(params, drive)
    ts, takeoff, g = solve(params, times, start, compiled, drive)
    summary = jump_summary(params, ts, takeoff, drive)
    summary["loop_drift_max_m"] = float(np.max(np.abs(ts["tendon_geometry_error_m"])))
    return ts, summary, g


__all__ = ["Takeoff", "build", "initial_states", "run", "solve"]
