"""The model's band: the in-vivo sources' spreads drawn, seeded, and turned into the fields of
a draw; the band's summary of real runs, a failed draw left out and counted."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.presets import isometric_line_force_per_newton
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.studies.kawakami import band
from mtc_mujoco.studies.kawakami.options import KawakamiOptions


def test_the_draws_have_the_sources_mean_and_spread():
    # 200 000 draws: the sample mean's standard error is SD / sqrt(N) = 0.22 % of the SD, so
    # 2 % of the mean and 2 % of the SD are over 5 standard errors (a wrong spread fails)
    force, stiffness = band.draw_sources(200_000, seed=1)
    assert_allclose(np.mean(force), 3500.0, rtol=0.02 * 600 / 3500)
    assert_allclose(np.std(force), 600.0, rtol=0.02)
    assert_allclose(np.mean(stiffness), 430e3, rtol=0.02 * 200 / 430)
    assert_allclose(np.std(stiffness), 200e3, rtol=0.02)
    assert np.all(stiffness > 0)  # log-normal: no negative stiffness


def test_the_draws_are_seeded():
    one, two = band.draw_sources(8, seed=3), band.draw_sources(8, seed=3)
    assert all(np.array_equal(a, b) for a, b in zip(one, two, strict=True))
    assert not np.array_equal(one[0], band.draw_sources(8, seed=4)[0])


def test_a_draw_sets_the_muscle_and_the_tendon_it_was_drawn_for():
    # F_max pulls the draw's force at the start length; the scaled paper law's tangent
    # stiffness at 3.5 kN, 2 sqrt(k2 F), is the draw's (closed forms: 1e-12)
    fields = band.draw_fields(3000.0, 500e3)
    params = Parameters.preset("in-vivo").replace(**fields)
    isometric = isometric_line_force_per_newton(params) * params.hill_max_isometric_force_N
    assert_allclose(isometric, 3000.0, rtol=1e-12)
    k = 2.0 * math.sqrt(params.tendon_quadratic_stiffness_N_per_m2 * 3500.0)
    assert_allclose(k, 500e3, rtol=1e-12)


def test_the_band_of_a_few_real_runs_and_a_failed_draw():
    # real MuJoCo runs of 3 draws, the second one's CM row replaced by a failure: the band
    # is of the 2 others, the failure counted and named (percentiles of 2 values lie between
    # them)
    from mtc_mujoco.studies.sweep.batches import run_batch

    options = KawakamiOptions(samples=3, seed=2)
    rows = run_batch(band.band_plans(options))
    rows[3] = BatchRow(rows[3].plan, error="diverged at t = 0.1 s")
    result = band.summarise(rows, options)
    assert (result.samples, result.failed, result.first_error) == (3, 1, "diverged at t = 0.1 s")
    for k, movement in enumerate(("nocm", "cm")):
        values = [rows[i].summary["tendon_force_peak_N"] for i in (k, 4 + k)]
        stats = result.force_N[movement]
        assert min(values) <= stats.p16 <= stats.p50 <= stats.p84 <= max(values)
    with pytest.raises(RunFailure, match="none of the band's 1 draws ran"):
        band.summarise([BatchRow(rows[0].plan, error="x"), rows[1]], options)
