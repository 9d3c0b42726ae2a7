"""The ``optimize`` command (cli.optimal_commands, studies.optimal.files): its files, their keys
in the schema, the parameters it ran with, and bad input refused in one line with nothing
written."""

from __future__ import annotations

import importlib.util
import json

import pytest

from mtc_mujoco.cli import main
from mtc_mujoco.core.schema import SCHEMA

needs_casadi = pytest.mark.skipif(importlib.util.find_spec("casadi") is None,
                                  reason="casadi is not installed (the extra 'optimal')")
SMALL = ["--search-runs", "64", "--starts", "1", "--mesh", "80", "--no-replay", "--no-clip"]


def _keys(value, inside: str = ""):
    if isinstance(value, dict):
        for key, item in value.items():
            yield key
            if key != "parameters":  # Parameters' own fields, documented there
                yield from _keys(item, key)
    elif isinstance(value, list):
        for item in value:
            yield from _keys(item, inside)


@needs_casadi
def test_optimize_writes_its_files_with_every_key_in_the_schema(tmp_path, capsys):
    out = tmp_path / "opt"
    code = main(["optimize", "--problem", "squat", *SMALL, "--set", "body_mass_kg=35",
                 "--out", str(out)])
    assert code == 0
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == [
        "optimal.json", "optimal.png", "optimal_timeseries.csv"]
    written = json.loads((out / "optimal.json").read_text())
    missing = sorted(set(_keys(written)) - set(SCHEMA))
    assert missing == []
    jump, params = written["jump"], written["parameters"]
    # jump_height_m is the flight: v^2 / (2 g) at take-off (exact arithmetic, 1e-12)
    v, g = jump["takeoff_velocity_m_per_s"], params["gravity_m_per_s2"]
    assert jump["jump_height_m"] == pytest.approx(v * v / (2.0 * g), rel=1e-12)
    assert jump["body_rise_peak_m"] > jump["jump_height_m"]
    # --set is honoured and recorded; the start is quiet standing's, W l1 / (l2 - l1)
    assert params["body_mass_kg"] == 35.0
    assert params["force_offset_N"] == pytest.approx(350.0 * 0.15 / 0.05, rel=1e-12)
    assert written["statement"]["problem"] == "squat"
    assert written["certificate"]["starts_tried"] == 1
    printed = capsys.readouterr().out
    assert "search (model):" in printed and "starts: 1 of 1 converged" in printed


@pytest.mark.parametrize(("argv", "message"), [
    (["--set", "force_amplitude_N=1000"], "force_amplitude_N is set but not read by the "
                                          "optimal jump"),
    (["--set", "muscle_model=eq1"], "muscle_model is set but not read"),
    (["--set", "hill_curves=degroote2016"], "set by --curves"),
    (["--allow-counter-movement"], "--allow-counter-movement is not an option; use --problem"),
    (["--problem", "hop"], "--problem must be one of squat, counter-movement, any-path"),
    (["--goal", "jump_height"], "--goal jump_height names two goals: rise"),
    (["--param", "x=1"], "--param is not an option; use --set"),
    (["--mesh", "5"], "--mesh must be an integer"),
    (["--max-contact-s", "0.1", "--search-runs", "16"], "no excitation takes off within "
                                                        "--max-contact-s 0.1 s"),
])
def test_bad_input_is_refused_in_one_line_with_nothing_written(tmp_path, capsys, argv,
                                                               message):
    out = tmp_path / "opt"
    try:
        code = main(["optimize", *argv, "--out", str(out)])
    except SystemExit as refused:  # refused while the options are parsed
        code = refused.code
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and message in err
    assert not out.exists()


def test_the_options_help_is_the_fields_text(capsys):
    from mtc_mujoco.studies.optimal.options import OptimalOptions

    with pytest.raises(SystemExit):
        main(["optimize", "--help"])
    text = "".join(capsys.readouterr().out.split())  # argparse wraps lines, at hyphens too
    for name in ("max_contact_s", "search_runs", "problem"):
        assert "".join(OptimalOptions.doc(name).split()) in text
    assert f"(default:{OptimalOptions.default('max_contact_s')})" in text
