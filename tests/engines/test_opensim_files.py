"""The files an OpenSim user opens: the Y-up .osim (with the Hill muscle when asked), the .mot of
every engine against the model's coordinates, the free model's stated validity, and no
opensim.log left in the working directory."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest
from cli_run import cli
from numpy.testing import assert_allclose

from mtc_mujoco.core.invariants import MAX_LOOP_GAP_M
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.simulate import simulate

pytest.importorskip("opensim")
from mtc_mujoco.engines.opensim.quiet import osim  # noqa: E402 (its log out of the test's cwd)

COORDINATES = ["toe_plantarflexion", "tibia_ty", "ankle_slot_tx", "junction_tx", "junction_ty"]


def cli_process(*args, cwd=None):
    """The command in a process of its own: OpenSim opens its log at its first import."""
    return subprocess.run(
        [sys.executable, "-m", "mtc_mujoco", *args],
        capture_output=True, text=True, cwd=cwd, timeout=600,
    )


def _export(tmp_path, *args) -> osim.Model:
    path = tmp_path / "leg.osim"
    proc = cli("export-osim", *args, "--out", str(path), "--force")
    assert proc.returncode == 0, proc.stderr
    return osim.Model(str(path)), proc.stdout


def test_the_model_is_y_up_and_the_weight_acts_along_minus_y(tmp_path):
    model, _ = _export(tmp_path, "--scenario", "paper")
    assert [model.getCoordinateSet().get(i).getName() for i in range(5)] == COORDINATES
    gravity = model.getGravity()
    assert (gravity.get(0), gravity.get(1), gravity.get(2)) == (0.0, 0.0, 0.0)
    state = model.initSystem()
    model.realizeAcceleration(state)
    # The held plate carries the body: the toe's reaction is the 400 N weight, straight up +Y
    # (the closed form's R = W; 1e-6 relative, the integrator-free balance at the start).
    reaction = model.getJointSet().get("toe_hinge").calcReactionOnChildExpressedInGround(state)
    force = reaction.get(1)
    assert_allclose(force.get(1), Parameters().body_weight_N, rtol=1e-6)
    # no horizontal or lateral part, to the rounding of the frames' rotations (cos(pi/2), 6e-17)
    assert abs(force.get(0)) <= 1e-12 * force.get(1) and abs(force.get(2)) <= 1e-12 * force.get(1)
    # tibia_ty moves the body along +Y.
    tibia = model.getBodySet().get("tibia")
    model.getCoordinateSet().get("tibia_ty").setValue(state, 0.1, False)
    model.realizePosition(state)
    origin = tibia.getPositionInGround(state)
    assert_allclose([origin.get(0), origin.get(1), origin.get(2)], [-0.15, 0.1, 0.0], atol=1e-15)


@pytest.mark.slow  # about 60 s in all: two commands per engine
@pytest.mark.parametrize(
    "scenario, engine, extra",
    [
        ("paper", "analytic", ()),
        ("paper", "bondgraph", ()),
        ("free", "bondgraph", ()),
        ("free", "mujoco", ()),
        ("free", "opensim", ()),
        ("free", "opensim", ("--muscle", "hill", "--duration", "0.05")),
    ],
)
def test_every_mot_animates_every_coordinate_of_the_model(tmp_path, scenario, engine, extra):
    out = tmp_path / "run"
    step = "0.0008" if engine == "mujoco" else "0.001"  # MuJoCo's free step, below its bound
    proc = cli("simulate", "--engine", engine, "--scenario", scenario, "--timestep", step,
               *extra, "--format", "sto", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    # The model's coordinates are the same for either muscle (the Hill model's: below).
    model, _ = _export(tmp_path, "--scenario", scenario)
    names = [model.getCoordinateSet().get(i).getName() for i in range(model.getNumCoordinates())]
    motion = osim.TimeSeriesTable(str(out / "coordinates.mot"))
    assert list(motion.getColumnLabels()) == names == COORDINATES
    # Each frame puts the model in a state its loop closure holds (the pin on the plate's ankle
    # point to 1e-9 m where the columns come from a rigidly closed loop, to MuJoCo's own loop
    # limit for its soft one: measured 1.8 um) and the bead at the tendon's end
    # (its distance from the heel is slack + elongation to 0.1 mm, MuJoCo's loop tolerance: an
    # engine that reports no bead gets it on the heel-knee line; OpenSim's own bead sits off the
    # line by its inertia, 26 um at most, measured).
    state = model.initSystem()
    coordinates = model.getCoordinateSet()
    foot, pin = model.getBodySet().get("foot"), model.getBodySet().get("ankle_pin")
    series = osim.TimeSeriesTable(str(out / "timeseries.sto"))
    elongation = series.getDependentColumn("tendon_elongation_m").to_numpy()
    for row in np.linspace(0, motion.getNumRows() - 1, 5).astype(int):
        values = motion.getRowAtIndex(int(row)).to_numpy()
        for name, value in zip(names, values, strict=True):
            value = np.radians(value) if name == "toe_plantarflexion" else value
            coordinates.get(name).setValue(state, float(value), False)
        model.realizePosition(state)
        ankle = foot.findStationLocationInGround(state, osim.Vec3(-0.15, 0, 0))
        gap = np.array([ankle.get(i) - pin.getPositionInGround(state).get(i) for i in range(2)])
        assert np.max(np.abs(gap)) < (MAX_LOOP_GAP_M["mujoco"] if engine == "mujoco" else 1e-9)
        heel = foot.findStationLocationInGround(state, osim.Vec3(-0.2, 0, 0))
        bead = model.getBodySet().get("junction").getPositionInGround(state)
        tendon = np.hypot(bead.get(0) - heel.get(0), bead.get(1) - heel.get(1))
        assert abs(tendon - 0.25 - elongation[row]) < 1e-4


def test_the_free_model_says_until_when_it_is_valid(tmp_path):
    model, stdout = _export(tmp_path, "--scenario", "free")
    takeoff = simulate("free", "opensim").summary["takeoff_event_time_s"]
    stated = re.search(r"valid up to take-off, at t = ([0-9.]+) s", model.get_credits(), re.I)
    assert stated, model.get_credits()
    # The description rounds to 0.1 ms, the engine's run at the same grid gives the event.
    assert abs(float(stated.group(1)) - takeoff) <= 5e-5
    assert f"valid up to take-off at t = {float(stated.group(1)):.4f} s" in stdout
    assert "Mechanical verification" in model.get_publications()


def test_the_exported_hill_model_runs_in_a_bare_manager_as_the_engine_does(tmp_path):
    model, _ = _export(tmp_path, "--scenario", "paper", "--muscle", "hill")
    muscle = osim.DeGrooteFregly2016Muscle.safeDownCast(
        model.getForceSet().get("triceps_surae")
    )
    assert muscle is not None and muscle.get_ignore_tendon_compliance()
    assert [model.getCoordinateSet().get(i).getName() for i in range(5)] == COORDINATES
    times = np.arange(0.0, 0.0501, 0.01)
    state = model.initSystem()
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-7)
    state.setTime(0.0)
    manager.initialize(state)
    forces = []
    achilles = osim.ExpressionBasedPointToPointForce.safeDownCast(
        model.getForceSet().get("achilles")
    )
    for t in times:
        if t > 0.0:
            state = manager.integrate(float(t))
        model.realizeDynamics(state)
        forces.append(achilles.getForceMagnitude(state))
    engine = simulate("paper", "opensim", muscle_model="hill", duration_s=0.05, timestep_s=0.01)
    # The same model and integrator (the Manager's default Runge-Kutta-Merson at accuracy 1e-7):
    # the engine's numbers to the integrator's accuracy.
    assert_allclose(forces, engine.timeseries["tendon_force_N"], rtol=1e-6)


def test_no_opensim_log_is_left_in_the_working_directory(tmp_path):
    run = tmp_path / "cwd"
    run.mkdir()
    for args in (
        ("simulate", "--engine", "opensim", "--scenario", "free", "--timestep", "0.001",
         "--out", "run"),
        ("export-osim", "--scenario", "free", "--out", "leg.osim"),
    ):
        proc = cli_process(*args, cwd=run)
        assert proc.returncode == 0, proc.stderr
    # A model loaded at OpenSim's info level logs a line; the package's OpenSim sends it nowhere.
    code = (
        "from mtc_mujoco.engines.opensim.quiet import osim; osim.Logger.setLevelString('info');"
        " osim.Model('leg.osim')"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=run, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "Loaded model" in proc.stdout  # it did log, to the console only
    assert not list(run.rglob("opensim.log"))
