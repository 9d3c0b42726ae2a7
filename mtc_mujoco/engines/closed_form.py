r"""Closed-form solution of the paper reading (plate held by the force plate's inertia).

Derivation
----------
Let x be the tendon elongation, x_m the muscle's stretch (its parallel spring, stiffness
k_m = 1/C_muscle, at rest at t = 0), T the force in the muscle-tendon complex (tension > 0), and
F(t) the contractile force: Eq. 1's C + A sin(wt), or a drive table's natural cubic spline
(`core.drive`), whose own derivative is F'(t) below.

* Hill muscle: the contractile element and the parallel spring share the muscle's length change,
  so their forces add:                 T = F(t) + k_m x_m
* Series tendon, same force:           T = g(x)       (g(x) = k2 x^2, or x / C_tendon)
* The plate is held (I = 1e8 on its rotation), so the knee, the ankle and the heel do not move
  and the muscle-tendon length is constant: x_m + x = x0, with x0 = g^{-1}(F(0)) so that the muscle
  spring is at rest at t = 0.

Eliminating x_m:  g(x) + k_m x = F(t) + k_m x0.  For the quadratic law this is
k2 x^2 + k_m x - (F + k_m x0) = 0, whose positive root is

    x(t) = (-k_m + sqrt(k_m^2 + 4 k2 (F(t) + k_m x0))) / (2 k2)

and for the linear law x(t) = (F(t) + k_m x0) / (1/C_t + k_m). Then

    T(t) = F(t) - k_m (x(t) - x0)          (the input less k_m times the muscle's shortening)
    v(t) = dx/dt = F'(t) / (g'(x) + k_m),  F'(t) = A w cos(wt) (Eq. 1)
    P(t) = T v                             (power into the tendon; > 0 while it stores energy)
    E(t) = k2 x^3 / 3   or  x^2 / (2 C_t)  (elastic energy), and dE/dt = P exactly.

Because k_m = 10 N/m is tiny, T is F(t) to within 0.1 N: the peak is 2600 N at t = pi/(2w),
where v changes sign and P turns from storing to releasing.

Reactions. Toe pivot: the body is still, so the tibia pushes the ankle with N_B = T + W, the
toe's vertical reaction is R = N_B - T = W, and the moment the held plate must absorb about the toe
is M = T l2 - N_B l1 = T (l2 - l1) - W l1 (plantar-flexing positive). Ankle pivot (weight ignored,
the knee fixed): the toe force balances the tendon about the ankle, R = T (l2 - l1) / l1, and its
moment about the ankle is M = R l1.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core import reads
from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import Capabilities, RunPlan
from mtc_mujoco.core.results import Result, build_result
from mtc_mujoco.core.run_options import DEFAULT_SAMPLE_S, PIVOTS
from mtc_mujoco.core.tendon_law import QuadraticTendon, ThelenTendon, tendon_law


def tendon_elongation_m(params: Parameters, t: npt.ArrayLike,
                        drive: Drive = EQUATION_ONE) -> Real:
    """Tendon elongation [m] at times ``t`` [s] with the foot held, under ``drive``.

    Solves g(x) + k_m x = F(t) + k_m x0 for the tendon law g: quadratic and linear in closed
    form, Thelen by Newton."""
    law = tendon_law(params)
    k_m = params.muscle_stiffness_N_per_m
    x0 = drive.start_elongation_m(params)
    rhs = drive.force_N(params, t) + k_m * x0
    if isinstance(law, QuadraticTendon):
        k2 = law.k2_N_per_m2
        return (-k_m + np.sqrt(k_m * k_m + 4.0 * k2 * rhs)) / (2.0 * k2)
    if isinstance(law, ThelenTendon):
        return _solve_monotone(law, k_m, np.asarray(rhs, dtype=float))
    return rhs / (1.0 / law.compliance_m_per_N + k_m)


def _solve_monotone(law: ThelenTendon, k_m: float, rhs: np.ndarray) -> np.ndarray:
    """x with g(x) + k_m x = rhs for a monotone tendon law g (Thelen), by Newton from the
    tendon-only elongation (g' > 0 beyond slack), to 1e-15 m."""
    x = np.asarray(law.elongation(rhs), dtype=float)
    for _ in range(50):
        step = (law.force(x) + k_m * x - rhs) / (law.stiffness(x) + k_m)
        x = x - step
        if np.max(np.abs(step)) < 1e-15:
            break
    return x


def solve(params: Parameters, t: np.ndarray, pivot: str = "toe",
          drive: Drive = EQUATION_ONE) -> dict[str, np.ndarray]:
    """Every output column of the paper reading at times t (seconds) under ``drive`` (F(t)
    and F'(t) from it: Eq. 1, or a table's spline and its derivative)."""
    t = np.asarray(t, dtype=float)
    law = tendon_law(params)
    k_m = params.muscle_stiffness_N_per_m
    # the laws return an array for an array of times (asarray only says so: no copy)
    x = np.asarray(tendon_elongation_m(params, t, drive))
    muscle_force = np.asarray(drive.force_N(params, t))
    force = muscle_force - k_m * (x - drive.start_elongation_m(params))
    velocity = np.asarray(drive.force_rate_N_per_s(params, t) / (law.stiffness(x) + k_m))
    l1, l2, weight = params.toe_to_ankle_m, params.toe_to_heel_m, params.body_weight_N
    if pivot == "toe":
        toe_reaction = np.full_like(t, weight)
        toe_moment = force * (l2 - l1) - weight * l1
    else:
        toe_reaction = force * (l2 - l1) / l1
        toe_moment = toe_reaction * l1
    return {
        "time_s": t,
        "muscle_force_N": muscle_force,
        "tendon_force_N": force,
        "tendon_elongation_m": x,
        "tendon_velocity_m_per_s": velocity,
        "tendon_power_W": force * velocity,
        "toe_reaction_force_N": toe_reaction,
        "toe_moment_Nm": toe_moment,
        "body_height_m": np.zeros_like(t),
        "foot_angle_rad": np.zeros_like(t),
        "tendon_energy_J": np.asarray(law.energy(x)),
    }


class ClosedFormEngine:
    """The closed form of the paper reading as an engine (`core.engine.Engine`)."""

    name = "analytic"
    capabilities = Capabilities(
        label="closed form (engine analytic)",
        scenarios=("paper",),
        pivots=PIVOTS,
        muscle_models=("eq1",),
        # the plate is held exactly: no plate inertia, no MuJoCo geometry, no start
        reads={"paper": reads.LEVERS | reads.WEIGHT | {"muscle_compliance_m_per_N"}},
        advice={
            "backend": "<backend> warp runs the MuJoCo engine; use <engine> mujoco with it",
            "scenario": "the free scenario runs on <engine> mujoco, opensim or bondgraph (the "
            "free graph with the real geometry); the closed form is the paper reading "
            "(<scenario> paper)",
            "muscle_model": "its fibre length is a differential equation; use <engine> "
            "bondgraph or mujoco with the Hill muscle",
        },
    )

    def default_timestep_s(self, scenario: str, params: Parameters) -> float:
        """The output sampling [s] (DEFAULT_SAMPLE_S)."""
        return DEFAULT_SAMPLE_S

    def stability_limit_s(self, scenario: str, params: Parameters,
                          drive: Drive = EQUATION_ONE) -> float:
        """No bound: the closed form is evaluated, not integrated."""
        return math.inf

    def run(self, plan: RunPlan) -> Result:
        """The closed form at the plan's sample times."""
        return build_result(plan, solve(plan.params, plan.times, plan.pivot, plan.drive), {})


ENGINE = ClosedFormEngine()
