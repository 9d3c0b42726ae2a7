"""The paper's two readings of a force-plate trace: the package's own free jump gives back its
tendon force under the toe pivot and the ankle-pivot figures the report prints; the command
line writes the table, the plot and the fit, and refuses what cannot be read."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose
from recordings import write_csv

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.measurement import from_arrays
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.fit.estimate import COLUMNS, estimate
from mtc_mujoco.studies.fit.outputs import fit

# A start away from Table 1's constants: the fit has to find them.
AWAY = {"force_amplitude_N": 1000.0, "force_offset_N": 1500.0, "force_frequency_rad_per_s": 6.0}


@pytest.fixture(scope="module")
def free_jump():
    """MuJoCo's free jump with Table 1 and Eq. 1 (the package's own), to take-off."""
    return simulate("free", "mujoco")


def test_own_free_jump_gives_back_its_tendon_force_and_the_ankle_readings(free_jump):
    ts = free_jump.timeseries
    e = estimate(from_arrays(ts["time_s"], ts["toe_reaction_force_N"], "toe_force_N"),
                 start=AWAY, starts=0)
    # Toe pivot: the fit recovers Eq. 1 (the trace is the model's own, noise-free, so it
    # stops at xtol 1e-10 of the ranges) and its tendon force is the run's: to 1e-7 of the
    # peak (the parameters' remaining 1e-10 relative error, times the force's sensitivity).
    for name, value in (("force_amplitude_N", 1300.0), ("force_offset_N", 1300.0),
                        ("force_frequency_rad_per_s", 5.5)):
        assert e.fitted[name] == pytest.approx(value, rel=1e-8)
    n = e.peaks["rows"]
    assert n == ts["time_s"].size  # every sample is in contact (the trace ends at take-off)
    peak = free_jump.summary["tendon_force_peak_N"]
    assert_allclose(e.table["tendon_force_toe_pivot_N"], ts["tendon_force_N"], atol=1e-7 * peak)
    assert e.peaks["tendon_force_toe_pivot_peak_N"] == pytest.approx(peak, rel=1e-7)
    # Ankle pivot: l1 / (l2 - l1) = 0.15 / 0.05 = 3 times the peak toe force, and the inverted
    # lever a third of it, computed here from the trace (to rounding).
    r_peak = np.max(ts["toe_reaction_force_N"])
    assert e.peaks["tendon_force_ankle_pivot_N"] == pytest.approx(3.0 * r_peak, rel=1e-14)
    assert e.peaks["tendon_force_ankle_pivot_inverted_lever_N"] == pytest.approx(r_peak / 3.0,
                                                                               rel=1e-14)
    assert_allclose(e.table["tendon_force_ankle_pivot_N"], 3.0 * ts["toe_reaction_force_N"],
                    rtol=1e-14)


def test_the_ankle_pivot_figures_are_the_reports(tmp_path):
    # The report's ankle-pivot section prints the bond graph's ankle-pivot run: 3R = 2599.9 N
    # and R/3 = 288.9 N. The same toe force read by estimate gives those figures; its toe-pivot
    # column comes from a fit folder (a fit of the paper scenario's tendon force).
    run = simulate("paper", "bondgraph", pivot="ankle")
    ts = run.timeseries
    tendon = simulate("paper", "analytic", timestep_s=1e-3).timeseries
    fit(from_arrays(tendon["time_s"], tendon["tendon_force_N"], "tendon_force_N"),
        "tendon_force_N", {"force_amplitude_N": (1000.0, 1300.0)}, engine="analytic",
        timestep_s=1e-3, starts=0, out=tmp_path / "fit")
    e = estimate(from_arrays(ts["time_s"], ts["toe_reaction_force_N"], "toe_force_N"),
                 fit_dir=tmp_path / "fit")
    s = run.summary
    # The same product of the same doubles (the report rounds them to 0.1 N).
    assert e.peaks["tendon_force_ankle_pivot_N"] == pytest.approx(
        s["tendon_force_from_toe_force_N"], rel=1e-15)
    assert e.peaks["tendon_force_ankle_pivot_inverted_lever_N"] == pytest.approx(
        s["tendon_force_from_toe_force_inverted_lever_N"], rel=1e-15)
    assert f"{e.peaks['tendon_force_ankle_pivot_N']:.1f}" == "2599.9"
    assert f"{e.peaks['tendon_force_ankle_pivot_inverted_lever_N']:.1f}" == "288.9"


def test_the_command_line_writes_the_table_the_plot_and_the_fit(free_jump, tmp_path, capsys):
    ts = free_jump.timeseries
    data = write_csv(tmp_path / "jump.csv", ts["time_s"], {"toe_force_N":
                                                           ts["toe_reaction_force_N"]})
    out = tmp_path / "est"
    starts = [f"--start={k}={v!r}" for k, v in AWAY.items()]
    assert main(["estimate", "--data", str(data), "--starts", "0", *starts,
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "ankle pivot" in printed and "toe pivot" in printed
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == [
        "estimate.csv", "estimate.json", "estimate.png", "fit.json", "fit.png",
        "fit_timeseries.csv"]
    header = (out / "estimate.csv").read_text().splitlines()[0]
    assert header == ",".join(COLUMNS)
    record = json.loads((out / "estimate.json").read_text())
    assert record["fitted"]["force_offset_N"] == pytest.approx(1300.0, rel=1e-8)
    # The fit folder it wrote is a fit folder: estimate --fit reads it back, the same model.
    again = tmp_path / "again"
    assert main(["estimate", "--data", str(data), "--fit", str(out), "--out", str(again)]) == 0
    capsys.readouterr()
    first = np.loadtxt(out / "estimate.csv", delimiter=",", skiprows=1)
    second = np.loadtxt(again / "estimate.csv", delimiter=",", skiprows=1)
    assert_allclose(second, first, rtol=0, atol=0)  # the same run of the same parameters


def test_the_held_plate_cannot_read_a_toe_force(free_jump, tmp_path, capsys):
    # The paper scenario's toe force is the body weight whatever the muscle does: the fit on
    # the way identifies nothing, and the estimate is refused (exit 1), nothing written.
    ts = free_jump.timeseries
    data = write_csv(tmp_path / "jump.csv", ts["time_s"], {"toe_force_N":
                                                           ts["toe_reaction_force_N"]})
    out = tmp_path / "none"
    assert main(["estimate", "--data", str(data), "--scenario", "paper", "--engine", "analytic",
                 "--starts", "0", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot identify" in err
    assert not out.exists()
    with pytest.raises(RunFailure, match="cannot identify"):
        estimate(from_arrays(ts["time_s"], ts["toe_reaction_force_N"], "toe_force_N"),
                 scenario="paper", engine="analytic", starts=0)


def test_estimate_refuses_what_it_cannot_read(free_jump, tmp_path, capsys):
    ts = free_jump.timeseries
    height = write_csv(tmp_path / "h.csv", ts["time_s"], {"body_height_m": ts["body_height_m"]})
    out = tmp_path / "out"
    assert main(["estimate", "--data", str(height), "--out", str(out)]) == 2
    assert "is not a force" in capsys.readouterr().err
    force = write_csv(tmp_path / "f.csv", ts["time_s"], {"f_N": ts["toe_reaction_force_N"]})
    assert main(["estimate", "--data", str(force), "--fit", str(tmp_path), "--range",
                 "force_amplitude_N=1:2", "--out", str(out)]) == 2
    assert "--range applies without --fit" in capsys.readouterr().err
    assert main(["estimate", "--data", str(force), "--fit", str(tmp_path), "--out",
                 str(out)]) == 2
    assert "no fit.json" in capsys.readouterr().err
    assert not out.exists()
