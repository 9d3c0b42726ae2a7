"""The Hill-type muscle shared by every engine: curves, lumped triceps-surae values, activation.

Curves, two sets (`hill_curves`): MuJoCo's piecewise-quadratic FL(L), FV(V) and FP(L) (MuJoCo
4.0.1, engine_util_misc.c: mju_muscleGain / mju_muscleBias; `core.mujoco_curves`), the
default; and De Groote et al.'s (2016) (`core.degroote_curves`, OpenSim's
DeGrooteFregly2016Muscle). The
engines that share a set use the same curves exactly. L = l_fibre / l_opt, V = v_fibre /
(v_max l_opt) (negative when shortening). Line force: T = cos(alpha) F_max (a FL FV + FP), with
rigid pennation (the fibre velocity cos(alpha) times the line's, power-conserving; how it
compares with constant thickness: the docs' Hill-muscle page).

Parameters: the triceps surae of Rajagopal et al. (2016), IEEE Trans Biomed Eng 63:2068-2079,
model file Models/Rajagopal/Rajagopal2016.osim of github.com/opensim-org/opensim-models (right
leg): soleus, medial and lateral gastrocnemius lumped into one muscle with weights
w_i = F_i / sum F (`lumped_triceps_surae`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol, TypeAlias, TypedDict

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core.activation import (
    EXCITATION_MODES,
    ActivationFields,
    activation_dynamics,
    activation_rate,
    check_excitation_fields,
    check_holding,
    excitation_function,
    peak_activation,
)
from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.choices import HILL_CURVES  # noqa: F401 (the curve sets, named here too)
from mtc_mujoco.core.errors import ArgumentError

__all__ = ["activation_dynamics", "activation_rate"]  # the activation, from core.activation
from mtc_mujoco.core.degroote_curves import (  # noqa: F401 (the second set, named here too)
    DEGROOTE_FIBRE_DOMAIN,
    degroote_force_length,
    degroote_force_velocity,
    degroote_inverse_force_velocity,
    degroote_passive_energy,
    degroote_passive_force,
    degroote_tendon_force,
    degroote_tendon_length,
)
from mtc_mujoco.core.mujoco_curves import (  # noqa: F401 (the first set, named here too)
    MILLARD_2012_ECCENTRIC_MULTIPLIER,
    MUJOCO_LMAX,
    MUJOCO_LMIN,
    force_length,
    force_velocity,
    fpmax_for_passive_strain,
    inverse_force_velocity,
    passive_energy,
    passive_force,
)

# a(t), an activation or excitation as a function of time [s]
TimeFunction: TypeAlias = Callable[[npt.ArrayLike], Real]

# name: (max isometric force N, optimal fibre length m, tendon slack length m, pennation at
# optimal fibre length rad), from Rajagopal2016.osim.
RAJAGOPAL_2016_TRICEPS_SURAE = {
    "soleus_r": (6194.8426229508204, 0.044, 0.27675587237597599, 0.38142888),
    "gasmed_r": (3115.5147540983598, 0.051, 0.39871633262642903, 0.16568155),
    "gaslat_r": (1575.0590163934401, 0.0588, 0.376070169933794, 0.21022682),
}
# max_contraction_velocity of the model's muscles, in optimal fibre lengths per second.
RAJAGOPAL_2016_MAX_CONTRACTION_VELOCITY_PER_S = 10.0
# Millard 2012 defaults in that model: passive fibre strain 0.7 at one normalised force (its
# eccentric force-velocity multiplier, 1.4, is `mujoco_curves.MILLARD_2012_ECCENTRIC_MULTIPLIER`).
MILLARD_2012_PASSIVE_STRAIN = 0.7
# MuJoCo's <muscle> default activation and deactivation time constants (dynprm), the same as
# Thelen (2003) and the Leg39 OpenSim model: 10 ms and 40 ms.
MUJOCO_TAU_ACTIVATION_S, MUJOCO_TAU_DEACTIVATION_S = 0.01, 0.04
# MuJoCo's default operating range of normalised length (gainprm[0:2]); any range gives the same
# curves once the lengthrange is chosen from it (`lengthrange`).
MUJOCO_RANGE = (0.75, 1.05)


class LumpedMuscle(TypedDict):
    """One muscle lumped from several (`lumped_triceps_surae`), SI units."""

    F_max_N: float
    optimal_fibre_length_m: float
    tendon_slack_length_m: float
    pennation_rad: float


def lumped_triceps_surae(
    muscles: dict[str, tuple[float, float, float, float]] | None = None,
) -> LumpedMuscle:
    """One muscle from several: F_max = sum F_i; l_opt, slack and cos(alpha) force-weighted.

    The force weighting keeps sum F_i cos(alpha_i) (the force along the tendon at l_opt, full
    activation). Returns F_max_N, optimal_fibre_length_m, tendon_slack_length_m, pennation_rad.
    """
    muscles = muscles or RAJAGOPAL_2016_TRICEPS_SURAE
    forces = np.array([m[0] for m in muscles.values()])
    weights = forces / forces.sum()

    def weighted(i: int) -> float:
        return float(np.sum(weights * np.array([m[i] for m in muscles.values()])))

    cos_alpha = float(np.sum(weights * np.cos([m[3] for m in muscles.values()])))
    return {
        "F_max_N": float(forces.sum()),
        "optimal_fibre_length_m": weighted(1),
        "tendon_slack_length_m": weighted(2),
        "pennation_rad": math.acos(cos_alpha),
    }


LUMPED = lumped_triceps_surae()


# --- the muscle of one Parameters object ------------------------------------------------------
class HillFields(ActivationFields, Protocol):
    """The fields of a `Parameters` that the Hill muscle reads (a protocol: `Parameters` builds a
    `HillMuscle` itself, so this module does not import it); the activation's fields are
    those of `core.activation.ActivationFields`."""

    @property
    def hill_max_isometric_force_N(self) -> float:
        """F_max [N]."""

    @property
    def hill_optimal_fibre_length_m(self) -> float:
        """l_opt [m]."""

    @property
    def hill_max_contraction_velocity_per_s(self) -> float:
        """v_max in optimal fibre lengths per second."""

    @property
    def hill_pennation_rad(self) -> float:
        """The (rigid) pennation angle alpha [rad]."""

    @property
    def hill_lmin(self) -> float:
        """The active force-length range's lower end (normalised length)."""

    @property
    def hill_lmax(self) -> float:
        """The active force-length range's upper end (normalised length)."""

    @property
    def hill_fvmax(self) -> float:
        """The eccentric force-velocity multiplier."""

    @property
    def hill_passive_strain(self) -> float:
        """The fibre strain at one normalised passive force."""

    @property
    def hill_curves(self) -> str:
        """The curve set: mujoco (MuJoCo's piecewise quadratics) or degroote2016."""

    @property
    def hill_start_fibre_length_per_optimal(self) -> float:
        """The fibre length at t = 0 over l_opt."""

    @property
    def force_offset_N(self) -> float:
        """Eq. 1's C: F(0) [N], the start force."""

    @property
    def force_amplitude_N(self) -> float:
        """Eq. 1's |A| [N]."""

    @property
    def force_peak_time_s(self) -> float:
        """pi / (2 omega) [s]: Eq. 1's peak."""

    @property
    def muscle_model(self) -> str:
        """eq1 or hill."""

    @property
    def force_frequency_rad_per_s(self) -> float:
        """Eq. 1's omega [rad/s]."""

    def muscle_force_N(self, t: npt.ArrayLike) -> Real:
        """Eq. 1, the tension F(t) [N] at times ``t`` [s]."""


