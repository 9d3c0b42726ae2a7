"""The fit's finite-difference steps, derived from each engine's output error.

An engine's output, as a function of the parameters, is smooth up to its relative error eps:
the closed form's rounding, the bond graph's solver tolerance (its adaptive steps change with
the parameters), MuJoCo's constraint-solver tolerance (its fixed step is otherwise a smooth map),
OpenSim's integrator accuracy (`output_error`). A difference quotient over a step h errs by the
truncation (about h^2 |f'''| / 6 central, h |f''| / 2 forward) and by eps |f| / h; with f
varying on the scale of the parameter itself (s = max(|x|, 1e-3 of its range)) the total is
least at h = (3 eps)^(1/3) s for central differences and h = sqrt(eps) s for forward ones
(Press et al., Numerical Recipes, sec. 5.7). The optimiser uses forward differences (p runs a
Jacobian); the intervals use central ones (2 p runs), and the step-halving check states how
much the Jacobian moves when the step is halved.

The time zero is read off one run at shifted times: its step is the engine's output step (the
centred slope across one sample).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.studies.fit.model import TIME_ZERO

ROUNDING = 64 * float(np.finfo(float).eps)  # the closed form's arithmetic, a few dozen ulps
SCALE_FLOOR = 1e-3  # a parameter's scale is at least this fraction of its range
STEP_RULE = ("central h = (3 eps)^(1/3) s, forward h = sqrt(eps) s, s = max(|x|, 1e-3 (high - "
             "low)); time_zero_s: the engine's output step")


def output_error(plan: RunPlan) -> tuple[float, str]:
    """(eps, where it comes from): the engine's relative error as a function of parameters."""
    if plan.engine == "analytic":
        return ROUNDING, "the closed form's rounding (64 machine epsilons)"
    if plan.engine == "bondgraph":
        if plan.scenario == "free":
            from mtc_mujoco.engines.graphs.takeoff_ivp import RTOL

            rtol = RTOL
        else:
            from mtc_mujoco.bondgraph.simulation import simulate

            rtol = float(inspect.signature(simulate).parameters["rtol"].default)
        return rtol, f"the bond graph's solver tolerance (solve_ivp, DOP853, rtol {rtol:g})"
    if plan.engine == "mujoco":
        from mtc_mujoco.engines.mujoco.quiet import mujoco

        tolerance = float(mujoco.MjOption().tolerance)
        return tolerance, (f"MuJoCo's constraint-solver tolerance ({tolerance:g}; the fixed "
                           "step is otherwise smooth in the parameters)")
    from mtc_mujoco.engines.opensim import INTEGRATOR_ACCURACY

    return INTEGRATOR_ACCURACY, f"OpenSim's integrator accuracy ({INTEGRATOR_ACCURACY:g})"


@dataclass(frozen=True, kw_only=True)
class Steps:
    """The difference steps of each fitted name: forward (the optimiser's) and central (the
    intervals'), from the engine's error `eps`."""

    names: tuple[str, ...]
    eps: float
    source: str
    output_step_s: float

    def _scale(self, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        return np.maximum(np.abs(x), SCALE_FLOOR * (upper - lower))

    def _with_time(self, h: np.ndarray) -> np.ndarray:
        for j, name in enumerate(self.names):
            if name == TIME_ZERO:
                h[j] = self.output_step_s
        return h

    def forward(self, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """sqrt(eps) s."""
        return self._with_time(np.sqrt(self.eps) * self._scale(x, lower, upper))

    def central(self, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """(3 eps)^(1/3) s."""
        return self._with_time((3.0 * self.eps) ** (1.0 / 3.0) * self._scale(x, lower, upper))


def make_steps(plan: RunPlan, names: tuple[str, ...]) -> Steps:
    """The steps of a fit on `plan`'s engine."""
    eps, source = output_error(plan)
    return Steps(names=names, eps=eps, source=source, output_step_s=plan.timestep_s)


def difference_points(x: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                      central: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, plus, minus): the points whose outputs give each column, and for column j the
    rows of `points` to take (f[plus] - f[minus]) / (x[plus] - x[minus]) from; row -1 is `x`
    itself. Central where both sides lie in the box, else one-sided inward."""
    p = len(x)
    rows: list[np.ndarray] = []
    plus, minus = np.empty(p, dtype=int), np.empty(p, dtype=int)
    for j in range(p):
        up, down = x[j] + h[j] <= upper[j], x[j] - h[j] >= lower[j]
        if central and up and down:
            plus[j], minus[j] = len(rows), len(rows) + 1
            rows += [_moved(x, j, h[j]), _moved(x, j, -h[j])]
        elif up:
            plus[j], minus[j] = len(rows), -1
            rows.append(_moved(x, j, h[j]))
        else:
            plus[j], minus[j] = -1, len(rows)
            rows.append(_moved(x, j, -h[j]))
    return np.array(rows), plus, minus


def _moved(x: np.ndarray, j: int, step: float) -> np.ndarray:
    y = np.array(x, dtype=float)
    y[j] += step
    return y
