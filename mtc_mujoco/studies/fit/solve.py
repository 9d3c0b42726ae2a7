"""How a fit is solved: the global pass, the local least-squares fits and the uncertainty.

The rules are stated in `mtc_mujoco.studies.fit.fitting`; the names here are its steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.studies.fit.model import ModelSetup, evaluate

REFINED = 3  # local fits from the best points of the global pass
# Points of the global pass run at a time: a MuJoCo batch of this size keeps every worker busy,
# and its time series (samples x BYTES_PER_SAMPLE each) stay far below a machine's memory.
GLOBAL_BATCH = 256
FD_STEP = 1e-6  # finite-difference step, as a fraction of each parameter's range
# Above this condition number (J's columns scaled to unit norm) the smallest singular value is
# within two decades of the finite differences' own relative error (about FD_STEP).
CONDITION_LIMIT = 1e4
TOLERANCE = 1e-10  # least_squares' xtol, ftol and gtol
MAX_EVALUATIONS = 100  # residual evaluations per local fit (each Jacobian adds p runs)
AT_BOUND = 1e-6  # a value this fraction of its range from a bound is reported at that bound


@dataclass
class FitParameter:
    """One fitted field: its value, standard error and 95 % interval (None when the data cannot
    identify it, `reason` saying why), start, bounds and whether it ended at a bound."""

    name: str
    value: float
    start: float
    bounds: tuple[float, float]
    stderr: float | None = None
    ci95: tuple[float, float] | None = None
    identifiable: bool = True
    reason: str = ""
    at_bound: str | None = None  # "lower", "upper" or None


@dataclass
class FitProblem:
    """A fit's fixed parts: the model setup, the windowed data, its weights and the box."""

    setup: ModelSetup
    measurement: Measurement
    weights: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    start: np.ndarray
    window_s: tuple[float, float]
    weights_label: str | None = None
    max_evaluations: int = MAX_EVALUATIONS
    cache: dict = field(default_factory=dict)

    @property
    def data(self) -> np.ndarray:
        """The measured values in the window [SI]."""
        return self.measurement.value

    def residuals(self, points: np.ndarray) -> np.ndarray:
        """w (model - data) for each of `points`, (k, n)."""
        return self.weights * (evaluate(self.setup, points) - self.data)

    def residual(self, x: np.ndarray) -> np.ndarray:
        """w (model - data) at one point, remembered for the Jacobian at the same point."""
        model = evaluate(self.setup, x[None, :])[0]
        r = self.weights * (model - self.data)
        self.cache = {"x": np.array(x), "r": r, "model": model}
        return r

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """d residual / dx by forward differences (backward at the upper bound), the p points
        run as one batch."""
        steps = FD_STEP * (self.upper - self.lower)
        steps = np.where(x + steps > self.upper, -steps, steps)
        points = x[None, :] + np.diag(steps)
        cached = self.cache.get("x")
        if cached is None or not np.array_equal(cached, x):
            points = np.vstack([x[None, :], points])
        rows = self.residuals(points)
        base = rows[0] if len(rows) > len(x) else self.cache["r"]
        return ((rows[-len(x):] - base) / steps[:, None]).T


def global_pass(problem: FitProblem, starts: int, seed: int) -> tuple[list[np.ndarray], dict]:
    """The start and `starts` Latin-hypercube points, run in batches of GLOBAL_BATCH (so the
    memory is one batch's, whatever `starts`): the REFINED best."""
    from scipy.stats import qmc

    points = problem.start[None, :]
    if starts:
        unit = qmc.LatinHypercube(d=len(problem.start), seed=seed).random(starts)
        points = np.vstack([points, qmc.scale(unit, problem.lower, problem.upper)])
    costs = np.concatenate([
        0.5 * np.sum(problem.residuals(points[i:i + GLOBAL_BATCH]) ** 2, axis=1)
        for i in range(0, len(points), GLOBAL_BATCH)])
    order = np.argsort(costs, kind="stable")[:REFINED]
    info = {"kind": "start and Latin hypercube (scipy.stats.qmc)", "points": int(len(points)),
            "seed": seed, "refined": int(len(order)), "best_cost": float(costs[order[0]])}
    return [points[i] for i in order], info


def check_cost(problem: FitProblem, starts: int) -> str:
    """The fit's estimated time and peak memory, refused above the command limits
    (`run_options.check_command_time`; the fit has no --allow-long), before any work: its
    global pass (the start and `starts` points), then REFINED local fits of at most
    max_evaluations residuals each, each with its Jacobian's p runs, and the uncertainty's
    Jacobian; each run at its plan's samples and its engine's cost (`estimate_run_s`). Returns
    the line stating them."""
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