class HillMuscle:
    """The lumped muscle of a `Parameters` (fields `hill_*`), in SI units.

    Methods give normalised curves at fibre lengths in metres and velocities in m/s, the
    contractile and passive fibre forces in N, and the activation a(t) derived from Eq. 1.
    The curves are the set `hill_curves` names: MuJoCo's (with hill_lmin, hill_lmax, hill_fvmax
    and the passive strain) or De Groote's (the passive strain only; the other shapes are fixed).
    """

    def __init__(self, params: HillFields) -> None:
        p = params
        self.F_max_N = p.hill_max_isometric_force_N
        self.l_opt_m = p.hill_optimal_fibre_length_m
        self.v_max_m_per_s = p.hill_max_contraction_velocity_per_s * p.hill_optimal_fibre_length_m
        self.pennation_rad = p.hill_pennation_rad
        self.cos_alpha = math.cos(p.hill_pennation_rad)
        self.lmin, self.lmax = p.hill_lmin, p.hill_lmax
        self.fvmax = p.hill_fvmax
        self.fpmax = fpmax_for_passive_strain(p.hill_passive_strain, p.hill_lmax)
        self.start_fibre_length_m = p.hill_start_fibre_length_per_optimal * self.l_opt_m
        self.curves = p.hill_curves
        self.passive_strain = p.hill_passive_strain
        self.params = p

    @property
    def degroote(self) -> bool:
        """Whether the muscle uses De Groote et al.'s (2016) curves."""
        return self.curves == "degroote2016"

    @property
    def eccentric_multiplier(self) -> float:
        """The largest force-velocity factor: fvmax (MuJoCo's), FV(1) = 1.794 (De Groote's)."""
        return float(degroote_force_velocity(1.0)) if self.degroote else self.fvmax

    def passive_energy_J(self, fibre_length_m: npt.ArrayLike) -> Real:
        """The passive element's strain energy [J] from l_opt to fibre length [m]."""
        L = np.asarray(fibre_length_m) / self.l_opt_m
        if self.degroote:
            normalised = degroote_passive_energy(L, self.passive_strain)
        else:
            normalised = passive_energy(L, self.lmax, self.fpmax)
        return self.F_max_N * self.l_opt_m * normalised

    # curves at SI arguments
    def fl(self, fibre_length_m: npt.ArrayLike) -> Real:
        """Active force-length factor (0..1) at fibre length [m]."""
        if self.degroote:
            return degroote_force_length(np.asarray(fibre_length_m) / self.l_opt_m)
        return force_length(np.asarray(fibre_length_m) / self.l_opt_m, self.lmin, self.lmax)

    def fp(self, fibre_length_m: npt.ArrayLike) -> Real:
        """Passive force factor (of F_max) at fibre length [m]."""
        if self.degroote:
            L = np.asarray(fibre_length_m) / self.l_opt_m
            return degroote_passive_force(L, self.passive_strain)
        return passive_force(np.asarray(fibre_length_m) / self.l_opt_m, self.lmax, self.fpmax)

    def fv(self, fibre_velocity_m_per_s: npt.ArrayLike) -> Real:
        """Force-velocity factor at fibre velocity [m/s] (negative: shortening)."""
        V = np.asarray(fibre_velocity_m_per_s) / self.v_max_m_per_s
        if self.degroote:
            return degroote_force_velocity(V)
        return force_velocity(V, self.fvmax)

    def passive_force_N(self, fibre_length_m: npt.ArrayLike) -> Real:
        """The parallel passive element's fibre-direction force [N]."""
        return self.F_max_N * self.fp(fibre_length_m)

    def contractile_force_N(
        self,
        activation: npt.ArrayLike,
        fibre_length_m: npt.ArrayLike,
        fibre_velocity_m_per_s: npt.ArrayLike,
    ) -> Real:
        """a F_max FL FV [N], along the fibres."""
        fl, fv = self.fl(fibre_length_m), self.fv(fibre_velocity_m_per_s)
        return np.asarray(activation) * self.F_max_N * fl * fv

    def fibre_velocity_m_per_s(
        self, contractile_force_N: float, activation: float, fibre_length_m: float
    ) -> float:
        """The inverse force-velocity form: v_f with a F_max FL FV(v_f) = the given force."""
        isometric = float(activation) * self.F_max_N * float(self.fl(fibre_length_m))
        if isometric <= 0.0:
            raise FloatingPointError(
                "the contractile element has no isometric force (activation or force-length "
                f"zero at fibre length {float(fibre_length_m):.4g} m); its velocity is undefined"
            )
        ratio = float(contractile_force_N) / isometric
        if self.degroote:
            return self.v_max_m_per_s * degroote_inverse_force_velocity(ratio)
        return self.v_max_m_per_s * inverse_force_velocity(ratio, self.fvmax)

    def line_force_N(
        self,
        activation: npt.ArrayLike,
        fibre_length_m: npt.ArrayLike,
        fibre_velocity_m_per_s: npt.ArrayLike,
    ) -> Real:
        """The muscle's force along the muscle-tendon line, cos(alpha) (CE + PE) [N]."""
        ce = self.contractile_force_N(activation, fibre_length_m, fibre_velocity_m_per_s)
        return self.cos_alpha * (ce + self.passive_force_N(fibre_length_m))

    # activation
    def derived_activation(self, t: npt.ArrayLike) -> Real:
        """Eq. 1 as activation: a(t) with the isometric line force at the start length = F(t).

        a = (F(t) / cos(alpha) - F_max FP(l_start)) / (F_max FL(l_start)); so at zero fibre
        velocity the Hill muscle pulls exactly as Eq. 1 does, and any difference from the paper
        is the force-length-velocity effect alone.
        """
        lf = self.start_fibre_length_m
        fibre_force = np.asarray(self.params.muscle_force_N(t)) / self.cos_alpha
        return (fibre_force - self.passive_force_N(lf)) / (self.F_max_N * float(self.fl(lf)))

    def damping_N_s_per_m(
        self,
        activation: npt.ArrayLike,
        fibre_length_m: npt.ArrayLike,
        fibre_velocity_m_per_s: npt.ArrayLike,
    ) -> Real:
        """The muscle's force-velocity damping along the line, d(line force)/d(line rate) =
        cos(alpha)^2 a F_max FL FV'(V) / v_max [N s/m] (what MuJoCo's implicit integrators
        linearise, `mjd_muscleGain_vel`); zero where FV is flat (V <= -1, V >= fvmax - 1)."""
        V = np.asarray(fibre_velocity_m_per_s, dtype=float) / self.v_max_m_per_s
        y = self.fvmax - 1.0
        slope = np.select([V <= -1.0, V <= 0.0, V <= y], [0.0, 2.0 * (V + 1.0), 2.0 * (y - V) / y],
                          0.0)
        gain = np.asarray(activation) * self.F_max_N * np.asarray(self.fl(fibre_length_m))
        out = self.cos_alpha**2 * gain * slope / self.v_max_m_per_s
        return out[()] if np.ndim(out) == 0 else out

    def passive_stiffness_N_per_m(self, fibre_length_m: npt.ArrayLike) -> Real:
        """d(line force)/d(line length) of the passive element, cos(alpha)^2 F_max FP'(L) /
        l_opt [N/m] (0 at and below l_opt)."""
        L = np.asarray(fibre_length_m, dtype=float) / self.l_opt_m
        b = 0.5 * (1.0 + self.lmax)
        slope = np.where(L <= 1.0, 0.0,
                         self.fpmax * np.minimum(L - 1.0, b - 1.0) / (b - 1.0) ** 2)
        out = self.cos_alpha**2 * self.F_max_N * slope / self.l_opt_m
        return out[()] if np.ndim(out) == 0 else out

    def peak_line_force_N(self, a_peak: float | None = None) -> float:
        """The largest line force a run of these parameters can ask of the muscle [N]: its
        eccentric plateau cos(alpha) a_peak F_max fvmax at FL = 1, a_peak the run's largest
        activation (given, as an excitation table's largest excitation, or
        `core.activation.peak_activation`); the passive force is left out (the fibres stay
        within a few per cent of l_opt where a muscle pulls this hard)."""
        if a_peak is None:
            a_peak = peak_activation(
                self.params, float(self.derived_activation(self.params.force_peak_time_s)))
        return self.cos_alpha * a_peak * self.F_max_N * self.fvmax

    def holding_activation(self) -> float:
        """a0: the activation at which the muscle holds the start force F(0) at the start fibre
        length with its fibres still (every mode's start; Eq. 1's derived a(0))."""
        return float(self.derived_activation(0.0))

    def excitation(self) -> TimeFunction:
        """u(t) of an excitation mode (`core.activation.excitation_function`)."""
        return excitation_function(self.params, self.derived_activation)
    def lowest_derived_activation(self, t_final_s: float) -> float:
        """The smallest a(t) of `derived_activation` on [0, t_final_s]: at an end of the
        window or at Eq. 1's trough 3 pi / (2 omega) when the window reaches it."""
        omega = self.params.force_frequency_rad_per_s
        times = [0.0, float(t_final_s)]
        trough = 1.5 * math.pi / omega
        times += [trough] if trough <= t_final_s else []
        return float(np.min(self.derived_activation(np.array(times))))

    def activation_function(self, t_final_s: float) -> TimeFunction:
        """a(t) used by the contractile element on [0, t_final_s]: derived from Eq. 1, or the
        mode's excitation through first-order activation dynamics from a0
        (`activation_dynamics`)."""
        if self.params.hill_activation not in EXCITATION_MODES:
            return self.derived_activation
        return activation_dynamics(self.params, self.excitation(), t_final_s,
                                   self.holding_activation())


