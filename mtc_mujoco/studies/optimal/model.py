"""The free jump with the Hill muscle as equations that numpy and CasADi both evaluate: the
model of the optimal control (`studies.optimal.solve`).

The mechanism is the free Hill graph's (`engines.graphs.hill_graphs.build_free`): the plate
turns about the toe (angle theta, rate omega), the tibia with the body slides vertically on the
ankle pin (rigid loop closure, h = l1 sin theta), and the muscle-tendon unit is one straight line
from the heel to the knee with a massless junction (the tendon force equals the muscle's line
force, the quasi-static junction the bond graph uses). Its one mechanical degree of freedom
theta obeys Lagrange's equation with the plate's kinetic energy

    E_k = 1/2 M(theta) omega^2,  M = I_plate + (m_body + m_pin) (l1 cos theta)^2
                                   + m_pin (l1 sin theta)^2

(the body and the pin ride vertically at l1 cos theta omega, the pin along its slot at
l1 sin theta omega), the body's weight W at height l1 sin theta and the tendon force T on the
unit's length D(theta), the heel-knee distance:

    M omega' + 1/2 M'(theta) omega^2 = -W l1 cos theta - T D'(theta).

The tendon's elongation follows from the line, x = D(theta) - D(0) + x0 - (l_f - l_start) /
cos(alpha) (the belly's rigid pennation, `hill_graphs.belly_length_m`), and the fibre velocity
v_f from the implicit Hill law cos(alpha) (a F_max FL FV(v_f) + F_max FP) - T(x) = 0, which the
collocation holds at every node (no inverse force-velocity curve is needed). The toe's reaction
is the vertical balance of plate, pin and body, R = m_foot a_com,z + (m_body + m_pin) h'' + W
(the tendon's pull on heel and knee is internal to it; the plate is gravity-compensated and the
pin weightless, as in both engines).

Every function takes a math module ``xp`` (`NUMPY` or `casadi_math()`): the same Python code
gives the numbers the tests compare with the package's numpy curves and bond graph, and the
expressions IPOPT differentiates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from mtc_mujoco.core.degroote_curves import (
    DEGROOTE_ACTIVE_FL_TERMS,
    DEGROOTE_FV_D1,
    DEGROOTE_FV_D2,
    DEGROOTE_FV_D3,
    DEGROOTE_FV_D4,
    DEGROOTE_MIN_NORM_FIBRE_LENGTH,
    DEGROOTE_PASSIVE_SHAPE,
)
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.geometry import free_start, plate_inertia_about_toe_kg_m2
from mtc_mujoco.core.muscle_law import HillMuscle, fpmax_for_passive_strain
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tendon_law import (
    THELEN_TOE_CURVATURE,
    THELEN_TOE_FORCE,
    ThelenTendon,
    tendon_law,
)

# The tendon laws the model writes in a math module's operations
TENDON_LAWS = ("quadratic", "linear", "thelen")

# numpy as a math module of this model (`casadi_math` gives CasADi's)
NUMPY = SimpleNamespace(sin=np.sin, cos=np.cos, sqrt=np.sqrt, exp=np.exp, asinh=np.arcsinh,
                        where=np.where, fmin=np.minimum, fmax=np.maximum)


def casadi_math() -> SimpleNamespace:
    """CasADi as a math module of this model (if_else for the piecewise curves)."""
    import casadi as ca

    return SimpleNamespace(sin=ca.sin, cos=ca.cos, sqrt=ca.sqrt, exp=ca.exp, asinh=ca.asinh,
                           where=ca.if_else, fmin=ca.fmin, fmax=ca.fmax)


def _mujoco_fl(xp: Any, L: Any, lmin: float, lmax: float) -> Any:
    """`muscle_law.force_length` in xp's operations (nested selections, first match wins)."""
    a, b = 0.5 * (lmin + 1.0), 0.5 * (1.0 + lmax)
    x1, x2 = (L - lmin) / (a - lmin), (1.0 - L) / (1.0 - a)
    x3, x4 = (L - 1.0) / (b - 1.0), (lmax - L) / (lmax - b)
    tail = xp.where(L <= lmax, 0.5 * x4 * x4, 0.0)
    tail = xp.where(L <= b, 1.0 - 0.5 * x3 * x3, tail)
    tail = xp.where(L <= 1.0, 1.0 - 0.5 * x2 * x2, tail)
    tail = xp.where(L <= a, 0.5 * x1 * x1, tail)
    return xp.where(L < lmin, 0.0, tail)


