"""Many trials at once, and fits that meet bad trial points: five trials in one call (files and a
glob) give one table, CSV and figure, with each trial's fit beside it, the same values as one
fit at a time; a Hill-muscle fit whose trial points fail the energy check at the engine's
step completes, the points retried at half the step and counted; a fit that cannot go on
names the parameter values it stopped at."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from recordings import write_csv

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.fit.outputs import fit, fit_trials

TRUE = {"force_amplitude_N": 1000.0, "force_frequency_rad_per_s": 5.5}
RANGES = ["--range", "force_amplitude_N=500:1200", "--range", "force_frequency_rad_per_s=3:8"]


def _tendon_trials(folder, count: int) -> list:
    """`count` noisy 1 kHz recordings of the closed form's tendon force (C = 1300 N)."""
    ts = simulate("paper", "analytic", timestep_s=1e-3, **TRUE).timeseries
    paths = []
    for seed in range(count):
        noise = np.random.default_rng(seed).normal(0.0, 5.0, ts["time_s"].size)
        paths.append(write_csv(folder / f"trial_{seed}.csv", ts["time_s"],
                               {"tendon_force_N": ts["tendon_force_N"] + noise}))
    return paths


def test_five_trials_in_one_call_give_one_table(tmp_path, capsys):
    paths = _tendon_trials(tmp_path, 5)
    out = tmp_path / "fits"
    args = ["fit", "--data", str(paths[0]), str(tmp_path / "trial_[1-4].csv"), "--output",
            "tendon_force_N", *RANGES, "--engine", "analytic", "--timestep", "0.001",
            "--starts", "0", "--workers", "2", "--out", str(out)]
    assert main(args) == 0
    assert "trial_4" in capsys.readouterr().out
    table = pd.read_csv(out / "trials.csv")
    assert list(table["trial"]) == [f"trial_{i}" for i in range(5)]
    assert (out / "trials.png").stat().st_size > 10_000
    for name in TRUE:
        for kind in ("wald", "profile"):
            assert (table[f"{name}_{kind}_low"] < table[name]).all()
            assert (table[name] < table[f"{name}_{kind}_high"]).all()
    # Each trial's row is its own fit, the same as fitting that file alone (in this process).
    alone = fit(paths[3], "tendon_force_N", {"force_amplitude_N": (500.0, 1200.0),
                                             "force_frequency_rad_per_s": (3.0, 8.0)},
                engine="analytic", timestep_s=1e-3, starts=0)
    row = table.iloc[3]
    for name, p in alone.parameters.items():
        # The CSV holds repr'd doubles: the same fit, read back to the last bit.
        assert row[name] == p.value and row[f"{name}_wald_low"] == p.ci95[0]
    record = json.loads((out / "trial_3" / "fit.json").read_text())
    assert record["parameters"]["force_amplitude_N"]["value"] == alone.values["force_amplitude_N"]
    # The API gives the table as a DataFrame.
    frame = fit_trials(paths, "tendon_force_N", {"force_amplitude_N": (500.0, 1200.0)},
                       engine="analytic", timestep_s=1e-3, starts=0, profile=False, workers=1)
    assert isinstance(frame, pd.DataFrame) and len(frame) == 5


def test_a_bad_trial_is_refused_before_any_fit(tmp_path, capsys):
    paths = _tendon_trials(tmp_path, 2)
    (tmp_path / "bad.csv").write_text("time_s,tendon_force_N\n0,1\n0.001,nan\n")
    out = tmp_path / "fits"
    assert main(["fit", "--data", *map(str, paths), str(tmp_path / "bad.csv"), "--output",
                 "tendon_force_N", *RANGES, "--engine", "analytic", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.csv" in err and "finite number" in err
    assert not out.exists()


@pytest.mark.slow
def test_a_hill_fit_with_failing_trial_points_completes(tmp_path):
    # The Hill muscle on MuJoCo's free jump: its energy bookkeeping fails at the engine's
    # 0.8 ms step for fast fibres (hill_max_contraction_velocity_per_s above about 130 /s:
    # losses 2.3 % of the muscle work against MuJoCo's 2 % tolerance) and closes at 0.4 ms.
    # The global pass reaches them; each is retried at half the step and the fit goes on.
    truth = {"muscle_model": "hill", "hill_max_contraction_velocity_per_s": 10.0}
    ts = simulate("free", "mujoco", **truth).timeseries
    t = ts["time_s"]
    toe = ts["toe_reaction_force_N"] + np.random.default_rng(0).normal(0.0, 2.0, t.size)
    data = write_csv(tmp_path / "hill.csv", t, {"vertical_force_N": toe})
    result = fit(data, ranges={"hill_max_contraction_velocity_per_s": (2.0, 400.0)},
                 muscle_model="hill", starts=8, profile=False, out=tmp_path / "fit")
    record = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert record["failures"]["retried_at_half_step"] >= 1
    p = result.parameters["hill_max_contraction_velocity_per_s"]
    assert p.ci95[0] <= 10.0 <= p.ci95[1]


def test_a_fit_that_cannot_go_on_names_the_values(tmp_path):
    paths = _tendon_trials(tmp_path, 1)
    with pytest.raises(RunFailure, match=r"stopped at force_amplitude_N=[0-9.]+, "
                                         r"force_frequency_rad_per_s=[0-9.]+ with cost"):
        fit(paths[0], "tendon_force_N", {"force_amplitude_N": (500.0, 1200.0),
                                         "force_frequency_rad_per_s": (3.0, 8.0)},
            engine="analytic", timestep_s=1e-3, starts=0, max_evaluations=1)
