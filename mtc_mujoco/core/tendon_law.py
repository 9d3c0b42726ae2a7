"""The Achilles tendon's force-elongation law: quadratic tension-only (default), linear, or
Thelen (2003), the exponential-toe-then-linear curve of OpenSim's tendons.

Both laws are tension-only: a slack tendon (elongation <= 0) carries no force. The same objects
serve the closed form, the bond graph (as the C element's constitutive law) and the MuJoCo
measurements, so all engines agree on what "the tendon law" means.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, TypeAlias, TypedDict

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core.arrays import Real

# `sympy_law`'s result (the bond-graph library's Law hook): parameter values, and per method
# f(x, p) -> a sympy expression (sympy has no type information).
_SympyLaw: TypeAlias = tuple[dict[str, float], dict[str, Callable[[Any, dict[str, Any]], Any]]]


class TendonFields(Protocol):
    """The fields of a `Parameters` that the tendon laws read (a protocol: `Parameters` calls
    `tendon_law` itself, so this module does not import it)."""

    @property
    def tendon_law(self) -> str:
        """The law's name: quadratic, linear or thelen."""

    @property
    def tendon_quadratic_stiffness_N_per_m2(self) -> float:
        """k2 of the quadratic law [N/m^2]."""

    @property
    def tendon_compliance_m_per_N(self) -> float:
        """C of the linear law [m/N]."""

    @property
    def tendon_slack_length_m(self) -> float:
        """The tendon's rest length [m]."""

    @property
    def thelen_strain_at_max_force(self) -> float:
        """Thelen's e0, the strain at thelen_max_force_N."""

    @property
    def thelen_max_force_N(self) -> float:
        """Thelen's normalising force F0 [N]."""


def _tension_only(x: Any, value: Any) -> Any:
    """sympy: ``value`` where the argument is positive (taut), else 0 (slack)."""
    import sympy as sp  # only the bond graph's compiled path needs it

    return sp.Piecewise((value, x > 0), (0, True))


def _sqrt(x: Any) -> Any:
    import sympy as sp

    return sp.sqrt(x)


@dataclass(frozen=True)
class QuadraticTendon:
    """F = k2 x^2 for x > 0, else 0."""

    k2_N_per_m2: float

    def force(self, x: npt.ArrayLike) -> Real:
        """Tendon force [N] at elongation ``x`` [m]: k2 x^2 in tension, 0 when slack."""
        x = np.maximum(x, 0.0)
        return self.k2_N_per_m2 * x * x

    def stiffness(self, x: npt.ArrayLike) -> Real:
        """dF/dx [N/m] at elongation ``x`` [m]: 2 k2 x in tension, 0 when slack."""
        return 2.0 * self.k2_N_per_m2 * np.maximum(x, 0.0)

    def elongation(self, force: npt.ArrayLike) -> Real:
        """Elongation [m] that carries tendon force ``force`` [N] (0 for no tension)."""
        return np.sqrt(np.maximum(force, 0.0) / self.k2_N_per_m2)

    def energy(self, x: npt.ArrayLike) -> Real:
        """Strain energy [J] at elongation ``x`` [m]: k2 x^3 / 3."""
        x = np.maximum(x, 0.0)
        return self.k2_N_per_m2 * x**3 / 3.0

    # The Law interface of the bond-graph library (C element): effort(q), displacement(e).
    def effort(self, q: npt.ArrayLike) -> Real:
        """Bond-graph C law: the tendon force [N] at elongation ``q`` [m]."""
        return self.force(q)

    def displacement(self, e: npt.ArrayLike) -> Real:
        """Bond-graph C law: the elongation [m] that carries effort ``e`` [N]."""
        return self.elongation(e)

    def polynomial(self) -> tuple[float, float, float]:
        """Coefficients (a, b, c) of MuJoCo's f = -(a x + b x^2 + c x^3)."""
        return 0.0, self.k2_N_per_m2, 0.0

    def sympy_law(self, element: str) -> _SympyLaw:
        """Symbolic form for the bond graph's compiled path: parameter ``k2_<element>``."""
        key = f"k2_{element}"
        return {key: self.k2_N_per_m2}, {
            "effort": lambda q, p: _tension_only(q, p[key] * q**2),
            "displacement": lambda e, p: _tension_only(e, _sqrt(e / p[key])),
        }


