"""OpenSim's own tools on the package's files: the exported model's plantar-flexion limit in a
bare Manager, the force plate (grf.mot, external_loads.xml) read by OpenSim's ExternalLoads, and
AnalyzeTool's MuscleAnalysis on the exported Hill model against the package's Hill run."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from mtc_mujoco.cli.main import main
from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters
from mtc_mujoco.core.results import load
from mtc_mujoco.core.schema import MUSCLE_ANALYSIS_READINGS, muscle_analysis_factor
from mtc_mujoco.core.storage_files import coordinate_columns
from mtc_mujoco.engines.registry import make_plan
from mtc_mujoco.engines.simulate import simulate

pytest.importorskip("opensim")
from mtc_mujoco.engines.opensim.quiet import osim  # noqa: E402 (its log out of the test's cwd)

ROOT = Path(__file__).resolve().parents[2]
GRID_S = 1e-3
THETA = "/jointset/toe_hinge/toe_plantarflexion/value"
# The bounds on the exported free model's forward run: the plate passes the limit by at
# most 0.1 degree and reaches it within 1 ms of the package's take-off.
MAX_OVERSHOOT_DEG = 0.1
MAX_TAKEOFF_ERROR_S = 1e-3
# MuscleAnalysis against the package's Hill run: the 0.5 %.
ANALYSIS_RTOL = 5e-3


def _export(folder: Path, *args: str) -> Path:
    path = folder / "leg.osim"
    assert main(["--quiet", "export-osim", *args, "--out", str(path), "--force"]) == 0
    return path


def _forward(model: osim.Model, until_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A bare Manager run of a model from its default state: every integrator step's time [s]
    and plate angle [rad] (the Manager records each step's state)."""
    state = model.initSystem()
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-7)
    state.setTime(0.0)
    manager.initialize(state)
    manager.integrate(until_s)
    table = manager.getStatesTable()
    return np.array(table.getIndependentColumn()), table.getDependentColumn(THETA).to_numpy()


def _limit_held(tmp_path, until_s: float | None, **start) -> tuple[float, float, float]:
    """(overshoot [deg], time it reaches the limit [s], the engine's take-off [s]) of the
    exported free model's bare forward run to take-off + until_s (None: to pi/omega)."""
    params = Parameters(**start)
    args = ["--counter-movement"] if start else []
    model = osim.Model(str(_export(tmp_path, "--scenario", "free", *args)))
    takeoff = simulate("free", "opensim", **start).summary
    assert takeoff["takeoff_reason"] == "plantarflexion_limit"
    end = params.half_period_s if until_s is None else takeoff["takeoff_event_time_s"] + until_s
    t, theta = _forward(model, end)
    limit = params.plantarflexion_limit_rad
    k = int(np.flatnonzero(theta >= limit)[0])
    # linear between the two integrator steps around the crossing (steps of about 1 us there)
    reached = t[k - 1] + (t[k] - t[k - 1]) * (limit - theta[k - 1]) / (theta[k] - theta[k - 1])
    return math.degrees(np.max(theta) - limit), reached, takeoff["takeoff_event_time_s"]


def test_the_exported_free_model_stops_at_the_plantarflexion_limit(tmp_path):
    overshoot_deg, reached_s, takeoff_s = _limit_held(tmp_path, until_s=0.05)
    # The stop takes up the body's kinetic energy within the 0.1 degree (its design:
    # 0.05 degree at the energy of a 0.5 m jump; measured 0.010 degree); the integrator's steps
    # are about 1 us at the stop, so their largest angle is the run's to far better than that.
    assert 0.0 < overshoot_deg <= MAX_OVERSHOOT_DEG
    # The limit force is zero up to the limit: the run reaches it when the engine takes off
    # (its event, interpolated on the 0.1 ms grid; measured 1e-7 s apart).
    assert abs(reached_s - takeoff_s) <= MAX_TAKEOFF_ERROR_S


@pytest.mark.slow  # about 8 s: the counter-movement's run and its bare run to pi/omega
def test_the_counter_movement_model_holds_the_limit_over_its_whole_window(tmp_path):
    overshoot_deg, reached_s, takeoff_s = _limit_held(tmp_path, None, **COUNTER_MOVEMENT_START)
    # The faster counter-movement jump (twice the energy) over Eq. 1's whole window: the damped
    # stop holds the plate, which does not come back to the limit later (measured 0.013 deg).
    assert 0.0 < overshoot_deg <= MAX_OVERSHOOT_DEG
    assert abs(reached_s - takeoff_s) <= MAX_TAKEOFF_ERROR_S