def _mujoco_fv(xp: Any, V: Any, fvmax: float) -> Any:
    """`muscle_law.force_velocity` in xp's operations."""
    y = fvmax - 1.0
    out = xp.where(V <= y, fvmax - (y - V) ** 2 / y, fvmax)
    out = xp.where(V <= 0.0, (V + 1.0) ** 2, out)
    return xp.where(V <= -1.0, 0.0, out)


def _mujoco_fp(xp: Any, L: Any, lmax: float, fpmax: float) -> Any:
    """`muscle_law.passive_force` in xp's operations."""
    b = 0.5 * (1.0 + lmax)
    x = (L - 1.0) / (b - 1.0)
    out = xp.where(L <= b, fpmax * 0.5 * x * x, fpmax * (0.5 + x - 1.0))
    return xp.where(L <= 1.0, 0.0, out)


def _degroote_fl(xp: Any, L: Any) -> Any:
    """`degroote_curves.degroote_force_length` in xp's operations."""
    return sum(b1 * xp.exp(-0.5 * (L - b2) ** 2 / (b3 + b4 * L) ** 2)
               for b1, b2, b3, b4 in DEGROOTE_ACTIVE_FL_TERMS)


def _degroote_fv(xp: Any, V: Any) -> Any:
    """`degroote_curves.degroote_force_velocity` in xp's operations."""
    return DEGROOTE_FV_D1 * xp.asinh(DEGROOTE_FV_D2 * V + DEGROOTE_FV_D3) + DEGROOTE_FV_D4


def _degroote_fp(xp: Any, L: Any, strain: float) -> Any:
    """`degroote_curves.degroote_passive_force` in xp's operations."""
    k = DEGROOTE_PASSIVE_SHAPE
    offset = math.exp(k * (DEGROOTE_MIN_NORM_FIBRE_LENGTH - 1.0) / strain)
    return (xp.exp(k * (L - 1.0) / strain) - offset) / (math.exp(k) - offset)


def _thelen_force_N(xp: Any, x: Any, law: ThelenTendon) -> Any:
    """`tendon_law.ThelenTendon.force` in xp's operations (x >= 0) [N]."""
    k, toe_strain = THELEN_TOE_CURVATURE, law.toe_strain
    e = x / law.slack_length_m
    toe = THELEN_TOE_FORCE / math.expm1(k) * (xp.exp(k * xp.fmin(e, toe_strain) / toe_strain)
                                                - 1.0)
    line = law.linear_slope * (e - toe_strain) + THELEN_TOE_FORCE
    return law.max_force_N * xp.where(e <= toe_strain, toe, line)