def check_hill(params: HillFields) -> None:
    """The Hill fields' checks of `Parameters` (ArgumentError naming the field and the fix):
    the curves' ranges always; for muscle "hill" the start inside the active range, the start
    force within reach (`core.activation.check_holding`)."""
    if not 0.0 <= params.hill_pennation_rad < math.pi / 2:
        raise ArgumentError(
            f"hill_pennation_rad must lie in [0, pi/2), got {params.hill_pennation_rad}"
        )
    if not 0.0 < params.hill_lmin < 1.0 < params.hill_lmax:
        raise ArgumentError(
            f"hill_lmin and hill_lmax must satisfy 0 < lmin < 1 < lmax, got "
            f"{params.hill_lmin}, {params.hill_lmax}"
        )
    if params.hill_fvmax <= 1.0:
        raise ArgumentError(f"hill_fvmax must be > 1, got {params.hill_fvmax}")
    check_excitation_fields(params)
    if params.muscle_model != "hill":
        return
    muscle = HillMuscle(params)
    start = params.hill_start_fibre_length_per_optimal
    if muscle.degroote and not DEGROOTE_FIBRE_DOMAIN[0] < start < DEGROOTE_FIBRE_DOMAIN[1]:
        raise ArgumentError(
            "hill_start_fibre_length_per_optimal must lie inside (0.2, 1.8), the fibre "
            f"lengths De Groote's curves are defined on, got {start}"
        )
    if float(muscle.fl(muscle.start_fibre_length_m)) <= 0.0:
        raise ArgumentError(
            "hill_start_fibre_length_per_optimal must lie inside (hill_lmin, hill_lmax), got "
            f"{start}"
        )
    check_holding(params, muscle.holding_activation())
    # Eq. 1's activation within [0, 1] (where the activation follows Eq. 1) is checked with the
    # run's drive (`core.drive_checks.check_drive`): an activation table does not read Eq. 1.


