"""Cross-cutting (it follows the run from entry to file across every layer): hardening against a
hostile user, what runs and what is written is checked, not what was typed.

Each class of the misuse probe: results (finite everywhere, the model's invariants, keys that do
not apply absent), limits on the resolved run, output paths, options, API types and the main
job's interruption. Real runs, real files; the refusals in the CLI table are in test_misuse.
"""

from __future__ import annotations

import copy
import json
import math
import os
from fractions import Fraction

import numpy as np
import pytest

from mtc_mujoco.cli import main
from mtc_mujoco.core.invariants import ResultRefused, check_result
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.run_options import MAX_COMMAND_ESTIMATE_S, check_sweep_time
from mtc_mujoco.core.takeoff import TAKEOFF_ONLY_KEYS
from mtc_mujoco.core.transactions import MANIFEST, OutputSet
from mtc_mujoco.engines.registry import estimate_plans_s, make_plan
from mtc_mujoco.engines.simulate import simulate


def _strict_json(path):
    """The file's JSON, refusing NaN and infinities (Python's json reads them by default)."""

    def refuse(constant):
        raise AssertionError(f"{path} holds {constant}")

    return json.loads(path.read_text(), parse_constant=refuse)


# ---------------------------------------------------------------------------- 1. results


def test_a_non_finite_engine_key_is_refused_and_nothing_written(mujoco_free_run, tmp_path):
    # The engine-specific keys are merged last; a NaN there (as the free graph once wrote for
    # energy_closure_relative) or deep in a nested value must be refused, and nothing written.
    for key, value in (("energy_closure_relative", math.nan), ("parameters", {"x": [math.inf]})):
        bad = Result(copy.deepcopy(mujoco_free_run.summary), mujoco_free_run.timeseries)
        bad.summary[key] = value
        with pytest.raises(ResultRefused, match="not a finite number"):
            bad.write(tmp_path / key)
        assert not (tmp_path / key).exists()


def test_a_key_filled_with_none_is_refused(mujoco_free_run):
    summary = copy.deepcopy(mujoco_free_run.summary)
    summary["jump_height_m"] = None
    with pytest.raises(ResultRefused, match="must be absent"):
        check_result(summary, mujoco_free_run.timeseries)


def test_an_unbalanced_held_plate_is_refused(mujoco_run):
    # The paper run's toe reaction shifted by 200 N: beyond its tolerance, the foot's ~1 N weight
    # leak plus 5 % of W + T_max (0.05 x (400 + 2600) = 150 N).
    ts = {k: np.array(v, copy=True) for k, v in mujoco_run.timeseries.items()}
    ts["toe_reaction_force_N"] = ts["toe_reaction_force_N"] + 200.0
    with pytest.raises(ResultRefused, match="held plate is out of balance"):
        check_result(mujoco_run.summary, ts)


def test_an_open_loop_closure_is_refused(mujoco_free_run):
    summary = copy.deepcopy(mujoco_free_run.summary)
    summary["constraint_violation_max_mm"] = 0.2  # above the 0.1 mm limit
    with pytest.raises(ResultRefused, match="loop closure opened"):
        check_result(summary, mujoco_free_run.timeseries)


def test_a_drifting_free_graph_is_refused():
    from mtc_mujoco.engines.simulate import simulate

    run = simulate("free", "bondgraph")
    summary = copy.deepcopy(run.summary)
    # twice the drift the graph's geometry check allows (1e-4 of the initial stretch)
    summary["loop_drift_max_m"] = 2e-4 * Parameters().initial_elongation_m
    with pytest.raises(ResultRefused, match="drifted"):
        check_result(summary, run.timeseries)


def test_a_run_without_takeoff_has_no_takeoff_keys(tmp_path):
    # 50 ms is far inside the stance phase (take-off near 0.22 s): the take-off keys do not apply.
    result = simulate("free", "mujoco", duration_s=0.05)
    assert result.summary["takeoff_reason"] == "none"
    out = result.write(tmp_path / "run")
    written = _strict_json(out / "summary.json")
    assert not set(TAKEOFF_ONLY_KEYS) & set(written)
    assert "muscle_work_J" in written  # what applies without a take-off is still there


