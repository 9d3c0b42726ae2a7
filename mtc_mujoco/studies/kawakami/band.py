"""The model's band: the in-vivo preset's sources' spreads propagated through the protocol.

A seeded Monte Carlo: each draw is a subject of the sources, a maximal Achilles tendon force
from Peltonen et al.'s (2010) 3.5 +- 0.6 kN (normal) and a tendon whose tangent stiffness at
3.5 kN is drawn from their 430 +- 200 N/mm (log-normal with that mean and SD: a stiffness is
positive, and a normal of this spread puts 1.6 % of the draws below zero), the two independent
(the sources give no correlation). The muscle's F_max follows the force as the preset's does;
the tendon is the paper's quadratic law scaled by (k / k_paper)^2, k_paper its 234 N/mm at
3.5 kN. Each draw runs NoCM and CM at its own 40 % load on MuJoCo, through the sweep's batch
machinery on every core (`studies.sweep.run.run_batch`), and the band is the draws' central
68 % (the 16th to 84th percentiles, what mean +- SD covers of a normal) of the peaks over the
run.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.presets import (
    PELTONEN_MAX_TENDON_FORCE_N,
    PELTONEN_MAX_TENDON_FORCE_SD_N,
    PELTONEN_STIFFNESS_N_PER_M,
    PELTONEN_STIFFNESS_SD_N_PER_M,
    isometric_line_force_per_newton,
    paper_tangent_stiffness_N_per_m,
)
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.studies.kawakami.options import KawakamiOptions
from mtc_mujoco.studies.kawakami.protocol import MOVEMENTS, preset_muscle, protocol_plan

BAND_PRESET = "in-vivo"
PEAK_KEYS = ("tendon_force_peak_N", "tendon_elongation_peak_mm")
BAND_ENGINE = "mujoco"
PERCENTILES = (100 * 0.15866, 50.0, 100 * 0.84134)  # the normal's mean -+ 1 SD
DISTRIBUTIONS = (
    "maximal tendon force ~ normal(3.5 kN, 0.6 kN); tendon tangent stiffness at 3.5 kN ~ "
    "log-normal of mean 430 N/mm and SD 200 N/mm (Peltonen et al. 2010), independent"
)


@dataclass(frozen=True, kw_only=True)
class BandStats:
    """One output's spread over the draws: the 16th, 50th and 84th percentiles, mean and SD,
    in the output's unit."""

    p16: float
    p50: float
    p84: float
    mean: float
    sd: float

    @classmethod
    def of(cls, values: np.ndarray) -> BandStats:
        """The statistics of ``values`` (finite)."""
        low, mid, high = np.percentile(values, PERCENTILES)
        return cls(p16=float(low), p50=float(mid), p84=float(high), mean=float(np.mean(values)),
                   sd=float(np.std(values, ddof=1)) if len(values) > 1 else 0.0)


@dataclass(frozen=True, kw_only=True)
class ModelBand:
    """The band of each movement's peak tendon force [N] and elongation [mm] over the run, from
    ``samples`` draws (``seed``) of which ``failed`` did not run (the first error named)."""

    preset: str
    engine: str
    samples: int
    seed: int
    failed: int
    first_error: str | None
    distributions: str
    force_N: dict[str, BandStats]
    elongation_mm: dict[str, BandStats]


