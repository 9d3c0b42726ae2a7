"""A sweep range's points: decimal ends give the decimals they name, run and written as such."""

from __future__ import annotations

import csv

from mtc_mujoco.studies.sweep.grid import GRID_DIGITS, grid_points, parse_param_spec


def test_decimal_ends_give_decimal_points():
    # Binary arithmetic makes 0.02 + 9 * 0.02 0.19999999999999998; the grid rounds each point to
    # 12 significant digits, so it is the float nearest the decimal 0.2 (equality is exact).
    _, values = parse_param_spec("junction_mass_kg=0.02:0.2:10")
    assert values == [0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2]
    assert grid_points(0.0, 1.0, 6) == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]  # numpy: 0.6000000000000001
    assert grid_points(30.0, 60.0, 7) == [30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0]
    assert grid_points(-1.0, 1.0, 3) == [-1.0, 0.0, 1.0]


def test_ends_are_kept_and_points_stay_evenly_spaced():
    values = grid_points(0.15, 0.2501, 7)
    assert values[0] == 0.15 and values[-1] == 0.2501
    steps = [b - a for a, b in zip(values, values[1:], strict=False)]
    # Rounding to 12 digits moves a point by at most 5e-13 of its size: even steps to 1e-11.
    assert max(steps) - min(steps) < 1e-11


def test_a_range_too_narrow_for_the_rounding_is_left_unrounded():
    values = grid_points(1.0, 1.0 + 1e-13, 3)  # 12 digits would merge the points
    assert len(set(values)) == 3 and f"{values[1]:.{GRID_DIGITS}g}" == "1"


def test_a_sweep_runs_and_writes_the_decimal_points(tmp_path):
    import mtc_mujoco

    _, values = parse_param_spec("force_amplitude_N=0.1:0.3:3")
    report = mtc_mujoco.sweep("paper", "analytic", [("force_amplitude_N", values)], tmp_path,
                              plots=None)
    with open(report.csv_path) as handle:
        cells = [row["force_amplitude_N"] for row in csv.DictReader(handle)]
    assert cells == ["0.1", "0.2", "0.3"]  # as written, not 0.30000000000000004
