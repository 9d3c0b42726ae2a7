"""OpenSim, the fourth engine: its peaks and jump against the closed form and the bond graph, the
exported .osim run by OpenSim's own Manager, and the .sto/.mot files read back by OpenSim.

Runs use a 1e-3 s output grid (the integrator picks its own steps; the grid only sets where the
state is measured): it keeps every tolerance below with room (the peak force moves by 2e-6 of
the peak from the 1e-4 s grid, the take-off event by 0.1 microseconds) at a fifth of the cost.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from cli_run import cli
from numpy.testing import assert_allclose

from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters
from mtc_mujoco.core.results import TIMESERIES_COLUMNS, read_timeseries
from mtc_mujoco.engines.simulate import simulate

pytest.importorskip("opensim")  # the test extras install it; CI runs these
from mtc_mujoco.engines.opensim.quiet import osim  # noqa: E402 (its log out of the test's cwd)

GRID_S = 1e-3
PEAK_KEYS = ("tendon_force_peak_N", "tendon_force_peak_time_s", "tendon_elongation_peak_mm")


@pytest.fixture(scope="module")
def compared_paper():
    """compare("paper"): every engine on MuJoCo's 0.8 ms grid, OpenSim included."""
    from mtc_mujoco.studies.compare.engines import compare

    return compare("paper")


@pytest.fixture(scope="module")
def compared_free():
    """compare("free"): MuJoCo, OpenSim and the free bond graph on MuJoCo's grid."""
    from mtc_mujoco.studies.compare.engines import compare

    return compare("free")


def test_paper_peaks_match_the_closed_form(compared_paper):
    rows, results = compared_paper
    ours, closed = results["opensim"].summary, results["analytic"].summary
    for key in PEAK_KEYS:
        # 0.5 % of each peak: the tolerance for the engines against the closed form.
        assert_allclose(ours[key], closed[key], rtol=5e-3, err_msg=key)
    # The toe carries exactly the body's weight while the held plate does not turn (the
    # closed form's 400 N); 2e-5 relative: the reaction comes from the held plate's angular
    # acceleration times its 1e8 inertia, so the integrator's error (accuracy 1e-7 on the
    # states, steps as long as the 2.5 ms sample spacing of MuJoCo's paper grid) shows in it
    # amplified; measured 9.8e-6 on that grid (3e-10 on the 0.8 ms grid of the 0.05 kg bead).
    assert_allclose(ours["toe_reaction_force_peak_N"], 400.0, rtol=2e-5)
    # The loop closure is rigid (Simbody's projection at 1e-10 m).
    assert ours["constraint_violation_max_mm"] < 1e-6
    failed = [r for r in rows if r.engine == "opensim" and not r.passed]
    assert not failed, failed
    assert ("analytic", "tendon_force_peak_N") in {
        (r.reference, r.column) for r in rows if r.engine == "opensim"
    }


def test_free_jump_matches_the_bond_graph(compared_free):
    rows, results = compared_free
    s, g = results["opensim"].summary, results["bondgraph"].summary
    assert s["takeoff_reason"] == g["takeoff_reason"] != "none"
    # The tolerances: take-off within 2 ms, jump height within 2 %.
    assert abs(s["takeoff_event_time_s"] - g["takeoff_event_time_s"]) < 2e-3
    assert abs(s["takeoff_time_s"] - g["takeoff_time_s"]) < 2e-3
    assert_allclose(s["jump_height_m"], g["jump_height_m"], rtol=2e-2)
    # Tendon force at take-off and muscle work: 1 %, compare's free-scenario tolerance.
    assert_allclose(s["tendon_force_at_takeoff_N"], g["tendon_force_at_takeoff_N"], rtol=1e-2)
    assert_allclose(s["muscle_work_J"], g["muscle_work_J"], rtol=1e-2)
    # Energy: what the muscle did is in the bodies and springs, to 1e-4 of its work (the bond
    # graph's own closure is 4e-7; the integrator's accuracy is 1e-7).
    assert s["energy_closure_relative"] < 1e-4
    failed = [r for r in rows if r.engine == "opensim" and not r.passed]
    assert not failed, failed
    held = {r.column for r in rows if r.engine == "opensim" and r.tolerance != float("inf")}
    assert {"takeoff_time_s", "jump_height_m", "tendon_velocity_m_per_s"} <= held


