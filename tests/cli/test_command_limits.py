"""One estimate and one limit per command, from its plans before any work: a sweep, a
sensitivity study, the step studies and the render benchmark are refused above an hour in all
without --allow-long; a sweep's grid is sized before any value is made; a limit's message prints
the digits that make it true."""

from __future__ import annotations

import tracemalloc

import pytest

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.run_options import check_duration
from mtc_mujoco.engines.registry import estimate_plans_s, make_plan
from mtc_mujoco.studies.sweep import run as sweep


def _error(capsys) -> str:
    lines = [line for line in capsys.readouterr().err.splitlines() if "error:" in line]
    assert len(lines) == 1, lines
    return lines[0]


def test_a_huge_range_is_refused_before_its_values_are_made(tmp_path, capsys):
    out = tmp_path / "sweep"
    args = ["sweep", "--engine", "analytic", "--grid", "body_mass_kg=1:2:100000000000"]
    tracemalloc.start()
    try:
        assert main([*args, "--out", str(out)]) == 2
        peak_bytes = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak_bytes < 2**30  # the values' list would be 3.8 GB: refused before it is made
    assert "N = 100000000000 is more than a sweep's 100000 variants" in _error(capsys)
    assert not out.exists()


def test_a_grid_is_sized_by_the_product_of_its_counts(tmp_path, capsys):
    out = tmp_path / "sweep"
    args = ["sweep", "--engine", "analytic", "--grid", "body_mass_kg=30:60:1000"]
    args += ["--grid", "junction_mass_kg=0.05:0.1:1000", "--out", str(out)]
    assert main(args) == 2
    assert "the grid has 1000000 variants, more than 100000" in _error(capsys)
    assert not out.exists()


def test_a_limit_message_prints_the_digits_that_make_it_true():
    with pytest.raises(ArgumentError, match=r" 10\.000001 s exceeds the limit of 10 s$"):
        check_duration(10.000001, True, 1.0)
    with pytest.raises(ArgumentError, match=r"10\.000000000000002 s exceeds"):
        check_duration(10.000000000000002, True, 1.0)


def test_a_sweep_estimate_is_each_variants_own_in_any_order():
    # A Hill variant's bond graph runs on the numeric engine, ~100x an Eq. 1 run: the estimate
    # is the sum of each variant's own, whichever comes first (exact to 1e-12 relative).
    base = make_plan("paper", "bondgraph")
    for models in (["hill", "eq1"], ["eq1", "hill"]):
        grid = sweep.expand_grid([("muscle_model", models)])
        plans = sweep.variant_plans(base, sweep.variant_parameters(grid, base.params), grid)
        singles = [estimate_plans_s([plan]) for plan in plans]
        assert estimate_plans_s(plans) == pytest.approx(sum(singles), rel=1e-12)
        assert max(singles) > 50 * min(singles)  # the two costs differ, so order would show
    assert estimate_plans_s(list(reversed(plans))) == pytest.approx(sum(singles), rel=1e-12)


def test_a_long_sensitivity_study_needs_allow_long(tmp_path, capsys):
    out = tmp_path / "sens"
    args = ["sensitivity", "--engine", "bondgraph", "--set", "muscle_model=hill", "--range",
            "body_mass_kg=30:60", "--samples", "4096", "--out", str(out)]
    assert main(args) == 2
    line = _error(capsys)
    assert "8192 distinct points, estimated" in line and "pass --allow-long" in line
    assert "--samples" in line and "<" not in line
    assert not out.exists()  # refused before any folder is made


def test_integrator_study_repeats_multiply_its_runs(tmp_path, capsys):
    args = ["integrator-study", "--repeats", "100000", "--out", str(tmp_path / "plots")]
    assert main(args) == 2
    line = _error(capsys)
    # 5 steps x 3 integrators x (1 + 100000) runs + the reference
    assert "1500016 runs, estimated" in line and "--allow-long" in line and "--repeats" in line


def test_timestep_study_is_limited_as_a_whole(capsys):
    # 300 steps near the 2,000,000-sample limit (0.5712 s / 2.9e-7 s = 1.97 million steps):
    # each run is allowed, all of them are not
    steps = ",".join(f"{2.9e-7 + i * 1e-10:.4e}" for i in range(300))
    assert main(["timestep-study", "--timesteps", steps]) == 2
    line = _error(capsys)
    assert "301 runs, estimated" in line and "--allow-long" in line


def test_render_bench_frames_are_limited(capsys):
    assert main(["render-bench", "--frames", "100000", "--backends", "osmesa"]) == 2
    line = _error(capsys)
    assert "estimated" in line and "--allow-long" in line and "--frames" in line
