"""A hostile probe of plans and summaries read back: `load`, `RunPlan.from_dict` and `run_plan`
hold what they read to `make_plan`'s checks, and a damaged file is refused in one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import mtc_mujoco
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import load
from mtc_mujoco.engines.simulate import run_plan


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "o"
    mtc_mujoco.simulate(engine="analytic", timestep_s=1e-3).write(out)
    return out


def _edited(run_folder: Path, tmp_path: Path, edit) -> Path:
    """A copy of the run folder whose summary.json `edit(summary)` changed."""
    out = tmp_path / "edited"
    out.mkdir()
    for name in ("summary.json", "timeseries.csv"):
        (out / name).write_bytes((run_folder / name).read_bytes())
    summary = json.loads((out / "summary.json").read_text())
    edit(summary)
    (out / "summary.json").write_text(json.dumps(summary))
    return out


def _set_plan(name, value):
    return lambda summary: summary["plan"].__setitem__(name, value)


def _set_parameter(name, value):
    return lambda summary: summary["parameters"].__setitem__(name, value)


PLAN_EDITS = [
    (_set_plan("timestep_s", -1), "timestep_s must be a positive number of seconds"),
    (_set_plan("timestep_s", "0.001"), "timestep_s must be a positive number of seconds"),
    (_set_plan("duration_s", 1e9), "duration_s 1e.09 s exceeds the limit of 10 s"),
    (_set_plan("scenario", "moon"), "unknown scenario 'moon'"),
    (_set_plan("engine", "bogus"), "unknown engine 'bogus'"),
    (_set_plan("pivot", None), "unknown pivot None"),
    (_set_plan("duration_given", "yes"), "duration_given must be true or false"),
    (_set_plan("weight_given", 3), "weight_given must be two true/false flags"),
    (lambda s: s["plan"].pop("engine"), "lacks engine"),
    (lambda s: s.__setitem__("plan", "x"), "is not an object of choices"),
    (lambda s: s.__setitem__("plan", {"drive": 5, **s["plan"]}), "drive.csv does not exist"),
    (_set_parameter("body_mass_kg", -40), "body_mass_kg must be > 0"),
    (_set_parameter("moon_gravity", 1.6), "'moon_gravity' is not a parameter"),
    (lambda s: s.__setitem__("parameters", []), "is not a run's summary"),
    (lambda s: s.pop("parameters"), "is not a run's summary"),
]


@pytest.mark.parametrize("edit, message", PLAN_EDITS)
def test_a_summary_read_back_is_checked_as_make_plan_checks(run_folder, tmp_path, edit,
                                                              message):
    with pytest.raises(ArgumentError, match=message):
        load(_edited(run_folder, tmp_path, edit))


@pytest.mark.parametrize("text, message", [
    ("[]", "is not a run's summary"),
    ("null", "is not a run's summary"),
    ("{", "is not JSON"),
    ("[" * 100_000 + "]" * 100_000, "nests 100000 levels deep"),
    ("\udcff", "is not UTF-8 text"),
])
def test_a_damaged_summary_is_refused_in_one_line(run_folder, tmp_path, text, message):
    out = _edited(run_folder, tmp_path, lambda s: None)
    (out / "summary.json").write_bytes(text.encode("utf-8", "surrogateescape"))
    with pytest.raises(ArgumentError, match=message):
        load(out)


@pytest.mark.parametrize("text, message", [
    ("", "is not a run's time series"),
    ("time_s,tendon_force_N\n", "is not a run's time series"),
    ("tendon_force_N\n1\n", "is not a run's time series"),
    ("time_s,tendon_force_N\n0,1\n0.1\n", "line 3 is not 2 numbers"),
    ("time_s,tendon_force_N\n0,one\n", "line 2 is not 2 numbers"),
    ("time_s,tendon_force_N\n0,nan\n", "holds a value that is not finite"),
])
def test_a_damaged_time_series_is_refused_in_one_line(run_folder, tmp_path, text, message):
    out = _edited(run_folder, tmp_path, lambda s: None)
    (out / "timeseries.csv").write_text(text)
    with pytest.raises(ArgumentError, match=message):
        load(out)


def test_from_dict_refuses_what_make_plan_refuses(run_folder):
    summary = json.loads((run_folder / "summary.json").read_text())
    plan, parameters = summary["plan"], summary["parameters"]
    assert RunPlan.from_dict(plan, parameters) == load(run_folder).plan
    with pytest.raises(ArgumentError, match="timestep_s must be a positive"):
        RunPlan.from_dict({**plan, "timestep_s": -1.0}, parameters)
    with pytest.raises(ArgumentError, match="not an object"):
        RunPlan.from_dict(None, parameters)


def test_run_plan_holds_a_plan_built_by_hand_to_make_plan_s_checks():
    plan = mtc_mujoco.make_plan("paper", "mujoco")
    from dataclasses import replace

    with pytest.raises(ArgumentError, match="above the stability bound"):
        run_plan(replace(plan, timestep_s=plan.stability_limit_s * 2))
    with pytest.raises(ArgumentError, match="has no scenario 'free'"):
        run_plan(replace(mtc_mujoco.make_plan("paper", "analytic"), scenario="free"))


def _fit_folder(tmp_path: Path, engine: str) -> Path:
    folder = tmp_path / "fit"
    folder.mkdir()
    plan = mtc_mujoco.make_plan("paper", "analytic").to_dict()
    record = {"plan": {**plan, "engine": engine},
              "fitted_parameters": mtc_mujoco.Parameters().as_dict()}
    (folder / "fit.json").write_text(json.dumps(record))
    return folder


def test_estimate_refuses_a_fit_of_an_unknown_engine_in_one_line(tmp_path, capsys):
    data = tmp_path / "plate.csv"
    data.write_text("time_s,vertical_force_N\n" + "".join(
        f"{i * 0.01},{400 + i}\n" for i in range(50)))
    args = ["estimate", "--data", str(data), "--fit", str(_fit_folder(tmp_path, "bogus")),
            "--out", str(tmp_path / "e")]
    assert main(args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "fit.json's plan: unknown engine 'bogus'" in lines[0], lines
    assert not (tmp_path / "e").exists()
