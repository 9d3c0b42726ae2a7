"""Nothing the user sets is ignored, and no raw library error or object edge reaches the user:
fields a run does not read, refused options, pickling and copying results, MuJoCo's warnings."""

from __future__ import annotations

import copy
import logging
import pickle
import sys

import numpy as np
import pytest

import mtc_mujoco
from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters, field_names
from mtc_mujoco.core.reads import fields_read
from mtc_mujoco.engines.registry import REGISTRY, make_plan


def _refused(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_a_field_the_closed_form_does_not_read_is_refused(capsys, tmp_path):
    line = _refused(capsys, ["simulate", "--engine", "analytic", "--set",
                             "force_plate_inertia_kg_m2=5", "--out", str(tmp_path / "o")])
    assert "force_plate_inertia_kg_m2 is set but not read" in line
    assert not (tmp_path / "o").exists()


def test_the_free_scenario_reads_no_plate_inertia():
    with pytest.raises(ArgumentError, match="free scenario's plate turns"):
        make_plan("free", "mujoco", force_plate_inertia_kg_m2=5.0)


def test_eq1_reads_no_hill_field_and_the_paper_scenario_no_start(capsys):
    line = _refused(capsys, ["simulate", "--engine", "bondgraph", "--set", "hill_lmin=0.3"])
    assert "hill_lmin" in line and "--muscle hill" in line
    with pytest.raises(ArgumentError, match="initial_body_velocity_m_per_s"):
        make_plan("paper", "bondgraph", initial_body_velocity_m_per_s=-1.0)
    with pytest.raises(ArgumentError, match="tendon_compliance_m_per_N"):  # the quadratic law
        make_plan("paper", "analytic", tendon_compliance_m_per_N=1e-6)
    # a Parameters object may carry other runs' values (shared between engines): not refused
    make_plan("paper", "analytic", params=Parameters(tendon_compliance_m_per_N=1e-6))


def test_the_fields_each_run_reads_cover_what_its_code_reads(monkeypatch):
    """Every field the run's code reads (recorded during the run, outside construction and
    hashing) is among the declared ones, so a refusal never drops a field that acts."""
    fields, seen = set(field_names()), set()
    original = Parameters.__getattribute__
    skip = {"__hash__", "__eq__", "__post_init__", "_check_hill", "_resolve_weight"}

    def recording(self, name):
        if name in fields:
            frame = sys._getframe(1)
            while frame is not None and frame.f_code.co_name not in skip:
                frame = frame.f_back
            if frame is None:
                seen.add(name)
        return original(self, name)

    for engine, scenario, kw in (
        ("analytic", "paper", {}), ("analytic", "paper", {"tendon_law": "thelen"}),
        ("bondgraph", "paper", {}), ("bondgraph", "paper", {"tendon_law": "linear"}),
        ("mujoco", "paper", {}), ("mujoco", "free", {}),
    ):
        plan = make_plan(scenario, engine, **kw)
        seen.clear()
        monkeypatch.setattr(Parameters, "__getattribute__", recording)
        try:
            REGISTRY[engine].run(plan)
        finally:
            monkeypatch.setattr(Parameters, "__getattribute__", original)
        declared = fields_read(REGISTRY[engine].capabilities.reads, scenario, plan.params)
        set_aside = {"force_plate_inertia_kg_m2"} if scenario == "free" else {
            "initial_foot_angle_rad", "initial_body_velocity_m_per_s", "plantarflexion_limit_rad"}
        assert seen - set_aside <= declared, (engine, scenario, seen - declared)


def test_a_muscle_option_and_a_disagreeing_assignment_are_refused(capsys):
    line = _refused(capsys, ["simulate", "--engine", "analytic", "--set",
                             "muscle_model=hill", "--muscle", "eq1"])
    assert "disagree" in line


def test_sensitivity_refuses_a_negative_seed_and_empty_outputs(capsys, tmp_path):
    base = ["sensitivity", "--engine", "analytic", "--range", "force_offset_N=1200:1400",
            "--samples", "4", "--out", str(tmp_path / "s")]
    assert "--seed" in _refused(capsys, base + ["--seed", "-1"])
    assert "--outputs" in _refused(capsys, base + ["--outputs", ""])
    assert not (tmp_path / "s").exists()


def test_write_refuses_an_unknown_format(tmp_path):
    result = mtc_mujoco.simulate(engine="analytic")
    with pytest.raises(ArgumentError, match="'xls' is not a time-series format"):
        result.write(tmp_path / "o", formats=("xls",))
    assert not (tmp_path / "o").exists()


def test_compare_has_no_window_option():
    with pytest.raises(ArgumentError, match="drop duration_s"):
        mtc_mujoco.compare(duration_s=0.1)


@pytest.mark.parametrize("engine", ["analytic", "bondgraph", "mujoco", "opensim"])
def test_results_pickle_and_deep_copy(engine):
    if engine == "opensim":
        pytest.importorskip("opensim")
    result = mtc_mujoco.simulate(engine=engine, duration_s=0.05)
    for copied in (pickle.loads(pickle.dumps(result)), copy.deepcopy(result)):
        assert copied.summary == result.summary and copied.plan == result.plan
        np.testing.assert_array_equal(copied.timeseries["tendon_force_N"],
                                      result.timeseries["tendon_force_N"])
        assert set(copied.extras) <= set(result.extras)
    assert "graph" in result.extras or engine != "bondgraph"  # the original keeps its extras


def test_mujoco_warnings_go_to_the_package_logger(caplog, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    from mtc_mujoco.engines.mujoco.quiet import log_warning, mujoco

    assert mujoco.get_mju_user_warning() is log_warning
    with caplog.at_level(logging.DEBUG, logger="mtc_mujoco"):
        mujoco.get_mju_user_warning()("Nan, Inf or huge value in QACC at DOF 0")
    assert "QACC" in caplog.text and not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_the_viewer_feeds_the_hill_muscle_its_activation():
    from mtc_mujoco.outputs.viewer import LiveRun

    live = LiveRun(make_plan("paper", "mujoco", muscle_model="hill"))
    controls = []
    for _ in range(50):
        live.step()
        controls.append(float(live.data.ctrl[0]))
    assert 0.0 <= min(controls) and max(controls) <= 1.0  # an activation, not newtons
