"""The Hill muscle's activation: the modes, the excitation u(t) of each, the start activation,
the first-order activation dynamics and the minimum activation.

Modes (`Parameters.hill_activation`, `HILL_ACTIVATIONS`): "derived", a(t) derived from Eq. 1 and
used as the activation itself; "dynamics", that a(t) as the excitation of the first-order
dynamics; "excitation", a step excitation (or an ``excitation_1`` drive table) through the
dynamics; "maximal", u = 1 from t = 0. Every mode starts from the holding activation a0
(`HillMuscle.holding_activation`), the isometric start both engines share. The excitation is
floored at the minimum activation a_min (`hill_minimum_activation`, default OpenSim's 0.01), so
the activation never falls below it in either engine and the bond graph's conductance form
v_f = v_max FV^-1(F_CE / (a F_max FL)) stays defined.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.choices import HILL_ACTIVATIONS, HillActivation  # (the module docstring)
from mtc_mujoco.core.errors import ArgumentError

# The modes driven through the first-order activation dynamics (MuJoCo's dyntype "muscle",
# one actuator state): ctrl is an excitation, the activation a state.
EXCITATION_MODES = ("dynamics", "excitation", "maximal")
# OpenSim 4.6's Millard2012EquilibriumMuscle and Thelen2003Muscle: property minimum_activation,
# default 0.01 (read from the installed package).
OPENSIM_MINIMUM_ACTIVATION = 0.01
# How far past the window's end [s] `activation_dynamics` integrates by default, so that a read
# at a grid time rounded past the end stays inside the solution.
DYNAMICS_MARGIN_S = 1e-3

__all__ = ["DYNAMICS_MARGIN_S", "EXCITATION_MODES", "FLOAT_MATH", "HILL_ACTIVATIONS",
           "OPENSIM_MINIMUM_ACTIVATION", "HillActivation", "RateMath", "activation_dynamics",
           "activation_rate", "activation_rate_of", "check_excitation_fields", "check_holding",
           "excitation_function", "floored_excitation", "peak_activation"]

TimeFunction = Callable[[npt.ArrayLike], Real]


class ActivationFields(Protocol):
    """The Parameters fields the activation reads (a protocol: no Parameters import here)."""

    @property
    def hill_activation(self) -> str:
        """The mode (module docstring)."""

    @property
    def hill_activation_time_constant_s(self) -> float:
        """tau_act [s]."""

    @property
    def hill_deactivation_time_constant_s(self) -> float:
        """tau_deact [s]."""

    @property
    def hill_minimum_activation(self) -> float:
        """a_min, the excitation's floor."""

    @property
    def hill_excitation(self) -> float:
        """u from the onset on (mode excitation)."""

    @property
    def hill_excitation_initial(self) -> float:
        """u before the onset (mode excitation)."""

    @property
    def hill_excitation_onset_s(self) -> float:
        """The onset [s] (mode excitation)."""


class RateMath(Protocol):
    """The three operations `activation_rate_of` needs, from any math module (plain floats,
    numpy arrays, CasADi expressions)."""

    def fmin(self, x: Any, y: Any) -> Any:
        """The smaller of x and y."""

    def fmax(self, x: Any, y: Any) -> Any:
        """The larger of x and y."""

    def where(self, condition: Any, if_true: Any, if_false: Any) -> Any:
        """if_true where condition holds, else if_false."""


class _FloatMath:
    """`RateMath` on plain floats (Python's min, max and conditional)."""

    @staticmethod
    def fmin(x: float, y: float) -> float:
        """min(x, y)."""
        return min(x, y)

    @staticmethod
    def fmax(x: float, y: float) -> float:
        """max(x, y)."""
        return max(x, y)

    @staticmethod
    def where(condition: bool, if_true: float, if_false: float) -> float:
        """if_true if condition else if_false."""
        return if_true if condition else if_false


FLOAT_MATH = _FloatMath()


