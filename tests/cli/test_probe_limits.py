"""A hostile probe of whole-command limits: a command estimated above half an hour, or above
half the machine's memory, is refused before any work with its estimate (unless
--allow-long where the command has it); the fit's global pass holds one batch at a time."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import mtc_mujoco
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.run_options import check_command_time, machine_memory_bytes

RANGE = "--range"  # the option that gives a fitted range, spelled once here


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    run = mtc_mujoco.simulate(engine="analytic", timestep_s=1e-3)
    path = tmp_path_factory.mktemp("data") / "trace.csv"
    path.write_text("time_s,tendon_force_N\n" + "".join(
        f"{float(t)!r},{float(f)!r}\n" for t, f in zip(run.timeseries["time_s"],
                                                       run.timeseries["tendon_force_N"],
                                                       strict=True)))
    return path


def _refused(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_a_fit_of_the_documented_most_starts_is_refused_with_its_estimate(trace, tmp_path,
                                                                          capsys):
    line = _refused(capsys, ["fit", "--engine", "analytic", "--data", str(trace), "--output",
                             "tendon_force_N", RANGE, "force_amplitude_N=500:1300", "--starts",
                             "1000000", "--out", str(tmp_path / "f")])
    assert "the fit's 1000603 model runs, estimated" in line and "more than 30 min" in line
    assert "give fewer --starts" in line and "--allow-long" not in line  # fit has none
    assert not (tmp_path / "f").exists()


def test_a_fit_whose_batch_would_fill_the_memory_is_refused(trace):
    # 571,201 samples a run (a 1 us grid), 256 runs a batch: about 140 GiB
    with pytest.raises(ArgumentError, match="would need about 1.. GiB of memory, more than half"):
        mtc_mujoco.fit(trace, "tendon_force_N", {"force_amplitude_N": (500.0, 1300.0)},
                       engine="analytic", timestep_s=1e-6, starts=300)


@pytest.mark.slow
def test_the_global_pass_holds_one_batch_at_a_time(trace):
    from mtc_mujoco.core.spec import RunSpec
    from mtc_mujoco.studies.fit import trial as trials
    from mtc_mujoco.studies.fit.options import FitOptions
    from mtc_mujoco.studies.fit.problem import make_problem
    from mtc_mujoco.studies.fit.solve import GLOBAL_BATCH, global_pass

    options = FitOptions()
    data = trials.read_data(trace, options)
    trial = trials.read_trial(data, "tendon_force_N", options)
    spec = RunSpec(scenario="paper", engine="analytic", timestep_s=1e-3)
    problem = make_problem(data, "tendon_force_N", [("force_amplitude_N", 500.0, 1300.0)], spec,
                           options, trial, {})
    starts = 4 * GLOBAL_BATCH
    tracemalloc.start()
    candidates, info = global_pass(problem, starts, 0)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert info["points"] == starts + 1 and len(candidates) == 3
    # one batch: 256 runs of 572 samples at about 600 B each (a run's peak) is ~90 MB; all
    # 1,025 at once would be four times that
    assert peak < 2 * GLOBAL_BATCH * 572 * 1024, peak


def test_a_step_study_above_half_an_hour_is_refused_with_its_estimate(capsys):
    steps = ",".join(repr(3e-7 + i * 1e-9) for i in range(80))  # 80 runs of 1.9 M steps
    line = _refused(capsys, ["timestep-study", "--timesteps", steps])
    assert "81 runs, estimated" in line and "more than 30 min" in line
    assert "pass --allow-long" in line


def test_the_command_limits_state_the_estimate():
    assert check_command_time(60.0, "3 runs", False, "give fewer") == "3 runs, estimated 60.0 s"
    with pytest.raises(ArgumentError, match="3 runs, estimated 31 min, more than 30 min"):
        check_command_time(31 * 60.0, "3 runs", False, "give fewer")
    memory = machine_memory_bytes()
    assert memory is not None and memory > 2**30  # this machine's memory is read
    with pytest.raises(ArgumentError, match="of memory, more than half of this machine's"):
        check_command_time(1.0, "3 runs", False, "give fewer", memory * 0.6)
    check_command_time(1.0, "3 runs", True, "give fewer", memory * 0.6)  # --allow-long
    assert np.isfinite(memory)
