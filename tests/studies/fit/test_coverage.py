"""Coverage of the Wald intervals, per engine: traces made by that engine with seeded noise,
fitted by it; for each parameter the count of 95 % intervals holding the truth must lie in the
99 % binomial region for the number of traces (two-sided, 0.5 % below and above).

MuJoCo: force-plate trials (quiet stance, push, flight; A, omega and the time zero fitted, the
weight read from the quiet stance). Bond graph: the paper scenario's tendon force in the quick
suite (a run is ~10 ms), the plate trials under ``slow`` (a run is ~0.15 s). At least 200
traces under ``slow``, 20 in the quick suite."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binom

from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.fit.fitting import fit
from mtc_mujoco.studies.fit.synthetic import synthetic_trial, write_trial_csv
from mtc_mujoco.studies.fit.trials import fit_trials

PLATE_TRUE = {"force_amplitude_N": 1100.0, "force_frequency_rad_per_s": 6.0,
              "time_zero_s": 0.3}
PAPER_TRUE = {"force_amplitude_N": 1000.0, "force_frequency_rad_per_s": 5.5}
PAPER_RANGES = {"force_amplitude_N": (500.0, 1200.0), "force_frequency_rad_per_s": (3.0, 8.0)}


def region(n: int) -> tuple[int, int]:
    """The 99 % binomial region of n 95 % intervals: P(X < low) <= 0.5 %, P(X > high) <= 0.5 %."""
    low, high = int(binom.ppf(0.005, n, 0.95)), int(binom.isf(0.005, n, 0.95))
    assert binom.cdf(low - 1, n, 0.95) <= 0.005 and binom.sf(high, n, 0.95) <= 0.005
    return low, high


def _check(counts: dict[str, int], n: int) -> None:
    low, high = region(n)
    print(f"coverage of {n} traces: {counts}, 99 % region [{low}, {high}]")  # for -s
    assert all(low <= c <= high for c in counts.values()), (counts, n, (low, high))


def _plate(engine: str, seed: int):
    eq1 = {k: v for k, v in PLATE_TRUE.items() if k != "time_zero_s"}
    return synthetic_trial(engine, body_weight_N=450.0, quiet_s=PLATE_TRUE["time_zero_s"],
                           noise_N=3.0, seed=seed, **eq1)


def _covered(result, truth: dict[str, float]) -> dict[str, bool]:
    return {n: result.parameters[n].ci95[0] <= v <= result.parameters[n].ci95[1]
            for n, v in truth.items()}


def _plate_counts(engine: str, n: int, tmp_path) -> dict[str, int]:
    paths = [write_trial_csv(tmp_path / f"{engine}_{s}.csv", _plate(engine, s),
                             headers=("time_s", "Fz_kN")) for s in range(n)]
    fits = fit_trials(paths, engine=engine, starts=0, profile=False)
    counts = dict.fromkeys(PLATE_TRUE, 0)
    for _, result in fits:
        for name, inside in _covered(result, PLATE_TRUE).items():
            counts[name] += inside
    return counts


def _paper_counts(engine: str, n: int) -> dict[str, int]:
    ts = simulate("paper", engine, **PAPER_TRUE).timeseries
    t = np.arange(550) / 1000.0
    clean = np.interp(t, ts["time_s"], ts["tendon_force_N"])
    counts = dict.fromkeys(PAPER_TRUE, 0)
    for seed in range(n):
        noisy = clean + np.random.default_rng(seed).normal(0.0, 5.0, t.size)
        result = fit(Measurement(t, noisy, "tendon_force", "N"), "tendon_force_N",
                     PAPER_RANGES, engine=engine, starts=0, profile=False)
        for name, inside in _covered(result, PAPER_TRUE).items():
            counts[name] += inside
    return counts


def test_region_of_20_and_200_traces():
    assert region(20) == (16, 20) and region(200) == (181, 197)


def test_mujoco_plate_trials_cover_at_95_percent(tmp_path):
    _check(_plate_counts("mujoco", 20, tmp_path), 20)


def test_bond_graph_tendon_forces_cover_at_95_percent():
    _check(_paper_counts("bondgraph", 20), 20)


@pytest.mark.slow
def test_mujoco_plate_trials_cover_at_95_percent_over_200(tmp_path):
    _check(_plate_counts("mujoco", 200, tmp_path), 200)


@pytest.mark.slow
def test_bond_graph_plate_trials_cover_at_95_percent_over_200(tmp_path):
    _check(_plate_counts("bondgraph", 200, tmp_path), 200)


@pytest.mark.slow
def test_bond_graph_tendon_forces_cover_at_95_percent_over_200():
    _check(_paper_counts("bondgraph", 200), 200)
