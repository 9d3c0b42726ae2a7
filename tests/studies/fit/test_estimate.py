"""The paper's two readings of a force-plate trace: the package's own free jump gives back its
tendon force under the toe pivot and the ankle-pivot figures the report prints; the readings
cover the data's own contact, the model's peaks carry intervals propagated from the fit; the
command line writes the table, the plot and the fit, and refuses what cannot be read with
advice that names what to change."""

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
from mtc_mujoco.studies.fit.estimate import COLUMNS, estimate, table_text
from mtc_mujoco.studies.fit.outputs import fit
from mtc_mujoco.studies.fit.synthetic import synthetic_trial

# A start away from Table 1's constants: the fit has to find them.
AWAY = {"force_amplitude_N": 1000.0, "force_frequency_rad_per_s": 6.0}


@pytest.fixture(scope="module")
def free_jump():
    """MuJoCo's free jump with Table 1 and Eq. 1 (the package's own), to take-off."""
    return simulate("free", "mujoco")


def _in_contact(run):
    """The run's samples before its take-off event (its last lies past it: the engine's grid)."""
    ts = run.timeseries
    keep = ts["time_s"] < run.summary["takeoff_event_time_s"]
    return {k: v[keep] for k, v in ts.items()}


def test_own_free_jump_gives_back_its_tendon_force_and_the_ankle_readings(free_jump, tmp_path):
    ts = _in_contact(free_jump)
    data = from_arrays(ts["time_s"], ts["toe_reaction_force_N"], "toe_force_N")
    e = estimate(data, start=AWAY, starts=0, profile=False)
    # Toe pivot: the fit recovers Eq. 1 from the data's own ranges (the trace is the model's
    # own, noise-free, so it stops at xtol 1e-8 of the ranges, about 1e-8 of each value).
    for name, value in (("force_amplitude_N", 1300.0), ("force_frequency_rad_per_s", 5.5)):
        assert e.fitted[name] == pytest.approx(value, rel=1e-6)
    n = e.peaks["contact_samples"]
    assert n == e.peaks["model_contact_samples"] == ts["time_s"].size  # all in contact
    peak = free_jump.summary["tendon_force_peak_N"]
    # The parameters' remaining 1e-8 relative error moves the tendon force by about 1e-8 of
    # its peak times its sensitivity (of order 1): 1e-6 of the peak bounds it.
    assert_allclose(e.table["tendon_force_N"], ts["tendon_force_N"], atol=1e-6 * peak)
    # Ankle pivot: l1 / (l2 - l1) = 0.15 / 0.05 = 3 times the peak toe force, and the inverted
    # lever a third of it, computed here from the trace (to rounding).
    r_peak = np.max(ts["toe_reaction_force_N"])
    assert e.peaks["tendon_force_from_toe_force_N"] == pytest.approx(3.0 * r_peak, rel=1e-14)
    assert e.peaks["tendon_force_from_toe_force_inverted_lever_N"] == pytest.approx(
        r_peak / 3.0, rel=1e-14)
    assert_allclose(e.table["tendon_force_from_toe_force_N"], 3.0 * ts["toe_reaction_force_N"],
                    rtol=1e-14)
    # With the engine's sample past take-off in the data, the readings still cover it (no take-
    # off in the data: all of it is contact), the model's cells end at its own take-off event.
    fit(data, start=AWAY, starts=0, profile=False, out=tmp_path / "fit")
    whole = free_jump.timeseries
    late = estimate(from_arrays(whole["time_s"], whole["toe_reaction_force_N"], "toe_force_N"),
                    fit_dir=tmp_path / "fit")
    assert late.peaks["contact_samples"] == late.peaks["model_contact_samples"] + 1
    assert table_text(late).splitlines()[-1].endswith(",,")
    assert late.peaks["tendon_force_peak_N"] == pytest.approx(e.peaks["tendon_force_peak_N"],
                                                              rel=1e-12)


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
    assert e.peaks["tendon_force_from_toe_force_N"] == pytest.approx(
        s["tendon_force_from_toe_force_N"], rel=1e-15)
    assert e.peaks["tendon_force_from_toe_force_inverted_lever_N"] == pytest.approx(
        s["tendon_force_from_toe_force_inverted_lever_N"], rel=1e-15)
    assert f"{e.peaks['tendon_force_from_toe_force_N']:.1f}" == "2599.9"
    assert f"{e.peaks['tendon_force_from_toe_force_inverted_lever_N']:.1f}" == "288.9"


