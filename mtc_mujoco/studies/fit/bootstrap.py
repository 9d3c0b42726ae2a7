"""The residual bootstrap of a fit, run on every core.

Replicate b is the fitted model plus the weighted residuals drawn with replacement (centred,
scaled by sqrt(n / (n - p)) so that their variance is s^2), divided by the weights; each is
refitted by a local fit from the fit's values. The draws come from one seed through
`numpy.random.SeedSequence.spawn`, one child a replicate, so the intervals do not depend on how
many workers share the replicates. The interval is the 2.5 and 97.5 percentiles of the refits
that converged.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.studies.fit.model import FailureLog
from mtc_mujoco.studies.fit.solve import FitProblem, local_fit, with_data

PERCENTILES = (2.5, 97.5)


@dataclass(frozen=True, kw_only=True)
class Bootstrap:
    """The refits' percentile intervals by index, how many replicates ran, converged and
    failed, the seed and the model runs they took."""

    intervals: dict[int, tuple[float, float]]
    replicates: int
    converged: int
    seed: int
    runs: int
    workers: int

    def as_dict(self) -> dict:
        """As fit.json records it (intervals by parameter are written with each parameter)."""
        return {"kind": "residual bootstrap (centred, scaled by sqrt(n / (n - p)))",
                "replicates": self.replicates, "converged": self.converged, "seed": self.seed,
                "percentiles": list(PERCENTILES), "model_runs": self.runs,
                "workers": self.workers}


def replicate_data(problem: FitProblem, model: np.ndarray, dof: int, count: int,
                   seed: int) -> list[np.ndarray]:
    """The `count` replicates' data (module doc), seeded."""
    w = problem.weights
    used = w > 0
    e = (w * (model - problem.data))[used]
    e = (e - e.mean()) * np.sqrt(e.size / dof)
    out = []
    for child in np.random.SeedSequence(seed).spawn(count):
        drawn = np.random.default_rng(child).choice(e, size=e.size, replace=True)
        y = np.array(problem.data, dtype=float)
        y[used] = model[used] - drawn / w[used]
        out.append(y)
    return out


def _refit(problem: FitProblem, x: np.ndarray, datasets: list[np.ndarray]) -> tuple[list, int]:
    """The refitted values of each replicate (None where the refit did not converge), and the
    model runs made."""
    values = []
    before = problem.setup.runs
    for y in datasets:
        fitted = local_fit(with_data(problem, y), x)
        values.append(None if fitted is None or fitted.status <= 0 else np.array(fitted.x))
    return values, problem.setup.runs - before


def _detached(problem: FitProblem) -> FitProblem:
    """A copy whose model setup starts with an empty run cache and its own counts (for a
    worker)."""
    setup = dataclasses.replace(problem.setup, cache={}, runs=0, failures=FailureLog())
    return dataclasses.replace(problem, setup=setup, cache={})


def default_workers(workers: int | None) -> int:
    """The worker processes: as given (checked with the options), else one per core."""
    return workers if workers is not None else os.cpu_count() or 1


def bootstrap(problem: FitProblem, x: np.ndarray, model: np.ndarray, dof: int, count: int,
              seed: int, workers: int | None) -> Bootstrap:
    """`count` residual-bootstrap refits (module doc) on `workers` processes."""
    datasets = replicate_data(problem, model, dof, count, seed)
    n_workers = min(default_workers(workers), count)
    if n_workers <= 1:
        values, runs = _refit(problem, x, datasets)
    else:
        from mtc_mujoco.studies.sweep.workers import executor

        chunks = [datasets[i::n_workers] for i in range(n_workers)]
        detached = _detached(problem)
        with executor(n_workers) as pool:
            parts = list(pool.map(_refit, [detached] * n_workers, [x] * n_workers, chunks))
        values = [None] * count
        for i, (chunk_values, _) in enumerate(parts):
            values[i::n_workers] = chunk_values
        runs = sum(r for _, r in parts)
    good = np.array([v for v in values if v is not None])
    intervals = {}
    if len(good) >= 2:
        low, high = np.percentile(good, PERCENTILES, axis=0)
        intervals = {j: (float(low[j]), float(high[j])) for j in range(len(x))}
    return Bootstrap(intervals=intervals, replicates=count, converged=len(good), seed=seed,
                     runs=runs, workers=n_workers)