def local_fit(problem: FitProblem, x0: np.ndarray):
    """scipy.optimize.least_squares from `x0` inside the box (trf, x scaled by the ranges)."""
    from scipy.optimize import least_squares

    return least_squares(
        problem.residual, x0, jac=problem.jacobian, bounds=(problem.lower, problem.upper),
        method="trf", x_scale=problem.upper - problem.lower, xtol=TOLERANCE, ftol=TOLERANCE,
        gtol=TOLERANCE, max_nfev=problem.max_evaluations,
    )


def best_fit(problem: FitProblem, candidates: list[np.ndarray]):
    """The lowest-cost converged local fit; RunFailure, saying how far it got, if none."""
    fits = [local_fit(problem, x0) for x0 in candidates]
    converged = [f for f in fits if f.status > 0]
    if not converged:
        best = min(fits, key=lambda f: f.cost)
        shown = ", ".join(f"{v:.6g}" for v in best.x)
        raise RunFailure(
            f"the fit did not converge: after {problem.setup.runs} model runs the best of "
            f"{len(fits)} local fits stopped at ({shown}) with cost {best.cost:.6g} "
            f"({best.message}); narrow the ranges, give a start, or fit fewer parameters"
        )
    return min(converged, key=lambda f: f.cost)


def identifiable_set(jac: np.ndarray, names: list[str]) -> tuple[list[int], dict, float]:
    """(indices the data identifies, {index: why not}, condition number of the column-scaled
    J over the non-zero columns)."""
    norms = np.linalg.norm(jac, axis=0)
    reasons = {j: "the output does not depend on it (its column of the Jacobian is zero)"
               for j in range(len(names)) if not norms[j] > 1e-12 * max(norms.max(), 1e-300)}
    keep = [j for j in range(len(names)) if j not in reasons]
    condition = math.inf if not keep else _condition(jac[:, keep] / norms[keep])
    while len(keep) > 1:
        scaled = jac[:, keep] / norms[keep]
        _, s, vt = np.linalg.svd(scaled, full_matrices=False)
        if s[0] <= CONDITION_LIMIT * s[-1]:
            break
        worst = keep[int(np.argmax(np.abs(vt[-1])))]
        partners = [names[j] for j, v in zip(keep, vt[-1], strict=True)
                    if j != worst and abs(v) > 0.1]
        reasons[worst] = (f"the data cannot tell it from {', '.join(partners) or 'the others'} "
                          f"(condition number above {CONDITION_LIMIT:g})")
        keep.remove(worst)
    return keep, reasons, condition


def _condition(scaled: np.ndarray) -> float:
    s = np.linalg.svd(scaled, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


def uncertainty(problem: FitProblem, x: np.ndarray, r: np.ndarray, jac: np.ndarray,
                names: list[str]) -> dict:
    """Standard errors, 95 % intervals and the correlation of the identifiable parameters."""
    from scipy.stats import t as student

    keep, reasons, condition = identifiable_set(jac, names)
    n_eff = int(np.count_nonzero(problem.weights > 0))
    dof = n_eff - len(keep)
    s2 = float(r @ r) / dof
    stderr, ci = {}, {}
    cov = np.zeros((0, 0))
    if keep:
        _, s, vt = np.linalg.svd(jac[:, keep], full_matrices=False)
        cov = s2 * (vt.T / s**2) @ vt
        quantile = float(student.ppf(0.975, dof))
        for k, j in enumerate(keep):
            se = float(math.sqrt(max(cov[k, k], 0.0)))
            width = problem.upper[j] - problem.lower[j]
            if 2.0 * quantile * se > width:
                reasons[j] = "its 95 % interval is wider than its whole range"
                continue
            stderr[j], ci[j] = se, (float(x[j] - quantile * se), float(x[j] + quantile * se))
    d = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(np.outer(d, d) > 0, cov / np.outer(d, d), 0.0)
    np.fill_diagonal(corr, 1.0)
    return {"keep": keep, "reasons": reasons, "condition": condition, "dof": dof,
            "sigma": math.sqrt(s2), "stderr": stderr, "ci": ci, "correlation": corr}


def fit_parameters(problem: FitProblem, ranges, x: np.ndarray, stats: dict) -> dict:
    """The `FitParameter` of each range."""
    out = {}
    for j, (name, low, high) in enumerate(ranges):
        width = high - low
        bound = ("lower" if x[j] - low <= AT_BOUND * width else
                 "upper" if high - x[j] <= AT_BOUND * width else None)
        out[name] = FitParameter(
            name, float(x[j]), float(problem.start[j]), (low, high), stats["stderr"].get(j),
            stats["ci"].get(j), j not in stats["reasons"], stats["reasons"].get(j, ""), bound)
    return out
