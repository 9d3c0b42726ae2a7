"""Parameter sweeps: each row is the single run of its variant, resumable, never a torn row."""

from __future__ import annotations

import csv
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest
from cli_run import cli

from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.sweep.run import (
    CSV_NAME,
    STORE_NAME,
    columns_for,
    parse_param_spec,
    read_sweep_csv,
    run_sweep,
)

MASSES = "body_mass_kg=30,50"
JUNCTIONS = "paper_junction_mass_kg=0.5:0.8:2"


def _specs(*texts):
    return [parse_param_spec(t) for t in texts]


def _assert_row_is_run(row: dict, summary: dict) -> None:
    """Exact equality: the sweep runs the single run's own code on the same numbers, and the CSV
    writes floats with repr, which reads back bit for bit."""
    for key, value in summary.items():
        if key == "parameters":
            continue
        assert row[key] == value, (key, row[key], value)
    assert row["error"] is None


def test_columns_are_the_single_runs_summary_keys(mujoco_run, mujoco_free_run):
    coarse = simulate("paper", "bondgraph", timestep_s=0.01)
    for engine, scenario, run in (
        ("mujoco", "paper", mujoco_run),
        ("mujoco", "free", mujoco_free_run),
        ("bondgraph", "paper", coarse),
    ):
        keys = [k for k in run.summary if k != "parameters"]
        assert columns_for(["body_mass_kg"], engine, scenario)[2:] == keys


def test_mujoco_sweep_rows_are_the_single_runs_and_resume(tmp_path):
    out = tmp_path / "sweep"
    report = run_sweep("paper", "mujoco", _specs(MASSES, JUNCTIONS), out, threads=2, batch=3)
    assert (report.total, report.ran, report.skipped, report.failed) == (4, 4, 0, 0)
    rows = read_sweep_csv(out / CSV_NAME)
    assert len(rows) == 4
    for row in rows:
        single = simulate(
            "paper",
            "mujoco",
            body_mass_kg=row["body_mass_kg"],
            paper_junction_mass_kg=row["paper_junction_mass_kg"],
        )
        _assert_row_is_run(row, single.summary)
    assert {p.name for p in report.plots} == {
        "sweep_tendon_force_peak_N.png",
        "sweep_tendon_elongation_peak_mm.png",
    }

    # A second run finds every row and runs nothing.
    again = run_sweep("paper", "mujoco", _specs(MASSES, JUNCTIONS), out, threads=2, plots=None)
    assert (again.ran, again.skipped) == (0, 4)

    # Delete one row of the database: only that variant runs again, and it comes back the same.
    lines = (out / CSV_NAME).read_text().splitlines(keepends=True)
    with sqlite3.connect(out / STORE_NAME) as db:
        db.execute("DELETE FROM rows WHERE rowid = 2")
    db.close()
    third = run_sweep("paper", "mujoco", _specs(MASSES, JUNCTIONS), out, threads=2, plots=None)
    assert (third.ran, third.skipped) == (1, 3)
    again_lines = (out / CSV_NAME).read_text().splitlines(keepends=True)
    assert again_lines[-1] == lines[2] and sorted(again_lines) == sorted(lines)


def test_free_sweep_is_the_chunked_single_run(tmp_path):
    """The single free run rolls out in 10 ms chunks, each from a zero solver warm start; one long
    rollout cut at take-off differs (by ~1e-10 of the force, from the first chunk boundary on), so
    the sweep rolls out chunk by chunk as well and matches bit for bit."""
    from mujoco import rollout

    from mtc_mujoco.engines.mujoco import batch as mb
    from mtc_mujoco.engines.registry import make_plan

    plan = make_plan("free", "mujoco")
    runner = mb.thread_runner()
    key = mb.structure(plan.params, "free")
    models = runner.models(key, 1)
    initial = runner.initial_states(models, [plan], key)
    rolled = mb.roll_group(runner, models, initial, [plan], key)
    chunked = rolled.sensordata[0, : rolled.ends[0]]
    _, long_run = rollout.rollout(models[0], runner.data(key), initial,
                                  mb.controls([plan], plan.times))
    assert long_run[0, : len(chunked)].shape == chunked.shape
    assert not np.array_equal(long_run[0, : len(chunked)], chunked)

    out = tmp_path / "free"
    report = run_sweep("free", "mujoco", _specs(MASSES), out, threads=2, plots=None)
    assert report.ran == 2
    for row in read_sweep_csv(out / CSV_NAME):
        single = simulate("free", "mujoco", body_mass_kg=row["body_mass_kg"])
        _assert_row_is_run(row, single.summary)


