"""How a fit is solved: the residual, its Jacobians, the global pass and the local fits.

The rules are stated in `mtc_mujoco.studies.fit.fitting`; the names here are its steps. A
`FitProblem` holds the fixed parts; `Held` is the same problem with some parameters held at
given values (the profile's refits), whose residual and Jacobian act on the free ones.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.studies.fit.derivatives import Steps, difference_points
from mtc_mujoco.studies.fit.model import ModelSetup, evaluate, in_contact, point_text, run_points

REFINED = 3  # local fits from the best points of the global pass
# Points of the global pass run at a time: a MuJoCo batch of this size keeps every worker busy,
# and its time series (samples x BYTES_PER_SAMPLE each) stay far below a machine's memory.
GLOBAL_BATCH = 256
TOLERANCE = 1e-8  # least_squares' xtol, ftol and gtol


@dataclass
class FitProblem:
    """A fit's fixed parts: the model setup, the windowed data, its weights, the box, the
    start, the difference steps and the evaluation budget of a local fit."""

    setup: ModelSetup
    measurement: Measurement
    data: np.ndarray
    weights: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    start: np.ndarray
    window_s: tuple[float, float]
    steps: Steps
    max_evaluations: int
    weights_label: str | None = None
    cache: dict = field(default_factory=dict)

    def residuals(self, points: np.ndarray, contact: np.ndarray | None = None) -> np.ndarray:
        """w (model - data) for each of `points`, (k, n); NaN rows for failed points;
        ``contact``: the samples held in contact (`model.evaluate`)."""
        return self.weights * (evaluate(self.setup, points, contact) - self.data)

    def residual(self, x: np.ndarray) -> np.ndarray:
        """w (model - data) at one point, remembered for the Jacobian at the same point."""
        model = evaluate(self.setup, np.asarray(x)[None, :])[0]
        r = self.weights * (model - self.data)
        self.cache = {"x": np.array(x), "r": r, "model": model}
        return r

    def contact_at(self, x: np.ndarray) -> np.ndarray | None:
        """The data samples in contact at `x` (None where its run failed)."""
        (run,) = run_points(self.setup, np.atleast_2d(x))
        return None if run is None else in_contact(self.setup, x, run)

    def jacobian(self, x: np.ndarray, central: bool = False,
                 scale: float = 1.0) -> np.ndarray:
        """d residual / dx of the contact branch (the take-off held at `x`'s): forward
        differences (the optimiser's), or central ones at `scale` times their step."""
        x = np.asarray(x, dtype=float)
        h = scale * (self.steps.central if central else self.steps.forward)(
            x, self.lower, self.upper)
        points, plus, minus = difference_points(x, h, self.lower, self.upper, central)
        rows = self.residuals(points, self.contact_at(x))
        base = self._base(x)
        cols = []
        for j in range(len(x)):
            top = rows[plus[j]] if plus[j] >= 0 else base
            low = rows[minus[j]] if minus[j] >= 0 else base
            span = (points[plus[j]][j] if plus[j] >= 0 else x[j]) - \
                (points[minus[j]][j] if minus[j] >= 0 else x[j])
            column = (top - low) / span
            cols.append(np.where(np.isfinite(column), column, 0.0))  # a failed side: held
        return np.column_stack(cols)

    def _base(self, x: np.ndarray) -> np.ndarray:
        cached = self.cache.get("x")
        if cached is not None and np.array_equal(cached, x):
            return self.cache["r"]
        return self.residual(x)


@dataclass
class Held:
    """`problem` with the parameters `held` (index -> value) fixed: residual and Jacobian of the
    free ones, for a local fit over them."""

    problem: FitProblem
    held: dict[int, float]

    @property
    def free(self) -> list[int]:
        """The indices fitted."""
        return [j for j in range(len(self.problem.start)) if j not in self.held]

    def full(self, xf: np.ndarray) -> np.ndarray:
        """The whole point from the free values."""
        x = np.empty(len(self.problem.start))
        x[self.free] = xf
        for j, v in self.held.items():
            x[j] = v
        return x

    def residual(self, xf: np.ndarray) -> np.ndarray:
        """The residual at the free values."""
        return self.problem.residual(self.full(xf))

    def jacobian(self, xf: np.ndarray) -> np.ndarray:
        """The forward-difference Jacobian's free columns."""
        return self.problem.jacobian(self.full(xf))[:, self.free]


def global_pass(problem: FitProblem, starts: int, seed: int) -> tuple[list[np.ndarray], dict]:
    """The start and `starts` Latin-hypercube points, run in batches of GLOBAL_BATCH (so the
    memory is one batch's, whatever `starts`): the REFINED best (a failed point counts as the
    worst)."""
    from scipy.stats import qmc

    points = problem.start[None, :]
    if starts:
        unit = qmc.LatinHypercube(d=len(problem.start), seed=seed).random(starts)
        points = np.vstack([points, qmc.scale(unit, problem.lower, problem.upper)])
    costs = np.concatenate([
        0.5 * np.sum(problem.residuals(points[i:i + GLOBAL_BATCH]) ** 2, axis=1)
        for i in range(0, len(points), GLOBAL_BATCH)])
    costs = np.where(np.isfinite(costs), costs, np.inf)
    order = [int(i) for i in np.argsort(costs, kind="stable")[:REFINED] if np.isfinite(costs[i])]
    if not order:
        raise RunFailure(f"every point of the global pass failed, the start "
                         f"{point_text(problem.setup.values(problem.start))} among them: "
                         f"{problem.setup.failures.points[0]}; narrow the ranges")
    info = {"kind": "start and Latin hypercube (scipy.stats.qmc)", "points": int(len(points)),
            "seed": seed, "refined": len(order), "best_cost": float(costs[order[0]])}
    return [points[i] for i in order], info


def check_cost(problem: FitProblem, starts: int) -> str:
    """The fit's estimated time and peak memory, refused above the command limits
    (`run_options.check_command_time`; the fit has no --allow-long), before any work: its
    global pass, REFINED local fits of at most max_evaluations residuals with their Jacobians'
    p runs, and the Jacobian at the fit (a bootstrap's refits are not counted). Returns the
    line stating them."""
    from mtc_mujoco.core.run_options import (
        BYTES_PER_SAMPLE,
        check_command_time,
        cost_key,
        estimate_run_s,
    )

    plan = problem.setup.base
    p = len(problem.start)
    runs = (starts + 1) + REFINED * problem.max_evaluations * (1 + p) + (1 + p)
    one = estimate_run_s(cost_key(plan.engine, plan.params), plan.scenario, plan.duration_s,
                         plan.timestep_s)
    memory = min(starts + 1, GLOBAL_BATCH) * plan.samples * BYTES_PER_SAMPLE
    return check_command_time(runs * one, f"the fit's {runs} model runs", False,
                              "give fewer <starts>, a smaller <max_evaluations> or a larger "
                              "<timestep_s>", memory)


def least_squares_fit(fun: Callable, jac: Callable, x0: np.ndarray, lower: np.ndarray,
                      upper: np.ndarray, max_evaluations: int) -> Any:
    """scipy.optimize.least_squares inside the box (trf, x scaled by the ranges); None where
    the residual at `x0` failed (a failed trial step later is a step the trust region
    shrinks from)."""
    from scipy.optimize import least_squares

    if not np.all(np.isfinite(fun(x0))):
        return None
    return least_squares(fun, x0, jac=jac, bounds=(lower, upper), method="trf",
                         x_scale=upper - lower, xtol=TOLERANCE, ftol=TOLERANCE, gtol=TOLERANCE,
                         max_nfev=max_evaluations)


def local_fit(problem: FitProblem, x0: np.ndarray) -> Any:
    """A local fit of every parameter from `x0`."""
    return least_squares_fit(problem.residual, problem.jacobian, x0, problem.lower,
                             problem.upper, problem.max_evaluations)


def held_fit(problem: FitProblem, held: dict[int, float], x0: np.ndarray) -> tuple[Any, Held]:
    """A local fit of the free parameters with `held` fixed, from the whole point `x0`."""
    sub = Held(problem, held)
    free = sub.free
    start = np.clip(x0[free], problem.lower[free], problem.upper[free])
    fitted = least_squares_fit(sub.residual, sub.jacobian, start, problem.lower[free],
                               problem.upper[free], problem.max_evaluations)
    return fitted, sub


def best_fit(problem: FitProblem, candidates: list[np.ndarray]) -> Any:
    """The lowest-cost converged local fit; RunFailure, naming where it got, if none."""
    fits = [f for f in (local_fit(problem, x0) for x0 in candidates) if f is not None]
    converged = [f for f in fits if f.status > 0]
    if not converged:
        setup = problem.setup
        if not fits:
            raise RunFailure(
                f"the fit cannot start: the model run failed at each of the {len(candidates)} "
                f"best points of the global pass ({setup.failures.points[-1]}); narrow the "
                "ranges")
        best = min(fits, key=lambda f: f.cost)
        raise RunFailure(
            f"the fit did not converge: after {setup.runs} model runs the best of "
            f"{len(fits)} local fits stopped at {point_text(setup.values(best.x))} with cost "
            f"{best.cost:.6g} ({best.message}); narrow the ranges, give a start, or fit fewer "
            "parameters"
        )
    return min(converged, key=lambda f: f.cost)


def with_data(problem: FitProblem, data: np.ndarray) -> FitProblem:
    """The same problem against other data (a bootstrap replicate)."""
    return dataclasses.replace(problem, data=np.asarray(data, dtype=float), cache={})
