"""Closed-form solution of the paper reading (plate held by the force plate's inertia).

With the plate held the muscle-tendon length is constant, so the tendon's force g(x) plus the
muscle spring's k_m x equals F(t) + k_m x0 (F(t): Eq. 1, or a drive table's natural cubic
spline). For the quadratic law that is a quadratic in the elongation x, whose positive root is

    x(t) = (-k_m + sqrt(k_m^2 + 4 k2 (F(t) + k_m x0))) / (2 k2)

(the linear law: x(t) = (F(t) + k_m x0) / (1/C_t + k_m)); then T = F - k_m (x - x0),
v = F'(t) / (g'(x) + k_m), P = T v and the stored energy E with dE/dt = P. The reactions follow
from the still body (toe pivot: R = W, M = T (l2 - l1) - W l1; ankle pivot: R = T (l2 - l1) / l1).
The derivation: the docs' closed-form page.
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