def activation_rate_of(
    xp: RateMath, excitation: Any, activation: Any, tau_act_s: float, tau_deact_s: float,
    switch_width: float = 0.0,
) -> Any:
    """`activation_rate` in the operations of a math module ``xp`` (`RateMath`): the one form
    of the activation dynamics that the forward engines (plain floats) and the optimal control
    (CasADi expressions, `studies.optimal.solve`) evaluate [1/s].

    switch_width 0 (the engines): tau switches from deactivation to activation at u = a.
    switch_width w > 0: MuJoCo's smoothed switch (mju_muscleDynamics with dynprm[2] = w,
    "tausmooth"): tau = tau_d + (tau_a - tau_d) s((u - a) / w + 1/2), s the quintic smoothstep
    x^3 (6 x^2 - 15 x + 10) on [0, 1], twice differentiable, so that a Newton-type solver meets
    no kink where the activation follows a constant excitation (u = a)."""
    u = xp.fmin(xp.fmax(excitation, 0.0), 1.0)
    a = xp.fmin(xp.fmax(activation, 0.0), 1.0)
    tau_up, tau_down = tau_act_s * (0.5 + 1.5 * a), tau_deact_s / (0.5 + 1.5 * a)
    if switch_width > 0.0:
        x = xp.fmin(xp.fmax((u - a) / switch_width + 0.5, 0.0), 1.0)
        tau = tau_down + (tau_up - tau_down) * x * x * x * (3.0 * x * (2.0 * x - 5.0) + 10.0)
    else:
        tau = xp.where(u - a > 0.0, tau_up, tau_down)
    return (u - activation) / tau


def activation_rate(
    excitation: float, activation: float, tau_act_s: float, tau_deact_s: float
) -> float:
    """MuJoCo's dyntype "muscle" (mju_muscleDynamics): da/dt = (u - a) / tau [1/s].

    u is clipped to [0, 1]; tau = tau_act (0.5 + 1.5 a) when u > a, else tau_deact / (0.5 + 1.5 a)
    with a clipped to [0, 1] (Millard et al. 2013's form of Thelen 2003 / He et al. 1991).
    """
    return float(activation_rate_of(FLOAT_MATH, float(excitation), float(activation),
                                    tau_act_s, tau_deact_s))


def excitation_function(params: ActivationFields, derived: TimeFunction) -> TimeFunction:
    """u(t) of an excitation mode, floored at a_min and capped at 1 (dimensionless).

    ``derived`` is Eq. 1's derived activation a(t) (the "dynamics" mode's excitation).
    """
    mode = params.hill_activation
    floor = params.hill_minimum_activation
    if mode not in EXCITATION_MODES:
        raise ValueError(f"hill_activation {mode!r} has no excitation; it is the activation")

    def excitation(t: npt.ArrayLike) -> Real:
        t = np.asarray(t, dtype=float)
        if mode == "dynamics":
            u = np.asarray(derived(t), dtype=float)
        elif mode == "maximal":
            u = np.ones_like(t)
        else:  # "excitation": a step (a drive's excitation table: `core.drive.TableDrive`)
            u = np.where(t < params.hill_excitation_onset_s, params.hill_excitation_initial,
                         params.hill_excitation)
        out = np.clip(u, floor, 1.0)
        return out[()] if out.ndim == 0 else out

    return excitation


def floored_excitation(params: ActivationFields, u: npt.ArrayLike) -> Real:
    """An excitation ``u`` (dimensionless) floored at a_min and capped at 1, as every
    excitation mode's (`excitation_function`)."""
    out = np.clip(np.asarray(u, dtype=float), params.hill_minimum_activation, 1.0)
    return out[()] if out.ndim == 0 else out


def peak_activation(params: ActivationFields, derived_peak: float) -> float:
    """The largest activation a run of these parameters reaches (dimensionless): the largest
    excitation of an excitation mode (the dynamics never overshoot it), or, for "derived" and
    "dynamics", ``derived_peak``, the derived activation at Eq. 1's peak."""
    mode = params.hill_activation
    if mode == "maximal":
        return 1.0
    if mode == "excitation":
        levels = [params.hill_excitation]
        if params.hill_excitation_onset_s > 0.0:
            levels.append(params.hill_excitation_initial)
        return float(np.clip(max(levels), params.hill_minimum_activation, 1.0))
    return float(derived_peak)