def test_the_limit_is_kept_out_of_the_engines_model_and_changes_nothing_before_it():
    from mtc_mujoco.engines.opensim.engine import simulate_opensim
    from mtc_mujoco.engines.opensim.limits import LIMIT_NAME, add_plantarflexion_limit
    from mtc_mujoco.engines.opensim.model import build_model

    plan = make_plan("free", "opensim", timestep_s=GRID_S)
    ours, summary, extras = simulate_opensim(plan)
    assert not extras["model"].getForceSet().contains(LIMIT_NAME)
    limited = build_model(plan.params, "free", duration_s=plan.duration_s)
    add_plantarflexion_limit(limited, plan.params)
    limited.finalizeConnections()
    theirs, limited_summary, _ = simulate_opensim(plan, model=limited)
    n = len(ours["time_s"])
    assert len(theirs["time_s"]) == n
    # Up to the last sample before the limit the stop's force is exactly zero (OpenSim's
    # stiffness step is zero there, and its damping is scaled by it): the same numbers, to the bit.
    for column, values in ours.items():
        assert_array_equal(theirs[column][: n - 1], values[: n - 1], err_msg=column)
    # The engine's take-off sample is the first at or past the limit, where the stop already
    # pushes: it takes the body's speed there, so with it the engine's jump (compare's, the
    # README's and the report's numbers) would vanish (measured 3.5e-5 m against 59.9 mm).
    assert summary["takeoff_reason"] == limited_summary["takeoff_reason"] == "plantarflexion_limit"
    assert limited_summary["jump_height_m"] < 0.01 * summary["jump_height_m"]


def test_the_coordinate_ranges_hold_every_run_and_end_at_the_package_limits(tmp_path):
    from mtc_mujoco.engines.opensim.engine import CONSTRAINT_TOLERANCE

    model = osim.Model(str(_export(tmp_path, "--scenario", "free")))
    coordinates = model.getCoordinateSet()
    ranges = {coordinates.get(i).getName(): (coordinates.get(i).getRangeMin(),
                                             coordinates.get(i).getRangeMax())
              for i in range(coordinates.getSize())}
    params = Parameters()
    # the plate's range: from the deepest start the package accepts to the plantar-flexion limit
    assert ranges["toe_plantarflexion"] == (-math.pi / 4, params.plantarflexion_limit_rad)
    for scenario, start in (("paper", {}), ("free", {}), ("free", COUNTER_MOVEMENT_START)):
        ts = simulate(scenario, "opensim", timestep_s=GRID_S, **start).timeseries
        columns = coordinate_columns(ts, params.as_dict())
        columns["toe_plantarflexion"] = ts["foot_angle_rad"]  # radians, as OpenSim holds it
        # every state of the run, but a free run's take-off sample: the first past the limit
        last = -1 if scenario == "free" else None
        for name, values in columns.items():
            # to the loop closure's projection tolerance (the pin's travel is 0 at rest)
            low, high = ranges[name][0] - CONSTRAINT_TOLERANCE, ranges[name][1]
            assert low <= np.min(values[:last]) and np.max(values[:last]) <= high, name


def _external_force(model: osim.Model, run_dir: Path) -> osim.ExternalForce:
    loads = osim.ExternalLoads(str(run_dir / "external_loads.xml"), True)
    model.addModelComponent(loads)
    model.initSystem()
    force = osim.ExternalForce.safeDownCast(
        model.getComponent("/componentset/externalloads/toe_reaction")
    )
    assert force.get_applied_to_body() == "foot"
    return force


def _vec(v) -> np.ndarray:
    return np.array([v.get(0), v.get(1), v.get(2)])