def lengthrange(params: HillFields, actuator_length_at_start_m: float) -> tuple[float, float]:
    """MuJoCo's lengthrange for which its normalised length L equals l_fibre / l_opt.

    MuJoCo maps an actuator length len to L = r0 + (len - lr0) / L0 with L0 = (lr1 - lr0) /
    (r1 - r0). With gear cos(alpha) on the muscle tendon, len = cos(alpha) L_line and
    dlen = dl_fibre; so lr0 = len(0) - (l_start / l_opt - r0) l_opt, lr1 = lr0 + (r1 - r0) l_opt.
    """
    r0, r1 = MUJOCO_RANGE
    l_opt = params.hill_optimal_fibre_length_m
    lr0 = actuator_length_at_start_m - (params.hill_start_fibre_length_per_optimal - r0) * l_opt
    return lr0, lr0 + (r1 - r0) * l_opt


def mujoco_muscle_prm(params: HillFields) -> list[float]:
    """gainprm = biasprm for MuJoCo's muscle gain and bias: (r0, r1, F_max, scale, lmin, lmax,
    vmax, fpmax, fvmax); the force is given explicitly, so scale is unused."""
    muscle = HillMuscle(params)
    r0, r1 = MUJOCO_RANGE
    return [
        r0,
        r1,
        muscle.F_max_N,
        200.0,
        muscle.lmin,
        muscle.lmax,
        params.hill_max_contraction_velocity_per_s,
        muscle.fpmax,
        muscle.fvmax,
    ]
