"""Global sensitivity analysis: the physics it must find, its files, and refused input."""

from __future__ import annotations

import csv

import pytest

from mtc_mujoco.cli.main import main
from mtc_mujoco.studies.sensitivity.analysis import parse_range, run_sensitivity


def _read(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_paper_peak_force_is_set_by_eq1_not_by_the_body(tmp_path):
    """In the paper reading the plate is held (1e8 kg m^2), so the peak tendon force is Eq. 1's
    peak through the tendon law whatever the body's mass: body_mass_kg's total Sobol' index must
    be below 0.01 while force_amplitude_N carries the variance (its total index above 0.5; the
    force is F0 + A at the peak, so A is the only other source of variance here)."""
    out = tmp_path / "sobol"
    report = run_sensitivity(
        "paper", "mujoco", "sobol",
        [("body_mass_kg", 30.0, 60.0), ("force_amplitude_N", 800.0, 1300.0)],
        32, ["tendon_force_peak_N"], out, progress=False,
    )
    rows = {r["parameter"]: r for r in _read(out / "sensitivity.csv")}
    assert list(_read(out / "sensitivity.csv")[0]) == [
        "output", "parameter", "S1", "S1_conf", "ST", "ST_conf"
    ]
    assert float(rows["body_mass_kg"]["ST"]) < 0.01
    assert float(rows["force_amplitude_N"]["ST"]) > 0.5
    assert report.plot_path.stat().st_size > 0
    assert report.runs == 32 * 6
    # Saltelli's design repeats points; each distinct one is one row of the sweep CSV, run once.
    swept = _read(out / "sweep.csv")
    assert report.distinct == report.ran == len(swept) < report.runs
    # Resumable: every point is in the sweep CSV, so a rerun runs nothing.
    again = run_sensitivity(
        "paper", "mujoco", "sobol",
        [("body_mass_kg", 30.0, 60.0), ("force_amplitude_N", 800.0, 1300.0)],
        32, ["tendon_force_peak_N"], out, progress=False,
    )
    assert again.ran == 0 and again.rows == report.rows


def test_free_jump_height_depends_on_body_mass(tmp_path):
    """Free scenario: the same tendon pushes a heavier body off slower (take-off speed ~ impulse
    / mass, height ~ v^2), so 30-50 kg must move the jump height by far more than its sampling
    noise: Morris mu* above 10 % of the mean height and above its own confidence half-width.
    (Every point jumps: 50 kg, 500 N, at 800 N of amplitude still leaves at 0.39 s, 15 mm; 55 kg
    at 800 N and 60 kg at 1000 N stay on the plate through the window.)"""
    out = tmp_path / "morris"
    run_sensitivity(
        "free", "mujoco", "morris",
        [("body_mass_kg", 30.0, 50.0), ("force_amplitude_N", 800.0, 1300.0)],
        4, ["jump_height_m"], out, progress=False,
    )
    table = _read(out / "sensitivity.csv")
    assert list(table[0]) == ["output", "parameter", "mu_star", "mu_star_conf", "sigma"]
    rows = {r["parameter"]: r for r in table}
    heights = [float(r["jump_height_m"]) for r in _read(out / "sweep.csv")]
    mu = float(rows["body_mass_kg"]["mu_star"])
    assert mu > 0.1 * sum(heights) / len(heights)
    assert mu > float(rows["body_mass_kg"]["mu_star_conf"])


@pytest.mark.parametrize(
    "args, message",
    [
        (["--range", "body_mas_kg=30:60"], "unknown parameter 'body_mas_kg'"),
        (["--range", "body_mass_kg=60:30"], "must be below HIGH"),
        (["--range", "body_mass_kg=30:30"], "must be below HIGH"),
        (["--range", "body_mass_kg=30"], "NAME=LOW:HIGH"),
        (["--range", "body_mass_kg=30:60", "--samples", "48"], "power of two"),
        (["--range", "body_mass_kg=30:60", "--outputs", "peak"], "unknown output 'peak'"),
        (["--range", "body_mass_kg=30:60", "--method", "fast"], "unknown --method 'fast'"),
        (["--range", "body_mass_kg=-5:60"], "body_mass_kg"),
    ],
)
def test_bad_input_is_refused_before_any_work(tmp_path, capsys, args, message):
    out = tmp_path / "never"
    assert main(["sensitivity", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_parse_range():
    assert parse_range("body_mass_kg=30:60") == ("body_mass_kg", 30.0, 60.0)
    with pytest.raises(ValueError, match="tendon_law is a choice"):
        parse_range("tendon_law=1:2")