@pytest.mark.parametrize("made_by", [
    "analytic_run", "bondgraph_run", "mujoco_free_run", ("paper", "opensim"), ("free", "opensim"),
])
def test_external_loads_give_the_runs_toe_reaction_at_every_sample(tmp_path, request, made_by):
    from mtc_mujoco.engines.opensim.model import build_model

    if isinstance(made_by, str):  # the session's runs of the other engines (conftest)
        run = request.getfixturevalue(made_by)
    else:
        run = simulate(*made_by, timestep_s=GRID_S)
    scenario = run.plan.scenario
    run.write(tmp_path / "run", ("sto",))
    model = build_model(run.plan.params, scenario)  # held: the force lives in it
    force = _external_force(model, tmp_path / "run")
    ts = run.timeseries
    got = np.array([[*_vec(force.getForceAtTime(t)), *_vec(force.getPointAtTime(t)),
                     *_vec(force.getTorqueAtTime(t))] for t in ts["time_s"]])
    zero = np.zeros_like(ts["time_s"])
    want = np.column_stack([zero, ts["toe_reaction_force_N"], zero, zero, zero, zero,
                            zero, zero, ts["toe_moment_Nm"]])
    # OpenSim holds each column as an interpolating cubic GCVSpline through the samples, which
    # gives them back at the samples to its solve's rounding (measured 1e-15 of the peak).
    scale = np.max(np.abs(ts["toe_reaction_force_N"]))
    assert_allclose(got, want, rtol=0.0, atol=1e-12 * scale)


@pytest.mark.parametrize("scenario", ["paper", "free"])
def test_the_force_plate_applied_to_the_model_is_its_toe_reaction(tmp_path, scenario):
    """Applied to the exported model at its start (the run's first sample), the ExternalLoads
    take over the hinge's reaction (what the hinge still supplies vanishes) and, in the paper
    scenario, the held plate's moment (the plate's angular acceleration vanishes)."""
    run = simulate(scenario, "opensim", timestep_s=GRID_S, duration_s=0.01)
    run.write(tmp_path / "run", ("sto",))
    path = _export(tmp_path, "--scenario", scenario)

    def at_start(model):
        state = model.initSystem()
        model.realizeAcceleration(state)
        reaction = model.getJointSet().get("toe_hinge").calcReactionOnChildExpressedInGround(state)
        theta = model.getCoordinateSet().get("toe_plantarflexion")
        return _vec(reaction.get(1)), theta.getAccelerationValue(state)

    before, accel_before = at_start(osim.Model(str(path)))
    loaded = osim.Model(str(path))
    _external_force(loaded, tmp_path / "run")
    after, accel_after = at_start(loaded)
    # the exported model's start is the run's (its numbers printed at full precision)
    assert_allclose(before[1], run.timeseries["toe_reaction_force_N"][0], rtol=1e-12)
    # What the hinge still supplies: the body's share of the plate's angular acceleration,
    # which the applied moment stops in the paper scenario (m l1 theta'' = 3e-7 N of 400 N,
    # measured; 3e-16 in the free one).
    assert np.max(np.abs(after)) <= 1e-8 * abs(before[1])
    if scenario == "paper":  # the toe moment I_fp theta'': the plate stops accelerating
        # but for the share of the inertia about the toe that is not the held plate's (the
        # body's and the box's, 0.4 of 1e8 kg m^2: measured 9e-9)
        assert abs(accel_before) > 0.0 and abs(accel_after) <= 1e-6 * abs(accel_before)


def _muscle_analysis(model_path: Path, run_dir: Path, folder: Path) -> dict[str, np.ndarray]:
    """OpenSim's AnalyzeTool with a MuscleAnalysis on the model and the run's coordinates.mot,
    through its setup file as the GUI runs it: each output's triceps_surae column, by name."""
    times = osim.TimeSeriesTable(str(run_dir / "coordinates.mot")).getIndependentColumn()
    tool = osim.AnalyzeTool()
    tool.setName("hill")
    tool.setModelFilename(str(model_path))
    tool.setCoordinatesFileName(str(run_dir / "coordinates.mot"))
    tool.setLoadModelAndInput(True)
    tool.setInitialTime(times[0])
    tool.setFinalTime(times[-1])
    tool.setResultsDir(str(folder))
    analysis = osim.MuscleAnalysis()
    analysis.setComputeMoments(False)
    tool.getAnalysisSet().cloneAndAppend(analysis)
    setup = folder.parent / "analyze_hill.xml"
    tool.printToXML(str(setup))
    assert osim.AnalyzeTool(str(setup)).run()
    out = {}
    for path in folder.glob("hill_MuscleAnalysis_*.sto"):
        table = osim.TimeSeriesTable(str(path))
        out[path.stem.removeprefix("hill_MuscleAnalysis_")] = (
            table.getDependentColumn("triceps_surae").to_numpy()
        )
    return out