def test_counter_movement_jump_matches_mujoco():
    # Held against MuJoCo, not the bond graph, to keep the suite fast (the free bond graph takes
    # ~10 s); MuJoCo is itself held to the bond graph at these tolerances (compare --scenario
    # free), and the report sets OpenSim's counter-movement beside the bond graph's.
    ours = simulate("free", "opensim", timestep_s=GRID_S, **COUNTER_MOVEMENT_START).summary
    other = simulate("free", "mujoco", **COUNTER_MOVEMENT_START).summary
    assert ours["takeoff_reason"] == other["takeoff_reason"] == "plantarflexion_limit"
    assert abs(ours["takeoff_event_time_s"] - other["takeoff_event_time_s"]) < 2e-3
    assert_allclose(ours["jump_height_m"], other["jump_height_m"], rtol=2e-2)
    assert ours["initial_foot_angle_rad"] == COUNTER_MOVEMENT_START["initial_foot_angle_rad"]


def test_same_schema_as_mujoco(compared_free):
    ours, mujoco = compared_free.results["opensim"], compared_free.results["mujoco"]
    assert list(ours.timeseries)[: len(TIMESERIES_COLUMNS)] == list(TIMESERIES_COLUMNS)
    # MuJoCo's raw tendon-velocity sensor is a MuJoCo-only diagnostic (its speed column is the
    # rate of its measured length, see compare's free tolerances); every other column is shared.
    assert set(mujoco.timeseries) - {"tendon_velocity_sensor_m_per_s"} <= set(ours.timeseries)
    engine_only = {"integrator", "stability_limit_timestep_s"}
    assert set(mujoco.summary) - engine_only <= set(ours.summary)


def _bare_run(model, times):
    """Peak Achilles force (N) and its time (s), from OpenSim's Manager and the model alone."""
    state = model.initSystem()
    achilles = osim.ExpressionBasedPointToPointForce.safeDownCast(
        model.getForceSet().get("achilles")
    )
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-7)
    state.setTime(0.0)
    manager.initialize(state)
    forces = []
    for t in times:
        if t > 0.0:
            state = manager.integrate(float(t))
        model.realizeDynamics(state)
        forces.append(achilles.getForceMagnitude(state))
    forces = np.array(forces)
    i = int(np.argmax(forces))
    return forces[i], times[i]


def test_exported_osim_runs_in_opensim_as_is(tmp_path):
    path = tmp_path / "leg.osim"
    proc = cli("export-osim", "--scenario", "paper", "--out", str(path))
    assert proc.returncode == 0, proc.stderr
    assert "File > Open Model" in proc.stdout
    params = Parameters()
    times = np.arange(0.0, params.half_period_s, GRID_S)
    peak_N, peak_s = _bare_run(osim.Model(str(path)), times)
    # The paper's peak (the closed form's 2599.92 N at pi/(2 omega)): 0.5 % in force, and the
    # sample nearest the peak time (one grid step).
    closed = simulate("paper", "analytic", timestep_s=GRID_S).summary
    assert_allclose(peak_N, closed["tendon_force_peak_N"], rtol=5e-3)
    assert abs(peak_s - closed["tendon_force_peak_time_s"]) <= GRID_S
    # Refused without --force, written again with it.
    assert cli("export-osim", "--out", str(path)).returncode == 2
    assert cli("export-osim", "--scenario", "free", "--out", str(path), "--force").returncode == 0
    assert "mtc_leg_free" in path.read_text()