@dataclass(frozen=True)
class LinearTendon:
    """F = x / C for x > 0, else 0."""

    compliance_m_per_N: float

    def force(self, x: npt.ArrayLike) -> Real:
        """Tendon force [N] at elongation ``x`` [m]: x / C in tension, 0 when slack."""
        return np.maximum(x, 0.0) / self.compliance_m_per_N

    def stiffness(self, x: npt.ArrayLike) -> Real:
        """dF/dx [N/m] at elongation ``x`` [m]: 1 / C in tension, 0 when slack."""
        return np.where(np.asarray(x) > 0.0, 1.0 / self.compliance_m_per_N, 0.0)

    def elongation(self, force: npt.ArrayLike) -> Real:
        """Elongation [m] that carries tendon force ``force`` [N] (0 for no tension)."""
        return np.maximum(force, 0.0) * self.compliance_m_per_N

    def energy(self, x: npt.ArrayLike) -> Real:
        """Strain energy [J] at elongation ``x`` [m]: x^2 / (2 C)."""
        x = np.maximum(x, 0.0)
        return 0.5 * x * x / self.compliance_m_per_N

    def effort(self, q: npt.ArrayLike) -> Real:
        """Bond-graph C law: the tendon force [N] at elongation ``q`` [m]."""
        return self.force(q)

    def displacement(self, e: npt.ArrayLike) -> Real:
        """Bond-graph C law: the elongation [m] that carries effort ``e`` [N]."""
        return self.elongation(e)

    def polynomial(self) -> tuple[float, float, float]:
        """Coefficients (a, b, c) of MuJoCo's f = -(a x + b x^2 + c x^3): (1 / C, 0, 0)."""
        return 1.0 / self.compliance_m_per_N, 0.0, 0.0

    def sympy_law(self, element: str) -> _SympyLaw:
        """Symbolic form for the bond graph's compiled path: parameter ``C_<element>``."""
        key = f"C_{element}"
        return {key: self.compliance_m_per_N}, {
            "effort": lambda q, p: _tension_only(q, q / p[key]),
            "displacement": lambda e, p: _tension_only(e, p[key] * e),
        }


# Thelen, D. G. (2003), "Adjustment of muscle mechanics model parameters to simulate dynamic
# contractions in older adults", J Biomech Eng 125:70-77, Eq. 3-4 (as OpenSim's
# Thelen2003Muscle implements it): strain e = x / slack; the toe ends at e_toe = 0.609 e0 with
# normalised force F_toe = 0.33 and curvature k_toe = 3; above it the line of slope
# k_lin = 1.712 / e0; e0 is the strain at the normalising (maximal isometric) force.
THELEN_TOE_FORCE = 0.33
THELEN_TOE_CURVATURE = 3.0
THELEN_TOE_STRAIN_PER_E0 = 0.609
THELEN_LINEAR_SLOPE_TIMES_E0 = 1.712