@dataclass(frozen=True)
class JumpModel:
    """The free jump's equations for one `Parameters` (module docstring); SI units."""

    params: Parameters

    def __post_init__(self) -> None:
        if self.params.tendon_law not in TENDON_LAWS:
            raise ArgumentError(
                f"the optimal jump takes tendon_law {', '.join(TENDON_LAWS)}, got "
                f"{self.params.tendon_law!r}; choose one of those"
            )

    @property
    def muscle(self) -> HillMuscle:
        """The Hill muscle of the parameters."""
        return HillMuscle(self.params)

    # --- curves ---------------------------------------------------------------------------
    def fl(self, xp: Any, L: Any) -> Any:
        """Active force-length factor at normalised fibre length L."""
        m = self.muscle
        return _degroote_fl(xp, L) if m.degroote else _mujoco_fl(xp, L, m.lmin, m.lmax)

    def fv(self, xp: Any, V: Any) -> Any:
        """Force-velocity factor at normalised fibre velocity V."""
        m = self.muscle
        return _degroote_fv(xp, V) if m.degroote else _mujoco_fv(xp, V, m.fvmax)

    def fp(self, xp: Any, L: Any) -> Any:
        """Passive force factor (of F_max) at normalised fibre length L."""
        m, p = self.muscle, self.params
        if m.degroote:
            return _degroote_fp(xp, L, p.hill_passive_strain)
        return _mujoco_fp(xp, L, m.lmax, fpmax_for_passive_strain(p.hill_passive_strain, m.lmax))

    def tendon_force_N(self, xp: Any, x: Any) -> Any:
        """The tendon law's force [N] at elongation x [m] (`core.tendon_law`, tension only)."""
        p = self.params
        taut = xp.fmax(x, 0.0)
        if p.tendon_law == "quadratic":
            return p.tendon_quadratic_stiffness_N_per_m2 * taut * taut
        if p.tendon_law == "linear":
            return taut / p.tendon_compliance_m_per_N
        return _thelen_force_N(xp, taut, tendon_law(p))

    # --- geometry and mechanics -----------------------------------------------------------
    def line_length_m(self, xp: Any, theta: Any) -> Any:
        """D(theta): the heel-knee distance [m] (`core.geometry.heel`, `knee`)."""
        p = self.params
        l1, l2 = p.toe_to_ankle_m, p.toe_to_heel_m
        dx = l2 * xp.cos(theta) - l2
        dz = p.shank_length_m + (l1 - l2) * xp.sin(theta)
        return xp.sqrt(dx * dx + dz * dz)

    def line_length_rate_per_rad(self, xp: Any, theta: Any) -> Any:
        """D'(theta) [m/rad]: the unit line's direction dotted with d(knee - heel)/d theta."""
        p = self.params
        l1, l2 = p.toe_to_ankle_m, p.toe_to_heel_m
        dx = l2 * xp.cos(theta) - l2
        dz = p.shank_length_m + (l1 - l2) * xp.sin(theta)
        return (-l2 * xp.sin(theta) * dx + (l1 - l2) * xp.cos(theta) * dz) / xp.sqrt(
            dx * dx + dz * dz)

    def tendon_elongation_m(self, xp: Any, theta: Any, fibre_length_m: Any) -> Any:
        """x from the line: D(theta) - D(0) + x0 - (l_f - l_start) / cos(alpha) [m]."""
        start, m = free_start(self.params), self.muscle
        d0 = float(self.line_length_m(NUMPY, start.foot_angle_rad))
        return (self.line_length_m(xp, theta) - d0 + start.tendon_elongation_m
                - (fibre_length_m - m.start_fibre_length_m) / m.cos_alpha)

    def inertia_kg_m2(self, xp: Any, theta: Any) -> Any:
        """M(theta), the plate's effective inertia with the body and the pin [kg m^2]."""
        p = self.params
        l1 = p.toe_to_ankle_m
        body = p.body_mass_kg + p.ankle_slot_mass_kg
        return (plate_inertia_about_toe_kg_m2(p) + body * (l1 * xp.cos(theta)) ** 2
                + p.ankle_slot_mass_kg * (l1 * xp.sin(theta)) ** 2)

    def plate_acceleration(self, xp: Any, theta: Any, omega: Any, tendon_N: Any) -> Any:
        """omega' [rad/s^2] from Lagrange's equation (module docstring)."""
        p = self.params
        l1 = p.toe_to_ankle_m
        # M'(theta) = 2 l1^2 sin cos (m_pin - m_body - m_pin) = -2 m_body l1^2 sin cos
        dM = -2.0 * p.body_mass_kg * l1 * l1 * xp.sin(theta) * xp.cos(theta)
        moment = (-p.body_weight_N * l1 * xp.cos(theta)
                  - tendon_N * self.line_length_rate_per_rad(xp, theta))
        return (moment - 0.5 * dM * omega * omega) / self.inertia_kg_m2(xp, theta)

    def toe_reaction_N(self, xp: Any, theta: Any, omega: Any, alpha: Any) -> Any:
        """R = m_foot a_com,z + (m_body + m_pin) h'' + W [N] (module docstring)."""
        p = self.params
        l1, l2 = p.toe_to_ankle_m, p.toe_to_heel_m
        curvature = xp.cos(theta) * alpha - xp.sin(theta) * omega * omega
        body = p.body_mass_kg + p.ankle_slot_mass_kg
        return p.foot_mass_kg * 0.5 * l2 * curvature + body * l1 * curvature + p.body_weight_N

    def fibre_residual_N(self, xp: Any, activation: Any, fibre_length_m: Any,
                         fibre_velocity_m_per_s: Any, tendon_N: Any) -> Any:
        """cos(alpha) F_max (a FL FV + FP) - T [N]: zero where the muscle's line force carries
        the tendon's (the implicit Hill law)."""
        m = self.muscle
        L = fibre_length_m / m.l_opt_m
        V = fibre_velocity_m_per_s / m.v_max_m_per_s
        line = m.cos_alpha * m.F_max_N * (activation * self.fl(xp, L) * self.fv(xp, V)
                                          + self.fp(xp, L))
        return line - tendon_N

    def body_height_m(self, xp: Any, theta: Any) -> Any:
        """h = l1 sin theta [m]."""
        return self.params.toe_to_ankle_m * xp.sin(theta)

    def body_velocity_m_per_s(self, xp: Any, theta: Any, omega: Any) -> Any:
        """h' = l1 cos theta omega [m/s]."""
        return self.params.toe_to_ankle_m * xp.cos(theta) * omega