def test_sto_and_mot_read_back_in_opensim(tmp_path):
    out = tmp_path / "run"
    args = ("simulate", "--engine", "opensim", "--scenario", "free", "--timestep", "0.001")
    proc = cli(*args, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    csv = read_timeseries(out / "timeseries.csv")
    table = osim.TimeSeriesTable(str(out / "timeseries.sto"))
    assert table.getTableMetaDataAsString("inDegrees") == "no"
    assert list(table.getColumnLabels()) == list(csv)[1:]
    # The text is each double's repr, which reads back to the same double: 0 tolerance in
    # principle; 1e-15 relative allows one rounding in OpenSim's parser.
    assert_allclose(np.array(table.getIndependentColumn()), csv["time_s"], rtol=1e-15)
    for label in ("tendon_force_N", "toe_reaction_force_N", "body_height_m", "foot_angle_rad"):
        assert_allclose(table.getDependentColumn(label).to_numpy(), csv[label], rtol=1e-15)
    motion = osim.TimeSeriesTable(str(out / "coordinates.mot"))
    assert motion.getTableMetaDataAsString("inDegrees") == "yes"
    assert list(motion.getColumnLabels()) == [
        "toe_plantarflexion",
        "tibia_ty",
        "ankle_slot_tx",
        "junction_tx",
        "junction_ty",
    ]
    degrees = motion.getDependentColumn("toe_plantarflexion").to_numpy()
    assert_allclose(degrees, np.degrees(csv["foot_angle_rad"]), rtol=1e-14)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["engine"] == "opensim" and summary["takeoff_reason"] != "none"


def test_format_chooses_the_files_and_is_checked_before_work(tmp_path):
    out = tmp_path / "run"
    args = ("simulate", "--engine", "analytic", "--timestep", "0.001", "--out", str(out))
    assert cli(*args, "--format", "sto").returncode == 0
    assert sorted(p.name for p in out.iterdir()) == [
        ".mtc_mujoco-outputs.json",
        "coordinates.mot",
        "external_loads.xml",
        "grf.mot",
        "summary.json",
        "timeseries.sto",
    ]
    # A .mot from an engine that reports neither the pin's travel nor the junction: every
    # coordinate of the model all the same (from the closed loop and the heel-knee line).
    motion = osim.TimeSeriesTable(str(out / "coordinates.mot"))
    assert list(motion.getColumnLabels()) == [
        "toe_plantarflexion", "tibia_ty", "ankle_slot_tx", "junction_tx", "junction_ty"
    ]
    proc = cli(*args, "--format", "both")  # timeseries.sto exists: refused before the run
    assert proc.returncode == 2 and "already exists" in proc.stderr
    assert not (out / "timeseries.csv").exists()


def test_missing_opensim_is_refused_in_one_line(tmp_path):
    # sys.modules["opensim"] = None is Python's own way of making a module unimportable.
    code = (
        "import sys; sys.modules['opensim'] = None; from mtc_mujoco.cli import main; "
        "sys.exit(main(sys.argv[1:]))"
    )
    for args in (
        ["simulate", "--engine", "opensim", "--out", str(tmp_path / "run")],
        ["export-osim", "--out", str(tmp_path / "leg.osim")],
    ):
        proc = subprocess.run(
            [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120
        )
        assert proc.returncode == 1, proc.stderr
        assert proc.stderr.count("\n") == 1 and "pip install 'mtc_mujoco[opensim]'" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_importing_the_package_does_not_import_opensim():
    code = (
        "import sys, mtc_mujoco; from mtc_mujoco.cli.main import build_parser; build_parser(); "
        "print('opensim' in sys.modules)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.stdout.strip() == "False", proc.stderr


def test_sweep_takes_the_opensim_engine(tmp_path):
    from mtc_mujoco.studies.sweep.run import read_sweep_csv, run_sweep

    specs = [("body_mass_kg", [30.0, 40.0])]
    run_sweep("free", "opensim", specs, tmp_path, threads=1, timestep_s=GRID_S, plots=None)
    rows = read_sweep_csv(tmp_path / "sweep.csv")
    assert [r["body_mass_kg"] for r in rows] == [30.0, 40.0]
    for row in rows:
        # Each row is what simulate gives for that variant (the same code path: exact).
        s = simulate("free", "opensim", timestep_s=GRID_S, body_mass_kg=row["body_mass_kg"])
        assert row["error"] is None and row["engine"] == "opensim"
        assert row["jump_height_m"] == s.summary["jump_height_m"]
        assert row["takeoff_reason"] == s.summary["takeoff_reason"]