def breakpoints(params: ActivationFields, t_final_s: float) -> tuple[float, ...]:
    """Times [s] inside (0, t_final_s) where the excitation jumps (the onset of a step)."""
    onset = params.hill_excitation_onset_s
    if params.hill_activation == "excitation" and 0.0 < onset < t_final_s:
        return (float(onset),)
    return ()


def activation_dynamics(
    params: ActivationFields,
    excitation: Callable[[float], Real],
    t_final_s: float,
    a0: float | None = None,
    end_s: float | None = None,
    jumps: tuple[float, ...] | None = None,
) -> TimeFunction:
    """a(t) from an excitation u(t), integrated from a(0) = a0 (default u(0)); returns a
    callable of t [s].

    The activation depends on time only, so it is solved once (dense output, rtol 1e-10; in
    pieces between the excitation's jumps, ``jumps`` [s], default the step's `breakpoints`)
    and then read by the contractile element as a function of time in the bond graph. It is
    integrated to ``end_s`` [s], default DYNAMICS_MARGIN_S past ``t_final_s`` (an excitation
    table's spline ends at its last sample: its dynamics stop there).
    """
    from scipy.integrate import solve_ivp

    tau_a = params.hill_activation_time_constant_s
    tau_d = params.hill_deactivation_time_constant_s

    def rhs(t: float, y: np.ndarray) -> list[float]:
        return [activation_rate(float(excitation(t)), y[0], tau_a, tau_d)]

    end = float(t_final_s) + DYNAMICS_MARGIN_S if end_s is None else float(end_s)
    edges = (0.0, *(breakpoints(params, end) if jumps is None else jumps), end)
    start = float(excitation(0.0)) if a0 is None else float(a0)
    pieces = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        # each piece starts just past the jump, so the solver never straddles it
        sol = solve_ivp(rhs, (lo, hi), [start], method="LSODA", dense_output=True,
                        rtol=1e-10, atol=1e-12)
        if not sol.success:
            raise RuntimeError(f"activation dynamics failed: {sol.message}")
        pieces.append(sol.sol)
        start = float(sol.y[0, -1])
    inner = np.asarray(edges[1:-1], dtype=float)

    def activation(t: npt.ArrayLike) -> Real:
        t = np.asarray(t, dtype=float)
        which = np.searchsorted(inner, t, side="right")
        value = np.empty(t.shape)
        for k, piece in enumerate(pieces):
            mask = which == k
            if np.any(mask):
                value[mask] = piece(t[mask])[0]
        return value[()] if value.ndim == 0 else value

    return activation


def check_excitation_fields(params: ActivationFields) -> None:
    """Refuse an excitation field outside its range (ArgumentError naming it)."""
    for name in ("hill_minimum_activation", "hill_excitation", "hill_excitation_initial"):
        value = getattr(params, name)
        if not 0.0 <= value <= 1.0:
            raise ArgumentError(f"{name} must lie in [0, 1], got {value!r}")
    if params.hill_minimum_activation <= 0.0:
        raise ArgumentError(
            "hill_minimum_activation must be > 0: the contractile element's conductance form "
            "needs an isometric force a F_max FL > 0"
        )
    if params.hill_excitation_onset_s < 0.0:
        raise ArgumentError(
            f"hill_excitation_onset_s must be >= 0, got {params.hill_excitation_onset_s!r}"
        )


def check_holding(params: ActivationFields, holding: float) -> None:
    """Refuse a start the mode cannot hold: the holding activation a0 (at which the muscle
    holds F(0)) must lie in [a_min, 1] for the excitation modes (ArgumentError with the fix)."""
    if params.hill_activation not in EXCITATION_MODES:
        return
    if holding > 1.0:
        raise ArgumentError(
            f"the start force F(0) = force_offset_N needs activation {holding:.3g} > 1 of this "
            "Hill muscle; lower force_offset_N or raise hill_max_isometric_force_N"
        )
    if holding < params.hill_minimum_activation:
        raise ArgumentError(
            f"the start force F(0) = force_offset_N needs activation {holding:.3g}, below "
            f"hill_minimum_activation {params.hill_minimum_activation:g}; raise force_offset_N "
            "or lower hill_minimum_activation"
        )
