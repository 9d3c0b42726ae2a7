"""A sweep's store is its database: resuming reads it alone, the CSV is an export that is never
read back, settings live in it (sweep.json is a copy), and a folder of the older layout
(sweep.csv + sweep.json) is imported once, cell by cell."""

from __future__ import annotations

import json
import sqlite3

import pytest

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.studies.sweep import run as sweep

FORCES = [("force_amplitude_N", [1000.0, 1150.0, 1300.0])]
CLI = ["sweep", "--engine", "analytic", "--grid", "force_amplitude_N=1000,1150,1300"]


def _run(out, engine="analytic", specs=FORCES, **options):
    options.setdefault("timestep_s", 0.01 if engine == "bondgraph" else None)
    return sweep.run_sweep("paper", engine, specs, out, threads=1, plots=None, **options)


def _old_layout(out):
    """Make `out` a folder of the older layout: sweep.csv and sweep.json, no database."""
    (out / sweep.STORE_NAME).unlink()
    record = json.loads((out / sweep.CONFIG_NAME).read_text())
    record.pop("store")
    (out / sweep.CONFIG_NAME).write_text(json.dumps(record, indent=2) + "\n")


def _errors(capsys) -> list[str]:
    return [line for line in capsys.readouterr().err.splitlines() if "error:" in line]


def test_a_whole_last_row_without_its_newline_is_kept(tmp_path):
    out = tmp_path / "s"
    _run(out)
    expected = sweep.read_results(out)
    _old_layout(out)
    path = out / sweep.CSV_NAME
    path.write_bytes(path.read_bytes().rstrip(b"\n"))  # the last row is whole, its newline not
    again = _run(out)
    assert (again.ran, again.skipped) == (0, 3)
    assert sweep.read_results(out) == expected
    assert path.read_bytes().endswith(b"\n")


def test_a_killed_batch_leaves_the_finished_rows_in_the_database(tmp_path):
    out = tmp_path / "s"
    _run(out)
    with sqlite3.connect(out / sweep.STORE_NAME) as db:
        db.execute("DELETE FROM rows WHERE rowid = 3")  # as if killed before the last batch
    db.close()
    again = _run(out, batch=1)
    assert (again.ran, again.skipped) == (1, 2)
    assert len(sweep.read_sweep_csv(out / sweep.CSV_NAME)) == 3


def test_a_hand_edited_csv_cell_is_not_read_back(tmp_path, capsys):
    out = tmp_path / "s"
    _run(out)
    path = out / sweep.CSV_NAME
    original = path.read_text()
    lines = original.splitlines(keepends=True)
    header = lines[0].rstrip("\n").split(",")
    cells = lines[1].rstrip("\n").split(",")
    cells[header.index("tendon_force_peak_N")] = "999.0"
    cells[header.index("force_amplitude_N")] = "abc"  # a damaged swept value, too
    lines[1] = ",".join(cells) + "\n"
    path.write_text("".join(lines))
    assert main([*CLI, "--out", str(out)]) == 0
    assert "sweep.csv line 2 is not the export of sweep.sqlite" in capsys.readouterr().err
    assert path.read_text() == original  # rewritten from the database
    assert (out / "sweep.edited.csv").read_text() == "".join(lines)  # the edit is kept aside
    assert 999.0 not in [r["tendon_force_peak_N"] for r in sweep.read_results(out)]


def test_a_missing_sweep_json_does_not_adopt_another_engines_rows(tmp_path):
    out = tmp_path / "s"
    _run(out, "analytic", [("force_amplitude_N", [1000.0, 1300.0])])
    _old_layout(out)
    (out / sweep.CONFIG_NAME).unlink()
    report = _run(out, "bondgraph", [("force_amplitude_N", [1000.0, 1300.0])])
    assert (report.ran, report.skipped) == (2, 0)
    assert any("sweep.json is missing or unreadable" in note for note in report.notes)
    assert (out / "sweep.unimported.csv").exists()  # the analytic rows, kept aside
    rows = sweep.read_sweep_csv(out / sweep.CSV_NAME)
    assert {r["engine"] for r in rows} == {"bondgraph"}


@pytest.mark.parametrize("damage", ["", '{"engine": "analyt'])
def test_an_empty_or_half_written_sweep_json_does_not_block(tmp_path, damage):
    out = tmp_path / "s"
    _run(out)
    config = out / sweep.CONFIG_NAME
    config.write_text(damage)  # with the database there: rewritten from it
    report = _run(out)
    assert (report.ran, report.skipped) == (0, 3)
    assert json.loads(config.read_text())["engine"] == "analytic"
    (out / sweep.STORE_NAME).unlink()  # without it: the CSV's rows are not adopted, but rerun
    config.write_text(damage)
    report = _run(out)
    assert (report.ran, report.skipped) == (3, 0)
    assert (out / "sweep.unimported.csv").exists()


def test_an_excel_byte_order_mark_is_not_other_columns(tmp_path):
    out = tmp_path / "s"
    _run(out)
    _old_layout(out)
    path = out / sweep.CSV_NAME
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes().replace(b"\n", b"\r\n"))
    report = _run(out)
    assert (report.ran, report.skipped, report.notes) == (0, 3, ())


def test_a_repeated_value_is_refused_however_written(tmp_path):
    with pytest.raises(ArgumentError, match="gives 30.0 twice .* a repeat is refused"):
        _run(tmp_path / "s", specs=[("body_mass_kg", [30, 30.0])])
    assert not (tmp_path / "s").exists()


def test_an_old_folder_is_imported_once_cell_by_cell(tmp_path):
    out = tmp_path / "s"
    _run(out)
    expected = sweep.read_results(out)
    _old_layout(out)
    path = out / sweep.CSV_NAME
    lines = path.read_text().splitlines(keepends=True)
    lines[2] = lines[2].rstrip("\n") + ",extra\n"  # one cell too many on line 3
    path.write_text("".join(lines))
    report = _run(out)
    assert (report.ran, report.skipped) == (1, 2)  # only the damaged line's variant reruns
    (note,) = report.notes
    assert f"{path}: line 3 could not be read" in note and "sweep.unimported.csv" in note
    assert sorted(sweep.read_results(out), key=str) == sorted(expected, key=str)
    assert "store" in json.loads((out / sweep.CONFIG_NAME).read_text())
    assert _run(out).ran == 0 and _run(out).notes == ()  # imported once


def test_an_old_mass_sweep_is_not_imported(tmp_path):
    out = tmp_path / "s"
    specs = [("body_mass_kg", [40.0, 50.0])]
    _run(out, specs=specs)
    _old_layout(out)
    report = _run(out, specs=specs)
    assert (report.ran, report.skipped) == (2, 0)
    (note,) = report.notes
    assert "before the weight followed the mass" in note and "\n" not in note
    # A mass sweep with the weight fixed is imported: its rows are the same physics.
    fixed = tmp_path / "fixed"
    _run(fixed, specs=specs, body_weight_N=500.0)
    _old_layout(fixed)
    assert _run(fixed, specs=specs, body_weight_N=500.0).ran == 0


def test_an_unreadable_database_is_named_with_what_to_do(tmp_path, capsys):
    out = tmp_path / "s"
    assert main([*CLI, "--out", str(out)]) == 0
    (out / sweep.STORE_NAME).write_bytes(b"not a database" * 100)
    capsys.readouterr()
    assert main([*CLI, "--out", str(out)]) == 1
    (error,) = _errors(capsys)
    assert f"{out / sweep.STORE_NAME} cannot be read as a sweep database" in error
    assert "rename it" in error and "delete" not in error
