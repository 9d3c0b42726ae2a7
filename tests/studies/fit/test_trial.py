"""A force plate's trial fitted as it comes: 0.3 s of quiet stance, a 450 N body starting at rest
(C = 1350 N), the push, the flight and noise, in kN, with no time zero and nothing set: the
weight is read from the quiet stance, the time zero fitted, the window and the ranges taken
from the data. Also the defaults nobody should trip over: the scenario follows the output, a
plate's force is not a tendon force, a range is checked over the run's window."""

from __future__ import annotations

import json

import pytest
from recordings import write_csv

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.studies.fit.outputs import fit
from mtc_mujoco.studies.fit.synthetic import synthetic_trial, write_trial_csv

TRUE = {"force_amplitude_N": 1100.0, "force_frequency_rad_per_s": 6.0}
WEIGHT_N = 450.0
HEADERS = ("Time (s)", "Fz (kN)")  # as force-plate software writes them


def _trial(tmp_path, engine: str, seed: int = 0):
    trial = synthetic_trial(engine, body_weight_N=WEIGHT_N, quiet_s=0.3, noise_N=3.0, seed=seed,
                            **TRUE)
    return write_trial_csv(tmp_path / f"{engine}.csv", trial, headers=HEADERS)


def _check(record: dict) -> None:
    # The weight: the mean of 250 quiet samples of 3 N noise, within 0.2 N; 1 % is 4.5 N.
    assert record["events"]["body_weight_N"] == pytest.approx(WEIGHT_N, rel=0.01)
    assert record["rest_start"]["force_offset_N"] == pytest.approx(3.0 * WEIGHT_N, rel=0.01)
    assert record["scenario"] == "free"
    params = record["parameters"]
    for name, value in TRUE.items():
        # The bound, 1.5 %, against standard errors of 0.3 % (A) and 0.7 % (omega).
        assert params[name]["value"] == pytest.approx(value, rel=0.015)
        for kind in ("ci95", "profile_ci95"):
            low, high = params[name][kind]
            assert low <= value <= high, (name, kind)
    # The push began at 0.3 s of the file. One trace's 95 % interval misses the truth once in
    # twenty (this MuJoCo trace's lies just outside it); test_coverage counts the
    # time zero's 95 % intervals over many traces, here it is held to 3 standard errors.
    zero = params["time_zero_s"]
    assert abs(zero["value"] - 0.3) <= 3.0 * zero["stderr"]
    assert record["adequate"] is True


@pytest.mark.slow
def test_a_plate_trial_fitted_with_no_time_zero_and_nothing_set_bond_graph(tmp_path, capsys):
    data = _trial(tmp_path, "bondgraph")
    assert main(["fit", "--data", str(data), "--engine", "bondgraph",
                 "--out", str(tmp_path / "fit")]) == 0
    capsys.readouterr()
    _check(json.loads((tmp_path / "fit" / "fit.json").read_text()))


def test_a_plate_trial_fitted_with_no_time_zero_and_nothing_set_mujoco(tmp_path, capsys):
    data = _trial(tmp_path, "mujoco", seed=1)
    assert main(["fit", "--data", str(data), "--out", str(tmp_path / "fit")]) == 0
    printed = capsys.readouterr().out
    assert "reproduces the trace to its noise" in printed
    record = json.loads((tmp_path / "fit" / "fit.json").read_text())
    _check(record)
    # The ranges came from the data: A about (peak - W) l1 / (l2 - l1), from half to twice it.
    low, high = record["parameters"]["force_amplitude_N"]["bounds"]
    assert high / low == pytest.approx(4.0)
    assert low < TRUE["force_amplitude_N"] < high


def test_the_defaults_nobody_trips_over(tmp_path):
    # A toe force fitted with Eq. 1's amplitude up to 1500 N above C = 1300 N: within the run's
    # window (it takes off before pi/omega) F >= C, so the range is taken.
    trial = synthetic_trial("mujoco", quiet_s=0.0, flight_s=0.05, noise_N=2.0,
                            force_offset_N=1300.0, **TRUE)
    data = write_csv(tmp_path / "toe.csv", trial.time_s, {"vertical_force_N": trial.value})
    result = fit(data, ranges={"force_amplitude_N": (900.0, 1500.0),
                               "force_frequency_rad_per_s": (4.0, 8.0)},
                 starts=4, profile=False)
    assert result.plan.scenario == "free"  # the scenario follows the output
    assert result.parameters["force_amplitude_N"].ci95[0] <= 1100.0 <= \
        result.parameters["force_amplitude_N"].ci95[1]
    # A plate's vertical force is the model's toe reaction, not its tendon force.
    with pytest.raises(ArgumentError, match="fit toe_reaction_force_N"):
        fit(data, "tendon_force_N", {"force_amplitude_N": (900.0, 1500.0)})
    # The ranges come from the data only for a plate's force.
    with pytest.raises(ArgumentError, match="give <ranges>|give ranges"):
        fit(write_csv(tmp_path / "t.csv", trial.time_s, {"tendon_force_N": trial.value}),
            "tendon_force_N")
