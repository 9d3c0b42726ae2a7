"""A verdict on the model: the engine's own trace is reproduced to its noise (adequate); a trace
the model cannot reproduce (a second bump on the push) gives ``adequate: false``, the one-line
warning with the ratio, and exit 1 under --strict with its files written; the noise is read
from the quiet stance or from the residual's high-frequency part."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose
from recordings import write_csv

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.studies.fit.outputs import fit
from mtc_mujoco.studies.fit.synthetic import synthetic_trial, write_trial_csv
from mtc_mujoco.studies.fit.verdict import LEVEL, high_frequency_noise, ljung_box, verdict

TRUE = {"force_amplitude_N": 1100.0, "force_frequency_rad_per_s": 6.0}


def test_the_noise_and_the_serial_test_on_white_and_correlated_residuals():
    rng = np.random.default_rng(0)
    white = rng.normal(0.0, 3.0, 2000)
    # The MAD-based SD of the second differences of white noise: its sampling error at 2000
    # samples is about 1.6 / sqrt(2000) = 4 %; 10 % is 2.5 of those.
    assert high_frequency_noise(white) == pytest.approx(3.0, rel=0.1)
    # A smooth misfit (a slow sine of 20 N) hardly moves it: its second differences are
    # 20 (2 pi / 400)^2 = 5e-3 N a sample.
    slow = white + 20.0 * np.sin(2 * np.pi * np.arange(2000) / 400.0)
    assert high_frequency_noise(slow) == pytest.approx(3.0, rel=0.1)
    q, p = ljung_box(white, 10)
    assert p > LEVEL  # white: the test's p is uniform, below 1e-3 once in a thousand draws
    assert ljung_box(slow, 10)[1] < 1e-12  # the slow misfit: neighbours agree
    v = verdict(slow, 2, "N", None)
    assert not v.adequate and v.ratio > 4.0
    assert verdict(white, 2, "N", (3.0, "given", 300)).adequate


@pytest.fixture(scope="module")
def bumped(tmp_path_factory):
    """A 450 N trial made by MuJoCo with a second, 80 N bump 60 ms wide in the push, in kN."""
    trial = synthetic_trial("mujoco", body_weight_N=450.0, noise_N=2.0, seed=2, **TRUE)
    bump = 80.0 * np.exp(-0.5 * ((trial.time_s - 0.45) / 0.03) ** 2)
    folder = tmp_path_factory.mktemp("bumped")
    clean = write_trial_csv(folder / "clean.csv", trial, headers=("time_s", "Fz_kN"))
    spoiled = trial.with_step("an 80 N bump at 0.45 s", value=trial.value + bump)
    return clean, write_trial_csv(folder / "bumped.csv", spoiled, headers=("time_s", "Fz_kN"))


@pytest.mark.slow
def test_the_engines_own_trial_is_adequate(bumped):
    result = fit(bumped[0], engine="mujoco", profile=False)
    v = result.verdict
    assert result.adequate, v.line()
    assert v.noise_source == "the quiet stance's SD"
    # The ratio of RMS to the quiet stance's SD: both estimate the 2 N noise, from 250 and
    # ~350 samples: each within about 5 % (1 / sqrt(2 n)), so the ratio within 15 %.
    assert_allclose(v.ratio, 1.0, rtol=0.15)


def _check_inadequate(argv: list[str], out, capsys) -> None:
    """The fit of `argv` warns in one line with the ratio, writes adequate: false, and under
    --strict exits 1 with its files written and the verdict as its one-line error."""
    assert main(["fit", *argv, "--out", str(out / "fit")]) == 0
    captured = capsys.readouterr()
    warning = [line for line in captured.err.splitlines() if "warning" in line]
    assert len(warning) == 1 and "does not reproduce the trace" in warning[0]
    record = json.loads((out / "fit" / "fit.json").read_text())
    assert record["adequate"] is False
    ratio = record["verdict"]["residual_rms_over_noise"]
    assert ratio > 2.0 and f"is {ratio:.3g} times the noise" in warning[0]
    assert record["verdict"]["ljung_box_p"] < LEVEL
    assert main(["fit", *argv, "--strict", "--out", str(out / "strict")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not reproduce the trace" in err[0] and "--strict" in err[0]
    assert json.loads((out / "strict" / "fit.json").read_text())["adequate"] is False


def test_a_tendon_force_the_model_cannot_reproduce_is_inadequate(tmp_path, capsys):
    # The closed form's tendon force with a 100 N bump 40 ms wide: no Eq. 1 makes it.
    from mtc_mujoco.engines.simulate import simulate

    ts = simulate("paper", "analytic", timestep_s=1e-3).timeseries
    t = ts["time_s"]
    y = ts["tendon_force_N"] + 100.0 * np.exp(-0.5 * ((t - 0.2) / 0.02) ** 2)
    y = y + np.random.default_rng(0).normal(0.0, 3.0, t.size)
    data = write_csv(tmp_path / "tendon.csv", t, {"tendon_force_N": y})
    _check_inadequate(["--data", str(data), "--output", "tendon_force_N", "--engine",
                       "analytic", "--timestep", "0.001", "--range",
                       "force_amplitude_N=800:1500", "--no-profile"], tmp_path, capsys)
    with pytest.raises(RunFailure, match="does not reproduce"):
        fit(data, "tendon_force_N", {"force_amplitude_N": (800.0, 1500.0)}, engine="analytic",
            timestep_s=1e-3, profile=False, strict=True)


@pytest.mark.slow
def test_a_plate_trial_the_model_cannot_reproduce_is_inadequate(bumped, tmp_path, capsys):
    _check_inadequate(["--data", str(bumped[1]), "--no-profile"], tmp_path, capsys)
