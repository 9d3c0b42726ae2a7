"""A fit's three kinds of 95 % interval, and which parameters the data identifies.

* Wald: cov = s^2 (J^T J)^-1 from the central-difference Jacobian J of the weighted residual at
  the fit (s^2 = RSS / (n - p)), value +- t_{0.975, n-p} stderr.
* Profile likelihood: the values v of a parameter at which the least RSS with it held at v
  (the others refitted) exceeds the fit's by s^2 t^2_{0.975, n-p}, the F test of lmfit's
  `conf_interval` with one parameter fixed; an end that reaches the range's bound is the bound.
* Residual bootstrap (`bootstrap`): refits to the fitted model plus the weighted residuals
  drawn with replacement (centred, scaled by sqrt(n / (n - p))), seeded; the 2.5 and 97.5
  percentiles. It assumes the residuals independent, which the verdict's serial test checks.

A parameter is not identifiable when its column of J is zero, when it is set aside while the
condition number of J with unit-norm columns exceeds `CONDITION_LIMIT` (the one with the largest
share of the direction the data does not see, in turn), or when its Wald interval is wider than
its range. A parameter that shares that direction with one set aside gets no Wald interval (it
would hold the other fixed, as if known): its profile interval, refitting the other over its
range, is its interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.studies.fit.solve import FitProblem, held_fit

# Above this condition number the smallest singular value of the unit-column J is within four
# decades of its largest: a direction the data sees 1e4 times less than the best one.
CONDITION_LIMIT = 1e4
PARTNER_SHARE = 0.1  # a parameter shares the unseen direction when its component exceeds this
AGREEMENT = 0.2  # interval ends that differ by more than a fifth of the Wald's are reported
PROFILE_TOLERANCE = 0.01  # a profile end is where z reaches the quantile to this fraction
PROFILE_STEPS = 24  # refits a side at most
BRACKET = 1e-3  # an end whose bracket is this fraction of its range is found
LEVEL = 0.95


@dataclass(frozen=True, kw_only=True)
class Wald:
    """The Jacobian's intervals: the identifiable indices `keep`, why the others are not,
    the condition number, degrees of freedom, s, the quantile, standard errors and intervals
    by index, those identifiable whose Wald interval is withheld (`withheld`: it would hold
    an unidentifiable one fixed), and the correlation of `keep`."""

    keep: list[int]
    reasons: dict[int, str]
    condition: float
    dof: int
    sigma: float
    quantile: float
    stderr: dict[int, float] = field(default_factory=dict)
    ci: dict[int, tuple[float, float]] = field(default_factory=dict)
    withheld: set[int] = field(default_factory=set)
    correlation: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))


def identifiable_set(jac: np.ndarray, names: list[str]) -> tuple[list[int], dict[int, str],
                                                                 float, set[int]]:
    """(indices the data identifies, {index: why not}, condition number of the unit-column J,
    the identifiable indices that share an unseen direction with one set aside)."""
    norms = np.linalg.norm(jac, axis=0)
    reasons = {j: "the output does not depend on it (its column of the Jacobian is zero)"
               for j in range(len(names)) if not norms[j] > 1e-12 * max(norms.max(), 1e-300)}
    keep = [j for j in range(len(names)) if j not in reasons]
    condition = math.inf if not keep else _condition(jac[:, keep] / norms[keep])
    partners: set[int] = set()
    while len(keep) > 1:
        _, s, vt = np.linalg.svd(jac[:, keep] / norms[keep], full_matrices=False)
        if s[0] <= CONDITION_LIMIT * s[-1]:
            break
        worst = keep[int(np.argmax(np.abs(vt[-1])))]
        shared = {j for j, v in zip(keep, vt[-1], strict=True)
                  if j != worst and abs(v) > PARTNER_SHARE}
        reasons[worst] = (f"the data cannot tell it from "
                          f"{', '.join(names[j] for j in sorted(shared)) or 'the others'} "
                          f"(condition number above {CONDITION_LIMIT:g})")
        partners |= shared
        keep.remove(worst)
    return keep, reasons, condition, partners - set(reasons)


def _condition(scaled: np.ndarray) -> float:
    s = np.linalg.svd(scaled, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


def wald(problem: FitProblem, x: np.ndarray, r: np.ndarray, jac: np.ndarray,
         names: list[str], held: tuple[np.ndarray, float] | None = None) -> Wald:
    """The Wald intervals (module doc) at the fit `x` with residual `r` and Jacobian `jac`;
    ``held``: (d residual / d q, var q) of a quantity q the fit holds at an estimate (the
    quiet stance's weight), whose variance enters the covariance through the fit's
    sensitivity to it, g = -(J^T J)^-1 J^T dr/dq: cov + g g^T var q."""
    from scipy.stats import t as student

    keep, reasons, condition, partners = identifiable_set(jac, names)
    dof = int(np.count_nonzero(problem.weights > 0)) - len(keep)
    s2 = float(r @ r) / dof
    quantile = float(student.ppf(0.5 + LEVEL / 2.0, dof))
    out = Wald(keep=keep, reasons=reasons, condition=condition, dof=dof, sigma=math.sqrt(s2),
               quantile=quantile)
    if not keep:
        return out
    u, s, vt = np.linalg.svd(jac[:, keep], full_matrices=False)
    cov = s2 * (vt.T / s**2) @ vt
    if held is not None:
        g = -(vt.T / s) @ (u.T @ held[0])
        cov = cov + np.outer(g, g) * held[1]
    for k, j in enumerate(keep):
        se = float(math.sqrt(max(cov[k, k], 0.0)))
        if j in partners:
            aside = [names[i] for i in reasons if i not in keep]
            reasons[j] = (f"its Wald interval would hold {', '.join(aside)} fixed, which the "
                          "data cannot identify; its profile interval refits it over its range")
            continue
        if 2.0 * quantile * se > problem.upper[j] - problem.lower[j]:
            reasons[j] = "its 95 % interval is wider than its whole range"
            continue
        out.stderr[j], out.ci[j] = se, (float(x[j] - quantile * se), float(x[j] + quantile * se))
    d = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(np.outer(d, d) > 0, cov / np.outer(d, d), 0.0)
    np.fill_diagonal(corr, 1.0)
    return Wald(keep=keep, reasons=reasons, condition=condition, dof=dof, sigma=out.sigma,
                quantile=quantile, stderr=out.stderr, ci=out.ci, withheld=partners,
                correlation=corr)


@dataclass(frozen=True, kw_only=True)
class Profile:
    """One parameter's profile interval (None where the profile failed), and what bounded it."""

    interval: tuple[float, float] | None
    note: str = ""
    runs: int = 0


def _profile_rss(problem: FitProblem, j: int, v: float, x0: np.ndarray) -> tuple[float,
                                                                                 np.ndarray]:
    """The least RSS with parameter j held at v, and the point it is reached at."""
    if len(x0) == 1:
        x = np.array([v])
        r = problem.residual(x)
        return float(r @ r), x
    fitted, sub = held_fit(problem, {j: v}, x0)
    if fitted is None:
        return math.nan, x0
    return 2.0 * float(fitted.cost), sub.full(fitted.x)


def _side(problem: FitProblem, x: np.ndarray, j: int, rss: float, s2: float, target: float,
          first: float, direction: int) -> tuple[float, str]:
    """One end of the profile interval, where z(v) = sqrt((RSS(v) - RSS) / s^2) reaches the
    quantile: outwards from the fit (z linear in v where the RSS is quadratic, doubling the
    distance where it is flat) until z passes it or the bound holds it, then regula falsi
    inside the bracket."""
    bound = problem.upper[j] if direction > 0 else problem.lower[j]
    inner, outer = (float(x[j]), 0.0), None
    v, start = float(np.clip(x[j] + direction * first, problem.lower[j], problem.upper[j])), x
    moved = ""
    for _ in range(PROFILE_STEPS):
        value, start = _profile_rss(problem, j, v, start)
        if not math.isfinite(value):
            return v, "a refit failed"
        z = math.sqrt(max(value - rss, 0.0) / s2)
        if abs(z - target) <= PROFILE_TOLERANCE * target:
            return v, ""
        side = "inner" if z < target else "outer"
        if side == "inner":
            inner = (v, z)
            if v == bound:
                return v, "reaches the range's bound"
        else:
            outer = (v, z)
        if outer is None:
            distance = (v - x[j]) * (target / z if z > 0.5 * target else 2.0)
            v = float(np.clip(x[j] + distance, problem.lower[j], problem.upper[j]))
            continue
        (vi, zi), (vo, zo) = inner, outer
        if abs(vo - vi) <= BRACKET * (problem.upper[j] - problem.lower[j]):
            return vi, ""  # z jumps across the quantile there: the end, to BRACKET
        # regula falsi, or the bracket's middle where the same end moved twice running (a
        # kinked profile: regula falsi would creep towards the root from one side)
        v = 0.5 * (vi + vo) if side == moved else vi + (vo - vi) * (target - zi) / (zo - zi)
        moved = side
    return v, f"not settled in {PROFILE_STEPS} steps"


def profile(problem: FitProblem, x: np.ndarray, rss: float, w: Wald, j: int) -> Profile:
    """The profile-likelihood interval of parameter j about the fit `x` (module doc)."""
    runs = problem.setup.runs
    s2 = w.sigma**2
    if not s2 > 0.0:
        return Profile(interval=None, note="the residual is zero: no likelihood to profile")
    first = w.quantile * w.stderr[j] if j in w.stderr else \
        0.1 * (problem.upper[j] - problem.lower[j])
    ends, notes = [], []
    for direction in (-1, 1):
        end, note = _side(problem, x, j, rss, s2, w.quantile, first, direction)
        ends.append(end)
        if note:
            notes.append(f"{'lower' if direction < 0 else 'upper'} end {note}")
    problem.residual(x)  # the fit's own point again in the cache
    interval = (float(ends[0]), float(ends[1]))
    return Profile(interval=interval, note="; ".join(notes), runs=problem.setup.runs - runs)


def disagreement(name: str, value: float, reference: tuple[float, float] | None,
                 other: tuple[float, float] | None, kind: str) -> str:
    """A line where an end of `other` lies more than `AGREEMENT` of the Wald half-width away
    from the Wald interval's end, else ""."""
    if reference is None or other is None:
        return ""
    lines = []
    for k, side in ((0, "lower"), (1, "upper")):
        wald_d, other_d = abs(value - reference[k]), abs(value - other[k])
        if wald_d > 0 and abs(other_d - wald_d) > AGREEMENT * wald_d:
            lines.append(f"{side} {100.0 * (other_d / wald_d - 1.0):+.0f} %")
    if not lines:
        return ""
    return f"{name}: the {kind} interval's ends differ from the Wald's by {', '.join(lines)}"
