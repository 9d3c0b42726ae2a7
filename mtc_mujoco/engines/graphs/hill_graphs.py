"""The Hill muscle in the bond graphs: the contractile element as a modulated nonlinear R (MR).

The muscle replaces Eq. 1's Se and the parallel spring of the paper's graphs (muscle_model =
"hill"); the curves are `mtc_mujoco.core.muscle_law`'s, the set `hill_curves` names.

    J0 (tendon force T) --> TF_pennation (cos alpha) --> J1_fibre (fibre velocity v_f)
                               J1_fibre --> MR_contractile: v_f = flow(F_CE, t, x)
                               J1_fibre --> C_passive: F_PE = F_max FP(q / l_opt)

Rigid pennation (the TF), contractile and passive elements in parallel, C_passive's displacement
the fibre length. The MR is in conductance form, v_f = v_max FV^-1(F_CE / (a(t) F_max FL(l_f))):
with the junction massless this keeps the system non-stiff, so the library's explicit integrator
serves. In the free graph the muscle-tendon unit is one straight heel-knee line driven through
MTFs, the rest `mtc_mujoco.engines.graphs.free_graph`'s. The docs' Hill-muscle page says more.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import numpy.typing as npt

from mtc_mujoco.bondgraph import BondGraph
from mtc_mujoco.bondgraph.elements import Element
from mtc_mujoco.bondgraph.simulation import CompiledSystem
from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.energy import cumulative_trapezoid
from mtc_mujoco.core.errors import SimulationDiverged
from mtc_mujoco.core.geometry import free_start, jump_summary, plate_inertia_about_toe_kg_m2
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.takeoff import find_takeoff
from mtc_mujoco.core.tendon_law import tendon_law

# The massless junction past MuJoCo's eccentric plateau: where the tendon asks the contractile
# element for at least fvmax times its isometric force, FV is flat (V >= fvmax - 1) and no fibre
# velocity holds the force; the fibres give way, in the massless limit at whatever rate keeps
# the force at the plateau. The graph follows that limit through a steep continuation of FV,
# FV = fvmax + SLIP_SLOPE (V - (fvmax - 1)): the fibres lengthen at V = fvmax - 1 + (f -
# fvmax) / SLIP_SLOPE. Ten times steeper (0.001) changes Kawakami's CM peak force by 1e-5
# (docs/model/hill-muscle.md), so the result is the limit's, not the slope's; MuJoCo's bead
# mass regularises the same limit its own way. Nothing below the plateau changes.
SLIP_SLOPE = 0.01


class ContractileLaw:
    """MR law of the contractile element: flow(F_CE, t, s) = v_f, effort(v_f, t, s) = F_CE.

    ``s["q_C_passive"]`` is the fibre length [m]; activation a(t) from `activation`. Past
    MuJoCo's eccentric plateau the fibres give way (`SLIP_SLOPE`).
    """

    def __init__(self, muscle: muscle_law.HillMuscle, activation: muscle_law.TimeFunction
                 ) -> None:
        self.muscle, self.activation = muscle, activation

    def _plateau(self, t: float, states: dict[str, float]) -> float | None:
        """The force at MuJoCo's eccentric plateau, fvmax a F_max FL [N] (None: De Groote's
        curves, whose FV has no plateau, or no isometric force)."""
        m = self.muscle
        if m.degroote:
            return None
        isometric = float(self.activation(t)) * m.F_max_N * float(m.fl(states["q_C_passive"]))
        return m.fvmax * isometric if isometric > 0.0 else None

    def flow(self, force_N: float, t: float, states: dict[str, float]) -> Real:
        """Fibre velocity [m/s] at contractile force ``force_N`` [N], time ``t`` [s], ``states``.

        At or past the eccentric plateau, the slip continuation (`SLIP_SLOPE`). The conductance
        form has no value where the isometric force a F_max FL is zero (the activation is
        floored at hill_minimum_activation in the excitation modes, so only FL, fibres outside
        (lmin, lmax), can take it there); FloatingPointError naming t."""
        plateau = self._plateau(t, states)
        if plateau is not None and force_N >= plateau:
            m = self.muscle
            over = (float(force_N) / plateau - 1.0) * m.fvmax
            return m.v_max_m_per_s * ((m.fvmax - 1.0) + over / SLIP_SLOPE)
        try:
            return self.muscle.fibre_velocity_m_per_s(
                force_N, float(self.activation(t)), states["q_C_passive"]
            )
        except FloatingPointError as error:
            raise FloatingPointError(f"at t = {float(t):.4f} s {error}") from None

    def effort(self, velocity_m_per_s: float, t: float, states: dict[str, float]) -> float:
        """Contractile force [N] at fibre velocity [m/s], time ``t`` [s] and the states (past
        the plateau's velocity, the slip continuation, `SLIP_SLOPE`)."""
        m = self.muscle
        plateau = self._plateau(t, states)
        past = float(velocity_m_per_s) / m.v_max_m_per_s - (m.fvmax - 1.0)
        if plateau is not None and past > 0.0:
            return plateau * (1.0 + SLIP_SLOPE * past / m.fvmax)
        return float(
            m.contractile_force_N(float(self.activation(t)), states["q_C_passive"],
                                  velocity_m_per_s)
        )


class PassiveLaw:
    """C law of the parallel passive element; q is the fibre length [m]."""

    def __init__(self, muscle: muscle_law.HillMuscle) -> None:
        self.muscle = muscle

    def effort(self, q: float) -> float:
        """Passive force [N] at fibre length ``q`` [m]."""
        return float(self.muscle.passive_force_N(q))

    def energy(self, q: float) -> float:
        """Strain energy [J] of the passive element at fibre length ``q`` [m]."""
        return float(self.muscle.passive_energy_J(q))


def attach_muscle(g: BondGraph, params: Parameters, j0: Element, duration_s: float,
                  sign: float = 1.0, drive: Drive = EQUATION_ONE
                  ) -> tuple[muscle_law.HillMuscle, muscle_law.TimeFunction]:
    """The Hill muscle on the 0-junction j0 whose bond out to it carries the line's lengthening
    rate times `sign` (sign -1 where j0's effort is minus the tension), activated by
    ``drive`` (`Drive.activation_function`)."""
    muscle = muscle_law.HillMuscle(params)
    tf = g.TF("TF_pennation", modulus=sign * muscle.cos_alpha)
    j1 = g.one("J1_fibre")  # common flow: the fibre's lengthening velocity
    g.bond(j0, tf, name="b_muscle_line")
    g.bond(tf, j1, name="b_fibre")
    activation = drive.activation_function(params, duration_s)
    g.bond(j1, g.MR("MR_contractile", law=ContractileLaw(muscle, activation)), name="b_ce")
    g.bond(j1, g.C("C_passive", law=PassiveLaw(muscle)), name="b_passive")
    return muscle, activation


def build_paper(params: Parameters, pivot: str, duration_s: float,
                drive: Drive = EQUATION_ONE
                ) -> tuple[BondGraph, tuple[muscle_law.HillMuscle, muscle_law.TimeFunction]]:
    """The toe- or ankle-pivot graph of `paper_graphs` with the Hill muscle."""
    from mtc_mujoco.engines.graphs import paper_graphs
    g = BondGraph(f"{pivot}_pivot_hill")
    j0 = g.zero("J0_mtc")  # common effort: the muscle-tendon force T
    g.bond(j0, g.C("C_tendon", law=tendon_law(params)), name="b_tendon")
    muscle = attach_muscle(g, params, j0, duration_s, drive=drive)
    order = paper_graphs.attach_lever(g, params, pivot, j0)
    g.assign_causality(preferred_order=order + ["C_passive"])
    return g, muscle


def hill_columns(params: Parameters, muscle: muscle_law.HillMuscle,
                 activation: muscle_law.TimeFunction, t: np.ndarray, fibre_length: np.ndarray,
                 fibre_velocity: np.ndarray, force_ce: np.ndarray,
                 x: np.ndarray) -> dict[str, np.ndarray]:
    """The Hill columns of the time series (every engine hands in the same arrays)."""
    a = np.asarray(activation(t), dtype=float) * np.ones_like(t)
    return {
        "fibre_length_m": fibre_length,
        "fibre_velocity_m_per_s": fibre_velocity,
        "contractile_force_N": force_ce,
        "activation": a,
        "muscle_tendon_length_m": params.tendon_slack_length_m
        + x
        + belly_length_m(muscle, fibre_length),
        # power delivered by the contractile element (positive while it shortens)
        "contractile_power_W": -force_ce * fibre_velocity,
    }


def belly_length_m(muscle: muscle_law.HillMuscle, fibre_length_m: npt.ArrayLike) -> Real:
    """The muscle's length along the line: l_start cos(alpha) at the start, then changing by
    the fibre's change / cos(alpha) (rigid pennation: v_line = v_f / cos(alpha))."""
    l0 = muscle.start_fibre_length_m
    return l0 * muscle.cos_alpha + (np.asarray(fibre_length_m) - l0) / muscle.cos_alpha


def no_solution(error: FloatingPointError) -> SimulationDiverged:
    """The run's failure when the contractile element's conductance form has no value (no
    isometric force: fibres outside the active range)."""
    return SimulationDiverged(
        f"the Hill muscle's contractile element cannot carry the tendon's force {error}: the "
        "bond graph's massless junction has no fibre velocity there; keep the fibres inside "
        "(hill_lmin, hill_lmax), or run <engine> mujoco, whose junction bead moves freely"
    )


def solve_paper(params: Parameters, times: np.ndarray, pivot: str = "toe",
                drive: Drive = EQUATION_ONE) -> tuple[dict[str, np.ndarray], BondGraph]:
    """Integrate a paper graph with the Hill muscle from the isometric start at F(0)."""
    g, (muscle, activation) = build_paper(params, pivot, float(times[-1]), drive)
    x0_m = drive.start_elongation_m(params)
    try:
        sim = g.simulate(
            float(times[-1]),
            x0={"q_C_tendon": x0_m, "q_C_passive": muscle.start_fibre_length_m},
            t_eval=times,
            atol={"q_C_tendon": min(1e-12, 1e-10 * x0_m)},
            scales={"q_C_tendon": x0_m, "q_C_passive": muscle.start_fibre_length_m},
        )
    except FloatingPointError as error:
        raise no_solution(error) from None
    v = sim.values
    from mtc_mujoco.engines.graphs import paper_graphs
    # the muscle's line force equals the tendon's (massless junction node)
    ts = paper_graphs.lever_timeseries(params, sim, pivot, v["e_C_tendon"])
    ts.update(
        hill_columns(
            params,
            muscle,
            activation,
            sim.t,
            v["q_C_passive"],
            v["f_MR_contractile"],
            v["e_MR_contractile"],
            v["q_C_tendon"],
        )
    )
    return ts, g


# --- the free reading, junction massless -------------------------------------------------------
def _line(params: Parameters, theta: float) -> tuple[float, float, float]:
    """Unit vector heel -> knee and the heel-knee distance at plate angle theta."""
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    cx, cz = -l2 * math.cos(theta), l2 * math.sin(theta)
    kx, kz = -l2, params.shank_length_m + l1 * math.sin(theta)
    dx, dz = kx - cx, kz - cz
    d = math.hypot(dx, dz)
    return dx / d, dz / d, d


def build_free(params: Parameters, duration_s: float, drive: Drive = EQUATION_ONE
               ) -> tuple[BondGraph, tuple[muscle_law.HillMuscle, muscle_law.TimeFunction]]:
    """The free graph with a massless junction and the Hill muscle (see the module docstring)."""
    from mtc_mujoco.engines.graphs import free_graph
    l2 = params.toe_to_heel_m
    g = BondGraph("free_reading_hill")
    j_plate, j_body = free_graph.attach_plate_and_body(g, params)

    def heel_modulus(t: float, s: dict[str, float]) -> float:
        ux, uz, _ = _line(params, s["foot_angle"])
        th = s["foot_angle"]
        return -l2 * (ux * math.sin(th) + uz * math.cos(th))

    j0 = g.zero("J0_mtc")  # common effort: T; flows: the unit's lengthening rate
    for name, src, modulus in (
        ("MTF_heel", j_plate, heel_modulus),
        ("MTF_knee", j_body, lambda t, s: _line(params, s["foot_angle"])[1]),
    ):
        mtf = g.MTF(name, modulus=modulus)
        g.bond(src, mtf, name=f"b_{name}_in")
        g.bond(mtf, j0, name=f"b_{name}")
    g.bond(j0, g.C("C_tendon", law=tendon_law(params)), name="b_tendon")
    muscle = attach_muscle(g, params, j0, duration_s, drive=drive)
    g.assign_causality(preferred_order=["I_plate", "C_tendon", "C_passive"])
    return g, muscle


def _free_columns(params: Parameters, system: CompiledSystem, muscle: muscle_law.HillMuscle,
                  t: float, x: np.ndarray, drive: Drive = EQUATION_ONE) -> dict[str, float]:
    v = dict(zip(system.state_names, map(float, x), strict=True)) | system.variables(t, x)
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    theta, omega = float(v["foot_angle"]), float(v["f_I_plate"])
    alpha = float(v["e_I_plate"]) / plate_inertia_about_toe_kg_m2(params)
    tension = float(v["e_C_tendon"])
    _, utz, distance = _line(params, theta)
    a_com_z = 0.5 * l2 * (math.cos(theta) * alpha - math.sin(theta) * omega**2)
    reaction = params.foot_mass_kg * a_com_z + float(v["e_b_ankle_z"]) - tension * utz
    body_velocity, slot_rate = float(v["f_b_ankle_z"]), float(v["f_b_ankle_x"])
    m_pin = params.ankle_slot_mass_kg
    kinetic = (
        0.5 * plate_inertia_about_toe_kg_m2(params) * omega**2
        + 0.5 * (params.body_mass_kg + m_pin) * body_velocity**2
        + 0.5 * m_pin * slot_rate**2
    )
    fibre = float(v["q_C_passive"])
    tendon = float(v["q_C_tendon"])
    line_rate = float(v["f_b_muscle_line"])  # the muscle's lengthening rate along the line
    return {
        "time_s": t,
        "muscle_force_N": tension,
        "tendon_force_N": tension,
        "tendon_elongation_m": tendon,
        "tendon_velocity_m_per_s": float(v["f_C_tendon"]),
        "tendon_power_W": tension * float(v["f_C_tendon"]),
        "toe_reaction_force_N": reaction,
        "toe_moment_Nm": 0.0,
        "body_height_m": l1 * math.sin(theta),
        "foot_angle_rad": theta,
        "body_velocity_m_per_s": body_velocity,
        "muscle_shortening_speed_m_per_s": -line_rate,
        "muscle_tension_N": tension,
        "kinetic_energy_J": kinetic,
        "gravity_energy_J": params.body_weight_N * l1 * math.sin(theta),
        "tendon_energy_J": float(tendon_law(params).energy(tendon)),
        "muscle_spring_energy_J": PassiveLaw(muscle).energy(fibre),
        "fibre_length_m": fibre,
        "fibre_velocity_m_per_s": float(v["f_MR_contractile"]),
        "contractile_force_N": float(v["e_MR_contractile"]),
        # the line's geometry against the tendon and the muscle belly (integration drift)
        "tendon_geometry_error_m": distance
        - params.tendon_slack_length_m
        - tendon
        - float(belly_length_m(muscle, fibre))
        - _belly_offset(params, muscle, drive),
    }


@functools.lru_cache(maxsize=8)
def _belly_offset(params: Parameters, muscle: muscle_law.HillMuscle,
                  drive: Drive = EQUATION_ONE) -> float:
    """The free start's muscle line (heel-knee distance less slack and x0) minus the belly's
    l_start cos(alpha): the MJCF's line is longer than the muscle belly it stands for."""
    line = free_start(params, drive).muscle_length_m
    return line - muscle.start_fibre_length_m * muscle.cos_alpha


def solve_free(params: Parameters, times: np.ndarray, drive: Drive = EQUATION_ONE
               ) -> tuple[dict[str, np.ndarray], dict[str, float | str | None], BondGraph]:
    """Integrate the free Hill graph on `times` until take-off: (time series, summary, graph)."""
    from mtc_mujoco.engines.graphs.takeoff_ivp import integrate_to_takeoff
    start = free_start(params, drive)
    g, (muscle, activation) = build_free(params, float(times[-1]), drive)
    stretch = float(drive.start_elongation_m(params))
    system = g.compile(scales={"q_C_tendon": stretch})
    x0 = {
        "p_I_plate": plate_inertia_about_toe_kg_m2(params) * start.foot_rate_rad_per_s,
        "q_C_tendon": start.tendon_elongation_m,
        "q_C_passive": muscle.start_fibre_length_m,
        "foot_angle": start.foot_angle_rad,
    }
    try:
        samples_t, samples_x, t_event = integrate_to_takeoff(
            params, system, x0, times,
            lambda t, x: _free_columns(params, system, muscle, t, x, drive), stretch,
        )
    except FloatingPointError as error:
        raise no_solution(error) from None
    rows = [
        _free_columns(params, system, muscle, t, x, drive)
        for t, x in zip(samples_t, samples_x, strict=True)
    ]
    ts = {key: np.array([row[key] for row in rows]) for key in rows[0]}
    ts["activation"] = np.asarray(activation(ts["time_s"]), dtype=float)
    ts["muscle_tendon_length_m"] = (
        params.tendon_slack_length_m
        + ts["tendon_elongation_m"]
        + belly_length_m(muscle, ts["fibre_length_m"])
    )
    ts["contractile_power_W"] = -ts["contractile_force_N"] * ts["fibre_velocity_m_per_s"]
    ts["muscle_work_J"] = cumulative_trapezoid(ts["contractile_power_W"], ts["time_s"])
    takeoff = find_takeoff(params, ts["time_s"], ts["toe_reaction_force_N"], ts["foot_angle_rad"])
    if takeoff.index is not None:
        ts = {key: col[: takeoff.index + 1] for key, col in ts.items()}
        takeoff.event_time_s = t_event
    summary = jump_summary(params, ts, takeoff, drive)
    summary["loop_drift_max_m"] = float(np.max(np.abs(ts["tendon_geometry_error_m"])))
    return ts, summary, g