def _check_readings(outputs: dict[str, np.ndarray], run) -> dict[str, float]:
    """Every MuscleAnalysis reading of the schema against the run; the deviations by output."""
    ts, hill = run.timeseries, muscle_law.HillMuscle(run.plan.params)
    deviations = {}
    for reading in MUSCLE_ANALYSIS_READINGS:
        assert reading.output in outputs, reading.output  # every output the schema names
        if not reading.column:
            continue
        got = outputs[reading.output] * muscle_analysis_factor(reading.factor, hill)
        want = ts[reading.column]
        assert got.shape == want.shape  # one row per sample of the .mot
        # Lengths and forces sample by sample; rates and powers, which pass through zero,
        # against their peak. OpenSim differentiates a spline through the coordinates for the
        # speeds (measured 1e-4 of the peak velocity), and prints 8 decimals (2e-7 of a length).
        scale = np.abs(want) if reading.column.endswith(("_m", "_N")) else np.max(np.abs(want))
        deviations[reading.output] = float(np.max(np.abs(got - want) / scale))
        assert deviations[reading.output] <= ANALYSIS_RTOL, (reading.output, deviations)
    # The Achilles tension is the muscle's line force but for the 0.05 kg bead's inertia.
    deviations["tendon_force_N"] = float(
        np.max(np.abs(outputs["TendonForce"] - ts["tendon_force_N"]) / ts["tendon_force_N"])
    )
    assert deviations["tendon_force_N"] <= ANALYSIS_RTOL
    # The fibre's reading that an OpenSim user sees first: FiberLength = l_f / cos(alpha).
    assert_allclose(outputs["FiberLength"] * hill.cos_alpha, ts["fibre_length_m"],
                    rtol=ANALYSIS_RTOL)
    assert_allclose(outputs["PennationAngle"], 0.0, atol=0.0)
    return deviations


def test_muscle_analysis_reads_the_hill_run_as_the_schema_says(tmp_path):
    # Reduced settings: the paper scenario's first 50 ms (the free jump's whole window: below).
    run = simulate("paper", "opensim", muscle_model="hill", duration_s=0.05, timestep_s=GRID_S)
    run.write(tmp_path / "run", ("sto",))
    model = _export(tmp_path, "--scenario", "paper", "--muscle", "hill")
    outputs = _muscle_analysis(model, tmp_path / "run", tmp_path / "analysis")
    _check_readings(outputs, run)


@pytest.fixture(scope="module")
def free_hill_files(tmp_path_factory):
    """The tutorial's files: the free Hill run (run_hill/) and its export (leg_free_hill.osim)."""
    folder = tmp_path_factory.mktemp("hill")
    assert main(["--quiet", "simulate", "--engine", "opensim", "--scenario", "free", "--muscle",
                 "hill", "--timestep", str(GRID_S), "--out", str(folder / "run_hill")]) == 0
    assert main(["--quiet", "export-osim", "--scenario", "free", "--muscle", "hill", "--out",
                 str(folder / "leg_free_hill.osim")]) == 0
    return folder


@pytest.mark.slow  # about 35 s: the free Hill run and its export (which runs it again)
def test_muscle_analysis_reads_the_free_hill_jump_as_the_schema_says(free_hill_files):
    folder = free_hill_files
    outputs = _muscle_analysis(folder / "leg_free_hill.osim", folder / "run_hill",
                               folder / "analysis_test")
    deviations = _check_readings(outputs, load(folder / "run_hill"))
    assert deviations["TendonForce"] < ANALYSIS_RTOL


def _tutorial_block(marker: str) -> str:
    text = (ROOT / "docs" / "tutorials" / "opensim.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    (block,) = [b for b in blocks if marker in b]
    return block


@pytest.mark.slow  # the free Hill files above, then the analysis itself (2 s)
def test_the_tutorials_muscle_analysis_runs_and_agrees(free_hill_files, monkeypatch, capsys):
    monkeypatch.chdir(free_hill_files)
    namespace: dict = {}
    exec(compile(_tutorial_block("MuscleAnalysis"), "opensim.md", "exec"), namespace)
    # what the tutorial prints: OpenSim's tendon force and fibre against the package's
    assert namespace["tendon_deviation"] <= ANALYSIS_RTOL
    assert namespace["fibre_deviation"] <= ANALYSIS_RTOL
    assert "TendonForce" in capsys.readouterr().out