def test_bondgraph_sweep_rows_are_the_single_runs(tmp_path):
    out = tmp_path / "bg"
    report = run_sweep(
        "paper", "bondgraph", _specs("force_amplitude_N=1000,1300"), out, timestep_s=0.01
    )
    assert (report.ran, report.failed) == (2, 0)
    assert len(report.plots) == 2  # one swept parameter: line plots
    for row in read_sweep_csv(out / CSV_NAME):
        single = simulate(
            "paper", "bondgraph", timestep_s=0.01, force_amplitude_N=row["force_amplitude_N"]
        )
        _assert_row_is_run(row, single.summary)


@pytest.mark.parametrize(
    "spec, message",
    [
        ("body_mass_kg=30:60", "a range is START:STOP:N"),
        ("body_mass_kg=30:60:0", "must be at least 1"),
        ("body_mass_kg=30:60:2.5", "whole number"),
        ("body_mass_kg=a:60:3", "'a' is not a number"),
        ("body_mass_kg=30:30:3", "START equals STOP"),
        ("body_mass_kg=30,30", "repeats a value"),
        ("body_mas_kg=30:60:3", "unknown parameter 'body_mas_kg'"),
        ("body_mass_kg", "malformed"),
    ],
)
def test_malformed_param_is_refused(spec, message):
    with pytest.raises(ValueError, match=message):
        parse_param_spec(spec)


def test_bad_sweeps_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"variant 1 of 2 \(body_mass_kg=-1.0\)"):
        run_sweep("paper", "mujoco", _specs("body_mass_kg=-1,40"), tmp_path / "a")
    with pytest.raises(ValueError, match="unknown engine 'muj'"):
        run_sweep("paper", "muj", _specs(MASSES), tmp_path / "b")
    with pytest.raises(ValueError, match="unknown scenario 'jump'"):
        run_sweep("jump", "mujoco", _specs(MASSES), tmp_path / "c")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ValueError, match="lies under the file"):
        run_sweep("paper", "mujoco", _specs(MASSES), blocker / "out")
    with pytest.raises(ValueError, match="given twice"):
        run_sweep("paper", "mujoco", _specs(MASSES, "body_mass_kg=20,25"), tmp_path / "d")
    with pytest.raises(ValueError, match="^plots 'nope'"):  # the API's name (the CLI's --plot)
        run_sweep("paper", "mujoco", _specs(MASSES), tmp_path / "e", plots=["nope"])
    # A folder written by another sweep is not mixed in.
    run_sweep("paper", "mujoco", _specs(MASSES), tmp_path / "f", plots=None)
    with pytest.raises(ValueError, match="other settings"):
        run_sweep("free", "mujoco", _specs(MASSES), tmp_path / "f", plots=None)


def test_one_line_errors_and_exit_codes(tmp_path):
    proc = cli("sweep", "--grid", "body_mass_kg=1:2", "--out", "x", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "START:STOP:N" in proc.stderr


def test_killed_sweep_leaves_whole_rows_and_resumes(tmp_path):
    """Each variant here is a 4 s run (5,000 steps, ~20 ms), one per batch, so the process is
    killed well before its 40 variants are done. (Runs much past 6 s diverge: the undamped
    junction mode grows over the cycles of Eq. 1.)"""
    out = tmp_path / "killed"
    args = [
        "--grid",
        "body_mass_kg=30:60:40",
        "--duration",
        "4",
        "--threads",
        "1",
        "--batch",
        "1",
        "--plot",
        "tendon_force_peak_N",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        [sys.executable, "-m", "mtc_mujoco", "sweep", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    path = out / CSV_NAME
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if path.exists() and path.read_bytes().count(b"\n") >= 2:  # header + first row
            break
        time.sleep(0.005)
    still_running = proc.poll() is None
    proc.kill()
    proc.wait(timeout=30)
    assert still_running, "the sweep finished before it could be killed"

    data = path.read_bytes()
    assert data.endswith(b"\n")
    with open(path, newline="") as handle:
        table = list(csv.reader(handle))
    header, rows = table[0], table[1:]
    with sqlite3.connect(out / STORE_NAME) as db:  # the store: the CSV is its (lagging) export
        (stored,) = db.execute("SELECT count(*) FROM rows").fetchone()
    db.close()
    assert 1 <= len(rows) <= stored < 40
    assert all(len(r) == len(header) for r in rows)
    assert all(
        r[header.index("tendon_force_peak_N")] and not r[header.index("error")] for r in rows
    )

    resumed = run_sweep(
        "paper", "mujoco",
        _specs("body_mass_kg=30:60:40"),
        out,
        threads=1,
        batch=1,
        duration_s=4.0,
        plots=None,
    )
    assert resumed.skipped == stored and resumed.ran == 40 - stored
    final = read_sweep_csv(path)
    masses = sorted(r["body_mass_kg"] for r in final)
    # The grid's points: start + i step rounded to 12 significant digits (studies.sweep.grid).
    assert masses == [float(f"{30 + i * 30 / 39:.12g}") for i in range(39)] + [60.0]
