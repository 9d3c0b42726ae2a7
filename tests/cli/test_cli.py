"""The mtc-mujoco command line: outputs in the shared schema, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from cli_run import cli

from mtc_mujoco.core.results import TIMESERIES_COLUMNS, read_timeseries

SUMMARY_KEYS = (
    "scenario engine pivot tendon_law duration_s timestep_s tendon_force_peak_N "
    "tendon_force_peak_time_s tendon_elongation_peak_mm tendon_velocity_max_m_per_s "
    "tendon_velocity_min_m_per_s tendon_power_max_W tendon_power_min_W tendon_energy_stored_J "
    "toe_reaction_force_peak_N toe_moment_peak_Nm"
).split()


@pytest.mark.parametrize(
    "engine, pivot",
    [("analytic", "toe"), ("bondgraph", "toe"), ("bondgraph", "ankle"), ("mujoco", "toe")],
)
def test_simulate_writes_the_schema(tmp_path, engine, pivot):
    out = tmp_path / "run"
    proc = cli("simulate", "--engine", engine, "--pivot", pivot, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "peak tendon force [N]" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert set(SUMMARY_KEYS) <= set(summary)
    assert summary["engine"] == engine and summary["pivot"] == pivot
    ts = read_timeseries(out / "timeseries.csv")
    assert list(ts)[: len(TIMESERIES_COLUMNS)] == list(TIMESERIES_COLUMNS)
    # The file holds the summary's own run: its peak is the summary's peak.
    assert np.max(ts["tendon_force_N"]) == summary["tendon_force_peak_N"]


def test_simulate_options_reach_the_run(tmp_path):
    proc = cli(
        "simulate",
        "--engine",
        "analytic",
        "--tendon",
        "linear",
        "--duration",
        "0.2",
        "--timestep",
        "0.001",
        "--set",
        "force_amplitude_N=1000",
        "--out",
        str(tmp_path),
    )
    assert proc.returncode == 0, proc.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["tendon_law"] == "linear" and s["timestep_s"] == 0.001
    assert s["duration_s"] == pytest.approx(0.2)
    assert s["parameters"]["force_amplitude_N"] == 1000.0


def test_compare_passes_for_the_paper_scenario():
    proc = cli("compare", "--scenario", "paper")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "all 27 held outputs within tolerance" in proc.stdout  # 16, and OpenSim 11


def test_graph_prints_the_state_equations():
    proc = cli("graph", "--pivot", "toe")
    assert proc.returncode == 0, proc.stderr
    assert "d(p_I_plate)/dt =" in proc.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["simulate", "--engine", "spring"], "invalid choice: 'spring'"),
        (["simulate", "--set", "body_mass_kg"], "malformed"),
        (["simulate", "--set", "mass=3"], "unknown parameter 'mass'"),
        (["simulate", "--set", "body_mass_kg=-40"], "body_mass_kg must be > 0"),
        (["simulate", "--engine", "mujoco", "--pivot", "ankle"], "toe-pivot mechanism"),
        (["simulate", "--engine", "analytic", "--scenario", "free"], "free scenario runs on"),
        (["simulate", "--duration", "-1"], "--duration must be a positive number"),
        (["simulate", "--duration", "100"], "exceeds the limit"),
    ],
)
def test_bad_input_is_refused_in_one_line(tmp_path, args, message):
    proc = cli(*args, "--out", str(tmp_path / "x")) if args[0] == "simulate" else cli(*args)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "x").exists()


# ------------------------------------------------------------ the run options every command shares
def test_help_shows_the_defaults():
    proc = cli("simulate", "--help")
    assert proc.returncode == 0
    assert "(default: bondgraph)" in proc.stdout and "(default: paper)" in proc.stdout
    for command in ("render", "view", "sweep", "sensitivity", "export-osim", "compare"):
        text = cli(command, "--help").stdout
        for option in ("--scenario", "--muscle", "--tendon", "--counter-movement"):
            assert option in text, (command, option)


def test_graph_prints_the_free_graph():
    proc = cli("graph", "--scenario", "free")
    assert proc.returncode == 0, proc.stderr
    assert "== free_reading: bonds" in proc.stdout and "MTF_ankle_z" in proc.stdout
    hill = cli("graph", "--scenario", "free", "--muscle", "hill")
    assert hill.returncode == 0 and "== free_reading_hill: bonds" in hill.stdout


def test_a_closed_pipe_ends_quietly():
    # `graph | head -1`: the reader leaves early; no "Broken pipe" message, exit 0.
    proc = subprocess.run(
        f"{sys.executable} -m mtc_mujoco graph --scenario free | head -1",
        shell=True, capture_output=True, text=True, timeout=300,
    )
    assert proc.stdout.startswith("== free_reading: bonds")
    assert "Broken pipe" not in proc.stderr, proc.stderr


def test_sweep_takes_the_hill_muscle(tmp_path):
    out = tmp_path / "hill"
    proc = cli("sweep", "--engine", "mujoco", "--scenario", "paper", "--muscle", "hill",
               "--grid", "hill_max_isometric_force_N=9000,11000", "--threads", "1",
               "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    rows = __import__("mtc_mujoco.studies.sweep.table", fromlist=["x"]).read_sweep_csv(
        out / "sweep.csv")
    assert [row["error"] for row in rows] == [None, None]
    record = json.loads((out / "sweep.json").read_text())
    assert record["base"] == {"muscle_model": "hill"}
    from mtc_mujoco.engines.simulate import simulate

    for row in rows:  # each row is the Hill run of its own F_max (bit for bit: one path)
        single = simulate("paper", "mujoco", muscle_model="hill",
                          hill_max_isometric_force_N=row["hill_max_isometric_force_N"])
        assert row["tendon_force_peak_N"] == single.summary["tendon_force_peak_N"]


def test_render_runs_the_counter_movement_with_the_hill_muscle(tmp_path):
    out = tmp_path / "cm.gif"
    proc = cli("render", "--scenario", "free", "--counter-movement", "--muscle", "hill",
               "--size", "160x90", "--fps", "5", "--slowmo", "4", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 0