def test_the_default_runs_hold_their_invariants(analytic_run, bondgraph_run, mujoco_run):
    # The held plate: R = W exactly in the graph readings; MuJoCo within its weight leak m_f g
    # (1 N) plus 5 % of W for the ringing (measured 3.6 N at most, at the first sample), inside
    # the invariant's 5 % of W + T_max.
    for run in (analytic_run, bondgraph_run, mujoco_run):
        check_result(run.summary, run.timeseries)
    off = np.abs(mujoco_run.timeseries["toe_reaction_force_N"] - 400.0)
    assert np.max(off) <= 1.0 + 0.05 * 400.0
    np.testing.assert_allclose(np.median(off), 1.0, atol=0.1)  # the leak: the foot's 1 N


# ---------------------------------------------------------------------------- 2. limits


def test_a_sweep_is_estimated_before_it_starts():
    # 100,000 free bond-graph variants of the default window (2,241 samples at ~0.3 ms): far
    # above an hour. (The paper graph's generated code makes 100,000 paper runs ~10 min.)
    variants = [make_plan("free", "bondgraph")] * 100_000
    estimate = estimate_plans_s(variants)
    assert estimate > MAX_COMMAND_ESTIMATE_S
    with pytest.raises(ValueError, match="pass allow_long"):
        check_sweep_time(estimate, len(variants), allow_long=False)
    assert "100000 variants, estimated" in check_sweep_time(estimate, 100_000, allow_long=True)
    small = estimate_plans_s([make_plan("paper", "mujoco")] * 2)
    assert small < 1.0


# ---------------------------------------------------------------------------- 4. paths


def test_every_path_a_command_writes_is_checked_first(tmp_path, capsys):
    taken = tmp_path / "taken"
    (taken / "summary.json").mkdir(parents=True)  # a folder where a result file goes
    assert main(["simulate", "--engine", "analytic", "--out", str(taken), "--force"]) == 2
    assert "is a folder where a result file goes" in capsys.readouterr().err

    broken = tmp_path / "broken"
    broken.symlink_to(tmp_path / "nowhere")
    assert main(["simulate", "--engine", "analytic", "--out", str(broken)]) == 2
    assert "broken or looping symbolic link" in capsys.readouterr().err

    job = tmp_path / "job"
    job.mkdir()
    (job / "analytic_toe").write_text("a file where a run folder goes")
    assert main(["reproduce", "--out", str(job), "--force"]) == 2
    assert "is a file where a folder of results goes" in capsys.readouterr().err

    long_name = tmp_path / ("x" * 300)
    assert main(["simulate", "--engine", "analytic", "--out", str(long_name)]) == 2
    assert "longer than the file system's" in capsys.readouterr().err
    assert long_name.name not in os.listdir(tmp_path)


def test_figures_and_report_check_all_their_files(tmp_path, capsys):
    out = tmp_path / "figs"
    out.mkdir()
    (out / "free_vs_paper.svg").write_text("earlier figure")
    assert main(["figures", "--out", str(out)]) == 2
    assert "free_vs_paper.svg already exists; pass --force" in capsys.readouterr().err
    assert main(["report", "--no-clip", "--out", str(out)]) == 2  # report.md is not there yet
    assert "free_vs_paper.svg already exists" in capsys.readouterr().err
    assert (out / "free_vs_paper.svg").read_text() == "earlier figure"
    assert sorted(os.listdir(out)) == ["free_vs_paper.svg"]  # no staging, no manifest


def test_an_os_error_is_one_line_without_errno():
    from mtc_mujoco.cli.failures import error_line

    with pytest.raises(OSError) as caught:
        open("/proc/mtc_mujoco_missing/file")  # noqa: SIM115 - a real OSError
    line = error_line(caught.value, {})
    assert "[Errno" not in line and "/proc/mtc_mujoco_missing/file" in line


def test_force_without_out_is_refused(capsys):
    assert main(["simulate", "--engine", "analytic", "--force"]) == 2
    assert "--force applies with --out" in capsys.readouterr().err


def test_format_without_out_is_refused(capsys):
    # --format names files in --out; without --out it would do nothing, so it is refused.
    assert main(["simulate", "--engine", "analytic", "--format", "sto"]) == 2
    assert "--format applies with --out" in capsys.readouterr().err