def draw_sources(samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``samples`` draws of (maximal tendon force [N], tangent stiffness at 3.5 kN [N/m]),
    seeded (numpy's default generator)."""
    rng = np.random.default_rng(seed)
    force = rng.normal(PELTONEN_MAX_TENDON_FORCE_N, PELTONEN_MAX_TENDON_FORCE_SD_N, samples)
    mean, sd = PELTONEN_STIFFNESS_N_PER_M, PELTONEN_STIFFNESS_SD_N_PER_M
    sigma = math.sqrt(math.log1p((sd / mean) ** 2))
    stiffness = rng.lognormal(math.log(mean) - 0.5 * sigma**2, sigma, samples)
    return force, stiffness


def draw_fields(force_N: float, stiffness_N_per_m: float) -> dict[str, float]:
    """The Parameters fields of one draw: F_max from the force, the paper's k2 scaled so that
    its tangent stiffness at 3.5 kN is the draw's."""
    base = preset_muscle(BAND_PRESET)
    k_paper = paper_tangent_stiffness_N_per_m(base, PELTONEN_MAX_TENDON_FORCE_N)
    return {
        "hill_max_isometric_force_N": force_N / isometric_line_force_per_newton(base),
        "tendon_quadratic_stiffness_N_per_m2":
            base.tendon_quadratic_stiffness_N_per_m2 * (stiffness_N_per_m / k_paper) ** 2,
    }


def band_plans(options: KawakamiOptions) -> list[RunPlan]:
    """Every draw's NoCM and CM plans, in draw order (NoCM, CM, NoCM, ...)."""
    force, stiffness = draw_sources(options.samples, options.seed)
    return [protocol_plan(BAND_PRESET, movement, BAND_ENGINE, options, **draw_fields(f, k))
            for f, k in zip(force, stiffness, strict=True) for movement in MOVEMENTS]


def run_band(options: KawakamiOptions,
             advance: Callable[[int], None] | None = None) -> ModelBand:
    """Run the draws (`band_plans`) in batches on ``options.threads`` worker processes (every
    core by default) and summarise the peaks; `advance(n)` after each batch."""
    from mtc_mujoco.studies.sweep.batches import default_batch, run_batch
    from mtc_mujoco.studies.sweep.workers import check_workers, executor

    plans = band_plans(options)
    workers = (os.cpu_count() or 1) if options.threads is None else check_workers(
        "threads", options.threads)
    size = default_batch(BAND_ENGINE, len(plans), workers)
    batches = [plans[i:i + size] for i in range(0, len(plans), size)]
    rows: list[BatchRow] = []
    if workers == 1 or len(batches) == 1:
        for batch in batches:
            rows += run_batch(batch)
            if advance is not None:
                advance(len(batch))
    else:
        with executor(workers) as pool:
            for batch, done in zip(batches, pool.map(run_batch, batches), strict=True):
                rows += done
                if advance is not None:
                    advance(len(batch))
    return summarise(rows, options)


def summarise(rows: list[BatchRow], options: KawakamiOptions) -> ModelBand:
    """The band of the rows (NoCM, CM of each draw in turn); a draw whose movement failed is
    left out of both (counted, the first error named); RunFailure if none ran."""
    pairs = [rows[i:i + len(MOVEMENTS)] for i in range(0, len(rows), len(MOVEMENTS))]
    good = [pair for pair in pairs if all(_finite_peaks(row) for row in pair)]
    errors = [row.error or "a peak is not a finite number" for pair in pairs for row in pair
              if not _finite_peaks(row)]
    if not good:
        raise RunFailure(f"none of the band's {len(pairs)} draws ran (first: {errors[0]})")

    def stats(key: str, k: int) -> BandStats:
        return BandStats.of(np.array([_peak(pair[k], key) for pair in good]))

    return ModelBand(
        preset=BAND_PRESET, engine=BAND_ENGINE, samples=len(pairs), seed=options.seed,
        failed=len(pairs) - len(good), first_error=errors[0] if errors else None,
        distributions=DISTRIBUTIONS,
        force_N={m: stats("tendon_force_peak_N", k) for k, m in enumerate(MOVEMENTS)},
        elongation_mm={m: stats("tendon_elongation_peak_mm", k) for k, m in enumerate(MOVEMENTS)},
    )


def _finite_peaks(row: BatchRow) -> bool:
    """Whether the row ran and both its peaks are finite numbers."""
    if not row.ok or row.summary is None:
        return False
    values = (row.summary.get(key) for key in PEAK_KEYS)
    return all(isinstance(v, float | int) and math.isfinite(v) for v in values)


def _peak(row: BatchRow, key: str) -> float:
    """A finite row's peak ``key`` (`_finite_peaks` holds)."""
    assert row.summary is not None
    return float(row.summary[key])
