"""Named parameter sets: `Parameters.preset`, their sources, and the plan that records them."""

from __future__ import annotations

import json
import math

import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.presets import (
    PELTONEN_MAX_TENDON_FORCE_N,
    PRESET_NAMES,
    isometric_line_force_per_newton,
    paper_tangent_stiffness_N_per_m,
    presets,
)


def test_paper_is_the_defaults():
    assert Parameters.preset("paper") == Parameters()
    assert presets(Parameters())["paper"].values == ()


def test_in_vivo_pulls_the_tendon_with_peltonen_force_at_its_start_length():
    # the closed form of the fully active muscle at its start fibre length, cos(alpha) F_max
    # (FL + FP): the preset is derived from it, so it holds to round-off (1e-12)
    params = Parameters.preset("in-vivo")
    assert params.muscle_model == "hill"
    line = isometric_line_force_per_newton(params) * params.hill_max_isometric_force_N
    assert_allclose(line, PELTONEN_MAX_TENDON_FORCE_N, rtol=1e-12)
    # at l_opt FL = 1 and FP = 0: F_max = 3500 N / cos(alpha), exact to round-off
    assert_allclose(params.hill_max_isometric_force_N,
                    3500.0 / math.cos(params.hill_pennation_rad), rtol=1e-12)


def test_in_vivo_changes_only_the_values_it_names():
    preset = presets(Parameters())["in-vivo"]
    changed = Parameters.preset("in-vivo").changed_fields()
    assert set(changed) == preset.fields()
    for value in preset.kept:  # named as kept: the paper's value
        assert getattr(Parameters.preset("in-vivo"), value.field) == getattr(Parameters(),
                                                                             value.field)


def test_the_tendon_keeps_the_paper_law():
    # 2 sqrt(k2 F): 202 N/mm at 2600 N and 234 N/mm at 3.5 kN, as the docs print them (to the
    # newton per millimetre: half a unit, 0.5e3 N/m)
    params = Parameters.preset("in-vivo")
    assert params.tendon_law == "quadratic"
    paper = Parameters()
    assert params.tendon_quadratic_stiffness_N_per_m2 == paper.tendon_quadratic_stiffness_N_per_m2
    assert abs(paper_tangent_stiffness_N_per_m(params, 2600.0) - 202e3) < 0.5e3
    assert abs(paper_tangent_stiffness_N_per_m(params, 3500.0) - 234e3) < 0.5e3


def test_every_value_names_its_source():
    for preset in presets(Parameters()).values():
        for value in (*preset.values, *preset.kept):
            # a source is a citation (a year in parentheses) or the paper's own value
            assert "(20" in value.source or "(19" in value.source or "paper" in value.source, (
                preset.name, value.field)
            assert value.field in Parameters().as_dict()


def test_an_unknown_preset_is_refused_in_one_line_listing_them():
    with pytest.raises(ArgumentError) as error:
        Parameters.preset("invivo")
    text = str(error.value)
    assert len(text.splitlines()) == 1 and all(name in text for name in PRESET_NAMES)


def test_the_plan_records_the_preset_and_reads_it_back(tmp_path):
    from mtc_mujoco.engines.registry import make_plan

    plan = make_plan("paper", "mujoco", preset="in-vivo", body_mass_kg=50.0)
    assert plan.preset == "in-vivo" and plan.params.body_mass_kg == 50.0
    assert plan.params.hill_max_isometric_force_N == Parameters.preset(
        "in-vivo").hill_max_isometric_force_N
    again = RunPlan.from_dict(json.loads(json.dumps(plan.to_dict())), plan.params.as_dict())
    assert again == plan and again.params == plan.params
    with pytest.raises(ArgumentError, match="preset and params both give"):
        make_plan("paper", "mujoco", preset="paper", params=Parameters())
    bad = plan.to_dict() | {"preset": "nonsense"}
    with pytest.raises(ArgumentError, match="the presets: paper, in-vivo"):
        RunPlan.from_dict(bad, plan.params.as_dict())


def test_simulate_preset_travels_through_summary_json(tmp_path, capsys, caplog):
    from mtc_mujoco.cli.main import main
    from mtc_mujoco.core.results import load

    out = tmp_path / "run"
    with caplog.at_level("INFO", logger="mtc_mujoco"):
        assert main(["simulate", "--engine", "analytic", "--preset", "paper", "--set",
                     "body_mass_kg=60", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["plan"]["preset"] == "paper"
    assert load(out).plan.params == Parameters(body_mass_kg=60.0)
    assert "wins over" not in caplog.text  # the paper preset sets no field


def test_a_set_of_a_preset_field_says_the_set_wins(capsys, caplog):
    from mtc_mujoco.cli.main import main

    with caplog.at_level("INFO", logger="mtc_mujoco"):
        assert main(["simulate", "--engine", "mujoco", "--preset", "in-vivo", "--duration",
                     "0.01", "--set", "hill_max_isometric_force_N=5000"]) == 0
    lines = [r.getMessage() for r in caplog.records if "wins over" in r.getMessage()]
    assert lines == ["--set hill_max_isometric_force_N=5000 wins over the in-vivo preset's "
                     "hill_max_isometric_force_N = 3676.49 (it applies after the preset)"]


def test_an_unknown_preset_on_the_command_line(capsys):
    from mtc_mujoco.cli.main import main

    assert main(["simulate", "--preset", "bogus"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "mtc-mujoco: error: unknown --preset 'bogus'; the presets: paper, in-vivo"