@dataclass(frozen=True)
class ThelenTendon:
    """Thelen (2003): F/F0 = F_toe (exp(k e / e_toe) - 1) / (exp(k) - 1) for 0 < e <= e_toe,
    k_lin (e - e_toe) + F_toe above; e = x / slack (x the elongation in m, F0 in N)."""

    slack_length_m: float
    strain_at_max_force: float
    max_force_N: float

    @property
    def toe_strain(self) -> float:
        """Strain e_toe at the end of the exponential toe region (dimensionless)."""
        return THELEN_TOE_STRAIN_PER_E0 * self.strain_at_max_force

    @property
    def linear_slope(self) -> float:
        """Normalised slope k_lin of the linear region (per unit strain)."""
        return THELEN_LINEAR_SLOPE_TIMES_E0 / self.strain_at_max_force

    def _normalised(self, e: npt.ArrayLike) -> np.ndarray:
        e = np.asarray(e, dtype=float)
        k, et = THELEN_TOE_CURVATURE, self.toe_strain
        toe = THELEN_TOE_FORCE / np.expm1(k) * np.expm1(k * np.clip(e, 0.0, et) / et)
        line = self.linear_slope * (e - et) + THELEN_TOE_FORCE
        return np.where(e <= 0.0, 0.0, np.where(e <= et, toe, line))

    def force(self, x: npt.ArrayLike) -> Real:
        """Tendon force [N] at elongation ``x`` [m] (0 when slack)."""
        return self.max_force_N * self._normalised(np.asarray(x) / self.slack_length_m)

    def stiffness(self, x: npt.ArrayLike) -> Real:
        """dF/dx [N/m] at elongation ``x`` [m] (0 when slack)."""
        e = np.asarray(x, dtype=float) / self.slack_length_m
        k, et = THELEN_TOE_CURVATURE, self.toe_strain
        toe = THELEN_TOE_FORCE / np.expm1(k) * k / et * np.exp(k * np.clip(e, 0.0, et) / et)
        slope = np.where(e <= 0.0, 0.0, np.where(e <= et, toe, self.linear_slope))
        return self.max_force_N * slope / self.slack_length_m

    def elongation(self, force: npt.ArrayLike) -> Real:
        """Elongation [m] that carries tendon force ``force`` [N]: the law inverted piecewise."""
        f = np.maximum(np.asarray(force, dtype=float), 0.0) / self.max_force_N
        k, et = THELEN_TOE_CURVATURE, self.toe_strain
        toe = et / k * np.log1p(np.minimum(f, THELEN_TOE_FORCE) * np.expm1(k) / THELEN_TOE_FORCE)
        line = et + (f - THELEN_TOE_FORCE) / self.linear_slope
        return self.slack_length_m * np.where(f <= THELEN_TOE_FORCE, toe, line)

    def energy(self, x: npt.ArrayLike) -> Real:
        """The integral of the force over the elongation [J]."""
        e = np.maximum(np.asarray(x, dtype=float) / self.slack_length_m, 0.0)
        k, et, ft = THELEN_TOE_CURVATURE, self.toe_strain, THELEN_TOE_FORCE
        es = np.minimum(e, et)
        toe = ft / np.expm1(k) * (et / k * np.expm1(k * es / et) - es)
        over = np.maximum(e - et, 0.0)
        line = ft * over + 0.5 * self.linear_slope * over**2
        return self.max_force_N * self.slack_length_m * (toe + line)

    def effort(self, q: npt.ArrayLike) -> Real:
        """Bond-graph C law: the tendon force [N] at elongation ``q`` [m]."""
        return self.force(q)

    def displacement(self, e: npt.ArrayLike) -> Real:
        """Bond-graph C law: the elongation [m] that carries effort ``e`` [N]."""
        return self.elongation(e)

    def polynomial(self) -> tuple[float, float, float]:
        """Not available: the Thelen law is not one polynomial (ValueError naming the spline)."""
        raise ValueError(
            "the thelen tendon law is not a single polynomial; MuJoCo realises it as a spline "
            "of dead-band tendons (mtc_mujoco.engines.mujoco.thelen_spline)"
        )


def tendon_law(params: TendonFields) -> QuadraticTendon | LinearTendon | ThelenTendon:
    """The tendon law a `Parameters` names (tendon_law = quadratic | linear | thelen)."""
    if params.tendon_law == "quadratic":
        return QuadraticTendon(params.tendon_quadratic_stiffness_N_per_m2)
    if params.tendon_law == "thelen":
        return ThelenTendon(
            params.tendon_slack_length_m,
            params.thelen_strain_at_max_force,
            params.thelen_max_force_N,
        )
    return LinearTendon(params.tendon_compliance_m_per_N)


class PaperLawStrain(TypedDict):
    """The strain the paper's tendon law implies (`paper_law_strain`)."""

    paper_peak_elongation_m: float
    strain_over_model_slack: float
    strain_over_lumped_slack: float
    lumped_slack_length_m: float


def paper_law_strain(params: TendonFields) -> PaperLawStrain:
    """The strain the paper's (calibrated quadratic) law implies: its 25.8 mm peak elongation at
    2600 N over a slack length, for the MJCF's slack length and the lumped triceps surae's."""
    from mtc_mujoco.core import muscle_law
    from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_ELONGATION_M

    lumped = muscle_law.LUMPED["tendon_slack_length_m"]
    return {
        "paper_peak_elongation_m": PAPER_PEAK_TENDON_ELONGATION_M,
        "strain_over_model_slack": PAPER_PEAK_TENDON_ELONGATION_M / params.tendon_slack_length_m,
        "strain_over_lumped_slack": PAPER_PEAK_TENDON_ELONGATION_M / lumped,
        "lumped_slack_length_m": lumped,
    }