# ---------------------------------------------------------------------------- 5. messages


def test_api_refusals_name_arguments_not_cli_options():
    for kwargs, name in (
        ({"duration_s": 60}, "duration_s"),
        ({"engine": "mujoco", "timestep_s": 0.004}, "timestep_s"),  # above the 2.8 ms bound
        ({"engine": "mujoco", "pivot": "ankle"}, "pivot"),
        ({"force_frequency_rad_per_s": 1e-3}, "duration_s"),
    ):
        with pytest.raises(ValueError) as caught:
            simulate(**kwargs)
        assert name in str(caught.value) and "--" not in str(caught.value)


# ---------------------------------------------------------------------------- 6. API types


def test_every_real_number_type_is_accepted():
    for value in (np.float32(60.0), np.float64(60.0), np.int64(60), 60, Fraction(120, 2)):
        params = Parameters(body_mass_kg=value, body_weight_N=600)
        assert params == Parameters(body_mass_kg=60.0, body_weight_N=600.0)
        assert type(params.body_mass_kg) is float
    result = simulate("paper", "analytic", duration_s=np.float64(0.2), body_mass_kg=np.int32(50))
    np.testing.assert_allclose(result.summary["duration_s"], 0.2, rtol=0, atol=1e-12)


@pytest.mark.parametrize("value", ["40", True, np.bool_(True), 40j, 10**400, None, [40.0]])
def test_other_types_are_refused_naming_the_field(value):
    with pytest.raises(ValueError, match="body_mass_kg"):
        Parameters(body_mass_kg=value)


@pytest.mark.parametrize("step", [-1e-3, 0.0, math.nan, math.inf, "1e-3", True])
def test_build_model_refuses_a_bad_timestep(step):
    from mtc_mujoco.engines.mujoco.model import build_model

    with pytest.raises(ValueError, match="timestep_s must be a positive number"):
        build_model("paper", timestep_s=step)


# ---------------------------------------------------------------------------- 7. the main job


def test_an_interrupted_set_leaves_the_folder_as_it_was(tmp_path):
    out = tmp_path / "renders"
    (out / "run").mkdir(parents=True)
    (out / "report.md").write_text("old report")
    (out / "run" / "summary.json").write_text("old run")
    (out / "notes.txt").write_text("not the job's")
    names = ["run/summary.json", "report.md"]
    with pytest.raises(KeyboardInterrupt), OutputSet(out, names, True, "job") as staging:
        (staging / "run").mkdir()
        (staging / "run" / "summary.json").write_text("new run")
        raise KeyboardInterrupt  # stopped part-way: nothing new may reach out
    assert (out / "report.md").read_text() == "old report"
    assert (out / "run" / "summary.json").read_text() == "old run"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["renders"]
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "report.md", "run"]  # no staging

    with OutputSet(out, names, True, "job") as staging:
        (staging / "run").mkdir()
        (staging / "run" / "summary.json").write_text("new run")
        (staging / "report.md").write_text("new report")
    assert (out / "report.md").read_text() == "new report"
    assert (out / "run" / "summary.json").read_text() == "new run"
    assert (out / "notes.txt").read_text() == "not the job's"
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "notes.txt", "report.md", "run"]


def test_a_set_is_staged_inside_the_real_folder_of_a_link(tmp_path):
    real = tmp_path / "elsewhere" / "renders"
    real.mkdir(parents=True)
    link = tmp_path / "renders_link"
    link.symlink_to(real)
    with OutputSet(link, ["report.md"]) as staging:
        assert staging.parent == real
        (staging / "report.md").write_text("new report")
    assert link.is_symlink() and (real / "report.md").read_text() == "new report"


def test_a_value_error_while_writing_is_a_run_time_failure():
    from mtc_mujoco.core.validation import ArgumentError, RunFailure, failures_at_run_time

    with pytest.raises(RunFailure, match="could not convert"), failures_at_run_time():
        float("not a number")  # a ValueError raised by the work, not by the user's input
    with pytest.raises(ArgumentError), failures_at_run_time():
        raise ArgumentError("<timestep_s> is bad")  # a bad argument stays a usage error
