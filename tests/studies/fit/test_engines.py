"""Intervals that do not depend on how an engine is differentiated: a trace made by each engine
and fitted by the same engine has Wald and profile intervals that hold the truth, of the same
width on both engines; fitted by the other engine, ``--engines mujoco,bondgraph`` reports a
spread that covers the truth. The free jump's toe force under ``slow`` (a bond-graph fit takes
a few hundred runs of ~0.15 s), the paper scenario's tendon force in the quick suite."""

from __future__ import annotations

import json

import numpy as np
import pytest
from recordings import write_csv

from mtc_mujoco.cli import main
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.fit.fitting import fit
from mtc_mujoco.studies.fit.synthetic import synthetic_trial

ENGINES = ("mujoco", "bondgraph")
# The example notebook's trial: Eq. 1's amplitude and frequency, C = 1300 N (Table 1's start,
# so no quiet stance: the trace begins with the push), 2 N of noise at 1 kHz.
FREE_TRUE = {"force_amplitude_N": 1100.0, "force_frequency_rad_per_s": 6.0}
FREE_RANGES = {"force_amplitude_N": (800.0, 1300.0), "force_frequency_rad_per_s": (4.0, 8.0)}
PAPER_TRUE = {"force_amplitude_N": 1000.0, "force_frequency_rad_per_s": 5.5}  # C = 1300 N
PAPER_RANGES = {"force_amplitude_N": (500.0, 1200.0), "force_frequency_rad_per_s": (3.0, 8.0)}
# Widths of one trace's intervals on two engines: the same noise, the same model up to the
# engines' ~1 % differences, so the same Jacobian to about 1 %; a factor 1.5 is the issue's
# bound, and a Jacobian made of take-off jumps (the failure it guards against) is off by
# orders of magnitude.
WIDTH_FACTOR = 1.5


def free_trace(engine: str, seed: int = 1) -> Measurement:
    return synthetic_trial(engine, quiet_s=0.0, flight_s=0.07, noise_N=2.0, seed=seed,
                           force_offset_N=1300.0, **FREE_TRUE)


def paper_trace(engine: str, seed: int = 5) -> Measurement:
    ts = simulate("paper", engine, **PAPER_TRUE).timeseries
    t = np.arange(550) / 1000.0
    noise = np.random.default_rng(seed).normal(0.0, 5.0, t.size)
    return Measurement(t, np.interp(t, ts["time_s"], ts["tendon_force_N"]) + noise,
                       "tendon_force", "N")


def _width(interval) -> float:
    return interval[1] - interval[0]


def _check_own_fits(fits: dict, truth: dict) -> None:
    for engine, result in fits.items():
        for name, value in truth.items():
            p = result.parameters[name]
            assert p.ci95[0] <= value <= p.ci95[1], (engine, name, p)
            assert p.profile_ci95[0] <= value <= p.profile_ci95[1], (engine, name, p)
    for name in truth:
        ratio = _width(fits["mujoco"].parameters[name].ci95) / _width(
            fits["bondgraph"].parameters[name].ci95)
        assert 1.0 / WIDTH_FACTOR <= ratio <= WIDTH_FACTOR, (name, ratio)


def _check_spread(record: dict, truth: dict) -> None:
    assert record["engines"]["engines"] == list(ENGINES)
    for name, value in truth.items():
        low, high = record["engines"]["interval"][name]
        assert low <= value <= high, (name, low, high)


def test_paper_traces_fitted_by_their_engine_and_across_engines(tmp_path, capsys):
    fits = {e: fit(paper_trace(e), "tendon_force_N", PAPER_RANGES, engine=e, starts=0)
            for e in ENGINES}
    _check_own_fits(fits, PAPER_TRUE)
    trace = paper_trace("bondgraph")
    data = write_csv(tmp_path / "paper.csv", trace.time_s, {"tendon_force_N": trace.value})
    ranges = [f"--range={k}={lo}:{hi}" for k, (lo, hi) in PAPER_RANGES.items()]
    assert main(["fit", "--data", str(data), "--output", "tendon_force_N", *ranges,
                 "--engines", "mujoco,bondgraph", "--starts", "0", "--no-profile",
                 "--out", str(tmp_path / "fit")]) == 0
    assert "over mujoco, bondgraph" in capsys.readouterr().out
    _check_spread(json.loads((tmp_path / "fit" / "fit.json").read_text()), PAPER_TRUE)


@pytest.mark.slow
def test_free_traces_fitted_by_their_engine():
    fits = {e: fit(free_trace(e), ranges=FREE_RANGES, engine=e) for e in ENGINES}
    _check_own_fits(fits, FREE_TRUE)
    for result in fits.values():
        assert result.adequate  # the engine's own trace: residual at the noise
        assert result.jacobian["step_halving_change"] < 1e-3  # the derivative, not a jump


@pytest.mark.slow
def test_the_engines_spread_covers_the_truth_of_a_trace_made_by_one(tmp_path, capsys):
    # MuJoCo's trace fitted by the bond graph alone excludes the truth (the engines differ by
    # about 0.5 % in A and omega); the two engines together cover it.
    trace = free_trace("mujoco")
    data = write_csv(tmp_path / "free.csv", trace.time_s, {"vertical_force_N": trace.value})
    ranges = [f"--range={k}={lo}:{hi}" for k, (lo, hi) in FREE_RANGES.items()]
    assert main(["fit", "--data", str(data), *ranges, "--set", "force_offset_N=1300",
                 "--engines", "mujoco,bondgraph", "--no-profile",
                 "--out", str(tmp_path / "fit")]) == 0
    capsys.readouterr()
    _check_spread(json.loads((tmp_path / "fit" / "fit.json").read_text()), FREE_TRUE)
