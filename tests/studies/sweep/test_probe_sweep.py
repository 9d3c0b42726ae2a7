"""A hostile probe of sweeps: a swept field some variant does not read is refused, specs of
another shape are refused or honoured in the API, and a sweep.csv that lags its database or
holds a damaged line is reported for what it is."""

from __future__ import annotations

import pytest

import mtc_mujoco
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError

GRID = "--grid"  # the option that sweeps a field, spelled once here


def _one_line(capsys) -> str:
    lines = [line for line in capsys.readouterr().err.strip().splitlines()
             if not line.startswith("sweep: ")]  # the estimate's line comes first
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize("argv, message", [
    (["--scenario", "free", "--engine", "mujoco", GRID, "force_plate_inertia_kg_m2=1,5"],
     "force_plate_inertia_kg_m2 is swept but the runs do not read it (the free scenario's "
     "plate turns"),
    (["--engine", "bondgraph", GRID, "muscle_model=eq1,hill", GRID, "junction_mass_kg=0.01,0.1"],
     "junction_mass_kg is swept but the variants with muscle_model eq1 do not read it"),
])
def test_a_swept_field_a_variant_does_not_read_is_refused_before_work(tmp_path, capsys, argv,
                                                                       message):
    out = tmp_path / "s"
    assert main(["sweep", *argv, "--out", str(out)]) == 2
    assert message in _one_line(capsys)
    assert not out.exists()


def test_the_api_refuses_a_swept_field_a_variant_does_not_read(tmp_path):
    with pytest.raises(ArgumentError, match="force_plate_inertia_kg_m2 is swept but"):
        mtc_mujoco.sweep("free", "mujoco", [("force_plate_inertia_kg_m2", [1.0, 5.0])],
                         tmp_path / "s")
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("specs, message", [
    ("force_amplitude_N=1000,1200", "must be .name, values. pairs or a dict"),
    ([("force_amplitude_N", [])], "force_amplitude_N has no values"),
    ([("force_amplitude_N", 5)], "is not a .name, values. pair"),
    ([("force_amplitude_N",)], "is not a .name, values. pair"),
    ([("force_amplitude_N", "1000")], "is not a .name, values. pair"),
])
def test_sweep_specs_of_another_shape_are_refused_in_one_line(tmp_path, specs, message):
    with pytest.raises(ArgumentError, match=message):
        mtc_mujoco.sweep("paper", "analytic", specs, tmp_path / "s")
    assert not (tmp_path / "s").exists()


def test_sweep_specs_as_a_dict_are_each_name_s_values(tmp_path):
    report = mtc_mujoco.sweep("paper", "analytic", {"force_amplitude_N": [1000.0, 1200.0]},
                              tmp_path / "s", plots=())
    assert report.total == 2 and report.ran == 2


SWEEP = ["sweep", "--engine", "analytic", GRID, "force_amplitude_N=1000,1200,1300"]


def test_a_sweep_csv_that_lags_its_database_is_rewritten_not_kept_as_edited(tmp_path, capsys):
    out = tmp_path / "s"
    assert main([*SWEEP, "--out", str(out)]) == 0
    path = out / "sweep.csv"
    whole = path.read_text()
    lines = whole.splitlines(keepends=True)
    path.write_text("".join(lines[:2]))  # what a kill -9 before the last export leaves
    capsys.readouterr()
    assert main([*SWEEP, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "lagged sweep.sqlite by 2 row(s)" in err and "edited" not in err
    assert path.read_text() == whole and not (out / "sweep.edited.csv").exists()


def test_a_damaged_appended_line_is_named_by_its_number(tmp_path, capsys):
    out = tmp_path / "s"
    assert main([*SWEEP, "--out", str(out)]) == 0
    path = out / "sweep.csv"
    whole = path.read_text()
    path.write_text(whole + "1400," + "9" * 200_000 + "\n")  # over the csv field limit too
    capsys.readouterr()
    assert main([*SWEEP, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "sweep.csv line 5 is not the export of sweep.sqlite (edited?)" in err
    assert path.read_text() == whole
    with pytest.raises(mtc_mujoco.RunFailure, match="line 2 cannot be read as CSV"):
        from mtc_mujoco.studies.sweep.run import read_sweep_csv

        (out / "damaged.csv").write_text("a,b\n1," + "9" * 200_000 + "\n")
        read_sweep_csv(out / "damaged.csv")
