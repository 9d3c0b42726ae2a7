"""`mtc-mujoco jump-metrics`, in process: the table, jump_metrics.json through an output set,
options built from JumpOptions' fields, refusals that write nothing."""

from __future__ import annotations

import json

import numpy as np
import pytest
from jump_traces import RATE_HZ, ramp_trace
from numpy.testing import assert_allclose

from mtc_mujoco.cli import main
from mtc_mujoco.core.jump_metrics import jump_metrics
from mtc_mujoco.core.jump_options import JumpOptions


def write_trial(path, force_N: np.ndarray) -> None:
    """A force plate's export: seconds and kilonewtons, bracketed units."""
    t = np.arange(force_N.size) / RATE_HZ
    rows = "\n".join(f"{a:.4f},{b / 1e3:.7f}" for a, b in zip(t, force_N, strict=True))
    path.write_text(f"Time (s),Fz (kN)\n{rows}\n")


def test_jump_metrics_prints_and_writes_json(tmp_path, capsys):
    trial = tmp_path / "trial.csv"
    write_trial(trial, ramp_trace(noise_N=2.0, seed=2))
    out = tmp_path / "out"
    assert main(["jump-metrics", "--data", str(trial), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "squat jump" in printed and "jump height (take-off velocity)" in printed
    saved = json.loads((out / "jump_metrics.json").read_text())
    api = jump_metrics(trial)
    # the file holds the API's numbers, written by json (repr round trip: exact)
    assert saved["metrics"]["jump_height_m"] == api.jump_height_m
    assert saved["events"]["takeoff_s"] == api.events.takeoff.time_s
    assert saved["options"] == JumpOptions().as_dict()
    assert any("kN to N" in line for line in saved["history"])
    assert_allclose(saved["metrics"]["body_weight_N"], 700.0, rtol=1e-3)  # 2 N noise / 700 N
    # a second run without --force is refused, the first file kept
    assert main(["jump-metrics", "--data", str(trial), "--out", str(out)]) == 2


def test_options_come_from_the_fields(tmp_path, capsys):
    trial = tmp_path / "trial.csv"
    write_trial(trial, ramp_trace(noise_N=2.0, seed=2))
    assert main(["jump-metrics", "--data", str(trial), "--onset-sd", "10", "--velocity-at",
                 "last-contact", "--gravity", "9.80665", "--out", str(tmp_path / "o")]) == 0
    options = json.loads((tmp_path / "o" / "jump_metrics.json").read_text())["options"]
    assert (options["onset_sd"], options["velocity_at"]) == (10.0, "last-contact")
    assert options["gravity_m_per_s2"] == 9.80665
    with pytest.raises(SystemExit):
        main(["jump-metrics", "--help"])
    text = capsys.readouterr().out
    assert "--takeoff-threshold" in text and "(default: 10.0)" in text


def test_a_trace_without_a_jump_is_refused_writing_nothing(tmp_path, capsys):
    trial = tmp_path / "still.csv"
    write_trial(trial, np.full(3000, 700.0) + np.random.default_rng(1).normal(0, 2, 3000))
    out = tmp_path / "out"
    assert main(["jump-metrics", "--data", str(trial), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no movement onset" in err and err.count("\n") == 1
    assert not (out / "jump_metrics.json").exists()