def test_readings_cover_the_data_contact_and_the_model_peaks_carry_intervals():
    # A plate trial (quiet stance, push, flight) made by MuJoCo and read back: the ankle-pivot
    # readings run from the fitted time zero to the data's last sample in contact, the model's
    # to its own take-off event only.
    trial = synthetic_trial("mujoco", body_weight_N=450.0, noise_N=2.0, seed=3,
                            force_amplitude_N=1100.0, force_frequency_rad_per_s=6.0)
    e = estimate(trial, profile=False)
    events = e.fit.events
    assert e.contact_s[1] == events.last_contact_s
    assert e.time_zero_s == pytest.approx(0.3, abs=1e-3)  # the fitted t0, the trial's 0.3 s
    assert np.all(np.isfinite(e.table["tendon_force_from_toe_force_N"]))
    rows = e.peaks["contact_samples"]
    assert rows - e.peaks["model_contact_samples"] <= 1  # the two take-offs within a sample
    # The intervals propagated from the fit: a few newtons on a 2.5 kN peak, holding the peak
    # of the model at the truth (the same engine; 1.96 standard errors either side).
    truth = simulate("free", "mujoco", body_mass_kg=45.0, force_offset_N=1350.0,
                     force_amplitude_N=1100.0, force_frequency_rad_per_s=6.0)
    low, high = e.intervals["tendon_force_peak_N"]
    assert low < truth.summary["tendon_force_peak_N"] < high
    assert 0.0 < high - low < 0.01 * truth.summary["tendon_force_peak_N"]


def test_the_command_line_writes_the_table_the_plot_and_the_fit(free_jump, tmp_path, capsys):
    ts = _in_contact(free_jump)
    data = write_csv(tmp_path / "jump.csv", ts["time_s"], {"toe_force_N":
                                                           ts["toe_reaction_force_N"]})
    out = tmp_path / "est"
    starts = [f"--start={k}={v!r}" for k, v in AWAY.items()]
    assert main(["estimate", "--data", str(data), "--starts", "0", "--no-profile", *starts,
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "ankle pivot" in printed and "toe pivot" in printed
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == [
        "estimate.csv", "estimate.json", "estimate.png", "fit.json", "fit.png",
        "fit_timeseries.csv"]
    assert (out / "estimate.csv").read_text().splitlines()[0] == ",".join(COLUMNS)
    record = json.loads((out / "estimate.json").read_text())
    assert record["fitted"]["force_amplitude_N"] == pytest.approx(1300.0, rel=1e-6)
    # The fit folder it wrote is a fit folder: estimate --fit reads it back, the same model.
    again = tmp_path / "again"
    assert main(["estimate", "--data", str(data), "--fit", str(out), "--out", str(again)]) == 0
    capsys.readouterr()
    assert (again / "estimate.csv").read_text() == (out / "estimate.csv").read_text()


def test_a_held_plate_cannot_read_a_toe_force_and_the_advice_says_free(free_jump, tmp_path,
                                                                      capsys):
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
    assert "use --scenario free" in err
    assert not out.exists()
    with pytest.raises(RunFailure, match="cannot identify"):
        estimate(from_arrays(ts["time_s"], ts["toe_reaction_force_N"], "toe_force_N"),
                 scenario="paper", engine="analytic", starts=0)


def test_on_the_free_scenario_the_advice_names_the_range(free_jump, tmp_path, capsys):
    # The window ends at the data's last sample in contact, and the plantar-flexion limit only
    # ends the contact: the toe force in contact does not depend on it. On the free scenario
    # the advice is to narrow or fix it, not to change scenario.
    ts = _in_contact(free_jump)
    data = write_csv(tmp_path / "jump.csv", ts["time_s"], {"toe_force_N":
                                                           ts["toe_reaction_force_N"]})
    assert main(["estimate", "--data", str(data), "--range", "plantarflexion_limit_rad=0.75:1.0",
                 "--range", "force_amplitude_N=1000:1500", "--starts", "0", "--no-profile",
                 "--out", str(tmp_path / "none")]) == 1
    err = capsys.readouterr().err.strip()
    assert "cannot identify plantarflexion_limit_rad" in err and "--scenario" not in err
    assert "narrow plantarflexion_limit_rad's range, fix it with --set " in err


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
