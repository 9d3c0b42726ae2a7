"""The muscle's drive: a table that samples Eq. 1 reproduces the Eq. 1 run in every engine, the
readers, the plan that carries a table, sweeps under a table.

Why 1e-4 holds (relative, on every peak). The test's table samples Eq. 1 every h = 1 ms; the
natural cubic spline through a smooth signal is off it by about h^4 max|F''''| / 384, for
F = C + A sin(omega t) A (h omega)^4 / 384 = 1300 N x (5.5e-3)^4 / 384 = 3.1e-9 N, 1.2e-12 of the
2600 N peak (the natural end condition F'' = 0 is Eq. 1's own at t = 0, and the table's other
end lies 29 knots past the window, where its effect has decayed by 0.27^29). An engine's
response moves by as much, plus what its own error control allows on another right-hand side:
MuJoCo steps a fixed grid (nothing more), the bond graph's rtol is 1e-10, OpenSim's accuracy
1e-7. The peak time is a parabola's vertex through three samples h_s apart; an error d in them
moves it by about d / (F'' h_s) (F'' = A omega^2 = 3.9e4 N/s^2): the bond graph's 1e-10 of
2600 N on its 0.1 ms grid by 7e-8 s, 2e-7 of the 0.286 s; OpenSim's 1e-7, on the 0.5 ms grid
its run here uses, by 1.3e-5 s, 5e-5 of it even as sample-to-sample noise (its error varies
smoothly along the run, which moves the vertex by only e' / F'' = 4e-8 s). So 1e-4 holds with
margin (measured: 1e-8 or less on every peak, 1e-12 or less on the forces).
"""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import TableDrive, load, read_drive, run_plan, simulate
from mtc_mujoco.cli import main
from mtc_mujoco.core.drive import EQUATION_ONE
from mtc_mujoco.core.drive_files import drive_csv_text
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.run_options import opensim_available
from mtc_mujoco.engines.registry import make_plan

# Table 1's Eq. 1 as a tension, written out here (not taken from the code under test)
C_N, A_N, OMEGA = 1300.0, 1300.0, 5.5
WINDOW_S = math.pi / OMEGA
TIMES = np.arange(601) * 1e-3  # 0 to 0.6 s at 1 kHz: past the window pi/omega = 0.571 s
FORCE = C_N + A_N * np.sin(OMEGA * TIMES)
PEAKS = ("tendon_force_peak_N", "tendon_force_peak_time_s", "tendon_elongation_peak_mm",
         "toe_reaction_force_peak_N")
RTOL = 1e-4  # see the module's docstring


def _table(values=FORCE, kind="muscle_force_N", times=TIMES) -> TableDrive:
    return TableDrive(times, values, kind, "test table")


def _same_peaks(a: dict, b: dict, keys=PEAKS) -> None:
    for key in keys:
        assert_allclose(b[key], a[key], rtol=RTOL, err_msg=key)


ENGINE_CASES = [
    ("paper", "analytic", {}),
    ("paper", "bondgraph", {}),
    ("paper", "mujoco", {}),
    ("free", "bondgraph", {}),
    ("free", "mujoco", {}),
    pytest.param("paper", "opensim", {"timestep_s": 5e-4}, marks=pytest.mark.slow),
    pytest.param("free", "opensim", {}, marks=pytest.mark.slow),
]


@pytest.mark.parametrize(("scenario", "engine", "kw"), ENGINE_CASES)
def test_a_table_sampling_eq1_reproduces_the_eq1_run(scenario, engine, kw):
    if engine == "opensim" and not opensim_available():
        pytest.skip("OpenSim is not installed")
    eq1 = simulate(scenario, engine, duration_s=WINDOW_S, **kw)
    table = simulate(scenario, engine, duration_s=WINDOW_S, drive=_table(), **kw)
    assert len(table.timeseries["time_s"]) == len(eq1.timeseries["time_s"])
    _same_peaks(eq1.summary, table.summary)
    # the force the engines were given: the spline's interpolation error, 1.2e-12 of the peak
    assert_allclose(table.timeseries["muscle_force_N"], eq1.timeseries["muscle_force_N"],
                    rtol=0, atol=1e-9 * (C_N + A_N))


def _activation(params: Parameters) -> np.ndarray:
    """Eq. 1 as the Hill muscle's activation at the start fibre length l_opt: MuJoCo's curves
    give FL(1) = 1 and no passive force at or below l_opt, so the isometric line force
    cos(alpha) a F_max is F(t) when a = F(t) / (cos(alpha) F_max)."""
    return FORCE / (math.cos(params.hill_pennation_rad) * params.hill_max_isometric_force_N)


def _activation_at(params: Parameters, t: np.ndarray) -> np.ndarray:
    """`_activation` at any times ``t`` [s] (Eq. 1 itself, not its samples)."""
    force = C_N + A_N * np.sin(OMEGA * t)
    return force / (math.cos(params.hill_pennation_rad) * params.hill_max_isometric_force_N)


@pytest.mark.slow
@pytest.mark.parametrize(("scenario", "engine", "window", "step"), [
    ("paper", "bondgraph", WINDOW_S, 5e-4), ("paper", "mujoco", WINDOW_S, None),
    ("free", "bondgraph", 0.1, None), ("free", "mujoco", 0.1, None),
])
def test_an_activation_table_reproduces_the_hill_muscles_derived_activation(scenario, engine,
                                                                             window, step):
    # (the Hill graphs run on the numeric engine: the paper one samples every 0.5 ms here)
    params = Parameters(muscle_model="hill")
    eq1 = simulate(scenario, engine, params=params, duration_s=window, timestep_s=step)
    table = simulate(scenario, engine, params=params, duration_s=window, timestep_s=step,
                     drive=_table(_activation(params), "activation_1"))
    _same_peaks(eq1.summary, table.summary, PEAKS[:3])
    drive = _table(_activation(params), "activation_1")
    # every engine follows the table's own interpolant (an activation's PCHIP) at its output
    # times: to rounding and the solvers' 1e-10 (as above)
    t = table.timeseries["time_s"]
    assert_allclose(table.timeseries["activation"], drive.spline(t), rtol=0, atol=1e-9)
    # and that interpolant misses Eq. 1's activation by PCHIP's own error on the sampled sine
    # (its slopes are harmonic means of the secants: about h^2 a'' / 8, measured 3.9e-7 on a
    # <= 0.25 at h = 1 ms), measured here on a fine grid, plus the same 1e-9
    fine = np.linspace(0.0, window, 20001)
    exact = _activation_at(params, fine)
    miss = float(np.max(np.abs(drive.spline(fine) - exact)))
    assert_allclose(table.timeseries["activation"], eq1.timeseries["activation"], rtol=0,
                    atol=miss + 1e-9)


def test_the_eq1_constants_are_not_read_under_a_table():
    """The same table under other Eq. 1 constants (carried by the Parameters object, not set
    for this run) gives the same numbers, bit for bit: nothing reads them."""
    other = Parameters(force_offset_N=800.0, force_amplitude_N=500.0,
                       force_frequency_rad_per_s=3.0)
    for scenario, engine in (("paper", "analytic"), ("paper", "bondgraph"), ("paper", "mujoco"),
                             ("free", "mujoco"), ("free", "bondgraph")):
        a = simulate(scenario, engine, duration_s=WINDOW_S, drive=_table())
        b = simulate(scenario, engine, duration_s=WINDOW_S, drive=_table(), params=other)
        for key, value in a.summary.items():
            if key != "parameters":
                assert b.summary[key] == value, (scenario, engine, key)


def test_setting_an_eq1_constant_with_a_table_is_refused(capsys, tmp_path):
    with pytest.raises(ArgumentError, match="force_amplitude_N is set but not read .*drive table"):
        make_plan("paper", "mujoco", drive=_table(), force_amplitude_N=1000.0)
    path = tmp_path / "force.csv"
    path.write_text(drive_csv_text(_table()))
    line = _refused(capsys, ["simulate", "--drive", str(path), "--set",
                             "force_offset_N=1400", "--out", str(tmp_path / "o")])
    assert "force_offset_N is set but not read" in line
    assert not (tmp_path / "o").exists()


def test_the_default_window_is_the_tables_end_and_a_longer_one_is_refused():
    for engine in ("mujoco", "analytic"):  # 2.5 ms and 0.1 ms steps, 240 and 6000 of them
        plan = make_plan("paper", engine, drive=_table())
        assert plan.duration_s == TIMES[-1]
        # the grid's k dt rounds to within a few ulps of the end, which reads as the end
        assert_allclose(plan.times[-1], TIMES[-1], rtol=4 * np.finfo(float).eps)
    closed = simulate("paper", "analytic", drive=_table())
    assert np.isfinite(closed.timeseries["muscle_force_N"][-1])
    # a window that is no whole number of steps ends at the last step inside the table
    short = _table(times=np.linspace(0.0, 0.5013, 601))
    plan = make_plan("paper", "mujoco", drive=short)
    assert plan.times[-1] <= 0.5013 and 0.5013 - plan.times[-1] < plan.timestep_s
    with pytest.raises(ArgumentError, match=r"spans 0 to 0\.6 s; the run asks for 0\.7 s"):
        make_plan("paper", "analytic", duration_s=0.7, drive=_table())
    late = _table(times=TIMES + 0.01)
    with pytest.raises(ArgumentError, match=r"starts at 0\.01 s, after the run's start"):
        make_plan("paper", "analytic", drive=late)


def test_mujoco_control_range_and_keyframe_follow_the_table():
    from mtc_mujoco.engines.mujoco.model import build_model, spec_for
    from mtc_mujoco.engines.mujoco.variants import diff_models, variant_model

    # a force whose largest value lies between two samples: the range is the spline's
    times = np.linspace(0.0, 0.6, 7)
    values = np.array([900.0, 1500.0, 2000.0, 2000.0, 1400.0, 1000.0, 800.0])
    table = _table(values, times=times)
    low, high = table.value_range()
    assert high > values.max() and low <= values.min()
    model = build_model("paper", drive=table)
    assert_allclose(model.actuator_ctrlrange[0], [low, high], rtol=0)
    assert model.key("start").ctrl[0] == values[0]
    # the batch path's model (numbers written into a template's copy) is the spec's compile
    plan = make_plan("paper", "mujoco", drive=table)
    written = variant_model(plan)
    compiled = spec_for(plan.params, "paper", timestep_s=plan.timestep_s, drive=table).compile()
    assert not {k for k in diff_models(written, compiled) if not k.startswith("stat.")}


def test_a_plan_with_a_table_pickles_and_equal_tables_give_equal_plans():
    a = make_plan("paper", "mujoco", drive=_table())
    b = make_plan("paper", "mujoco", drive=TableDrive(TIMES.copy(), FORCE.copy(),
                                                       "muscle_force_N", "another name"))
    assert a == b and hash(a) == hash(b)  # a table is its samples, not its file's name
    c = make_plan("paper", "mujoco", drive=_table(FORCE * 0.99))
    assert c != a
    again = pickle.loads(pickle.dumps(a))
    assert again == a and hash(again) == hash(a)
    assert_allclose(again.drive.force_N(again.params, 0.3), a.drive.force_N(a.params, 0.3),
                    rtol=0)
    assert make_plan("paper", "mujoco").drive is EQUATION_ONE


def test_a_run_folder_holds_its_table_and_repeats_the_run(tmp_path):
    result = simulate("paper", "mujoco", drive=_table())
    result.write(tmp_path / "run")
    plan = json.loads((tmp_path / "run" / "summary.json").read_text())["plan"]
    assert plan["drive"]["kind"] == "muscle_force_N"
    assert plan["drive"]["samples"] == len(TIMES) and plan["drive"]["span_s"] == [0.0, 0.6]
    assert plan["drive"]["sha256"] == _table().sha256
    loaded = load(tmp_path / "run")
    assert loaded.plan == result.plan
    again = run_plan(loaded.plan)
    assert again.summary == result.summary  # the same run, bit for bit
    # a drive.csv that is not the recorded table is refused
    path = tmp_path / "run" / "drive.csv"
    path.write_text(path.read_text().replace("1300.0", "1301.0", 1))
    with pytest.raises(ArgumentError, match="not the drive table summary.json records"):
        load(tmp_path / "run")


def test_an_eq1_run_folder_has_no_drive_entry(tmp_path):
    simulate("paper", "analytic").write(tmp_path / "run")
    assert "drive" not in json.loads((tmp_path / "run" / "summary.json").read_text())["plan"]
    assert not (tmp_path / "run" / "drive.csv").exists()


# --- readers -----------------------------------------------------------------------------
def test_csv_round_trip_and_units(tmp_path):
    path = tmp_path / "force.csv"
    path.write_text(drive_csv_text(_table()))
    table = read_drive(path)
    assert table == _table() and table.source == "force.csv"
    assert_allclose(table.time_s, TIMES, rtol=0)
    assert_allclose(table.values, FORCE, rtol=0)
    # milliseconds and kilonewtons are read into seconds and newtons (a product by 1e-3 or
    # 1e3, rounded once: 1 ulp)
    lines = ["time_ms,muscle_force_kN"] + [
        f"{float(t) * 1e3!r},{float(f) / 1e3!r}" for t, f in zip(TIMES, FORCE, strict=True)]
    (tmp_path / "kn.csv").write_text("\n".join(lines) + "\n")
    other = read_drive(tmp_path / "kn.csv")
    assert_allclose(other.time_s, TIMES, rtol=1e-15, atol=1e-18)
    assert_allclose(other.values, FORCE, rtol=1e-15)


def test_pandas_and_mappings_give_the_same_table():
    import pandas as pd

    reference = _table()
    frame = pd.DataFrame({"time_s": TIMES, "muscle_force_N": FORCE})
    series = pd.Series(FORCE, index=pd.Index(TIMES, name="time_s"), name="muscle_force_N")
    for source in (frame, frame.set_index("time_s"), series,
                   {"time_s": TIMES, "muscle_force_N": FORCE}):
        assert read_drive(source) == reference


@pytest.mark.skipif(not opensim_available(), reason="OpenSim is not installed")
def test_sto_and_mot_round_trip_written_by_opensim(tmp_path):
    import opensim as osim

    table = osim.TimeSeriesTable()
    table.setColumnLabels(["soleus_r", "muscle_force_N"])
    for t, f in zip(TIMES, FORCE, strict=True):
        row = osim.RowVector(2, 0.0)
        row[0], row[1] = 0.5, float(f)
        table.appendRow(float(t), row)
    for name in ("force.sto", "force.mot"):
        osim.STOFileAdapter.write(table, str(tmp_path / name))
        got = read_drive(tmp_path / name, drive_column="muscle_force_N")
        assert got.kind == "muscle_force_N" and got.source == name
        # OpenSim writes 16 significant digits: within 1e-15 of the doubles it was given
        assert_allclose(got.time_s, TIMES, rtol=1e-15, atol=1e-18)
        assert_allclose(got.values, FORCE, rtol=1e-15)
        with pytest.raises(ArgumentError, match="2 value columns .*choose it with drive_column"):
            read_drive(tmp_path / name)
        constant = read_drive(tmp_path / name, drive_column="soleus_r", drive_kind="activation_1")
        assert constant.kind == "activation_1" and (constant.values == 0.5).all()


def test_opensims_cubic_gcvspline_is_the_natural_spline():
    pytest.importorskip("opensim")
    from mtc_mujoco.engines.opensim.model import drive_function

    rng = np.random.default_rng(0)
    # uneven knots (a recording's jitter) and noisy values
    times = np.linspace(0.0, 0.6, 40) + np.r_[0.0, rng.uniform(-4e-3, 4e-3, 38), 0.0]
    values = 1500.0 + 500.0 * np.sin(9.0 * times) + rng.normal(0.0, 20.0, 40)
    table = _table(values, times=times)
    function = drive_function(Parameters(), table)
    import opensim as osim

    t = np.linspace(times[0], times[-1], 997)
    got = np.array([-function.calcValue(osim.Vector(1, float(x))) for x in t])
    # the same interpolant computed two ways (Woltring's GCVSPL, scipy's tridiagonal solve):
    # rounding only, 1e-10 of the values' range, far below any engine's tolerance
    assert_allclose(got, table.spline(t), rtol=0, atol=1e-10 * np.ptp(values))


def _refused(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


BAD_CSV = {
    "no_time.csv": ("t,muscle_force_N\n0,1\n1,2\n2,3\n3,4\n", "no time column"),
    "decreasing.csv": ("time_s,muscle_force_N\n0,1\n0.2,2\n0.1,3\n0.3,4\n",
                       "time does not increase at sample 3"),
    "nan.csv": ("time_s,muscle_force_N\n0,1\n0.1,nan\n0.2,3\n0.3,4\n", "at sample 2 is nan"),
    "inf.csv": ("time_s,muscle_force_N\n0,1\n0.1,inf\n0.2,3\n0.3,4\n", "at sample 2 is inf"),
    "lbf.csv": ("time_s,muscle_force_lbf\n0,1\n0.1,2\n0.2,3\n0.3,4\n", "unknown unit 'lbf'"),
    "kind.csv": ("time_s,force\n0,1\n0.1,2\n0.2,3\n0.3,4\n", "'force' is not a drive kind"),
    "three.csv": ("time_s,muscle_force_N,x\n0,1,1\n0.1,2,2\n0.2,3,3\n0.3,4,4\n",
                  "holds 2 value columns"),
    "short.csv": ("time_s,muscle_force_N\n0,1\n0.1,2\n0.2,3\n", "needs at least 4"),
    "text.csv": ("time_s,muscle_force_N\n0,1\n0.1,two\n0.2,3\n0.3,4\n", "'two', not a number"),
    "push.csv": ("time_s,muscle_force_N\n0,1\n0.1,-2\n0.2,3\n0.3,4\n", "a muscle cannot push"),
    "spike.csv": ("time_s,muscle_force_N\n0,1\n0.1,1\n0.2,2000\n0.3,1\n0.4,1\n0.5,1\n",
                  "natural cubic spline reaches"),
    "slack.csv": ("time_s,muscle_force_N\n0,0\n0.1,2\n0.2,3\n0.7,4\n", "no tension at t = 0"),
    "active.csv": ("time_s,activation_1\n0,0.1\n0.1,1.2\n0.2,0.3\n0.7,0.4\n",
                   "an activation lies in"),
    "force.txt": ("time_s,muscle_force_N\n", "unknown file type '.txt'"),
}


@pytest.mark.parametrize("name", sorted(BAD_CSV))
def test_bad_tables_are_refused_in_one_line(name, tmp_path, capsys):
    text, message = BAD_CSV[name]
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ArgumentError, match=message) as error:
        make_plan("paper", "analytic", drive=path)
    assert "\n" not in str(error.value)
    line = _refused(capsys, ["simulate", "--engine", "analytic", "--drive", str(path),
                             "--out", str(tmp_path / "out")])
    assert message.replace("\\", "") in line or message in line
    assert not (tmp_path / "out").exists()


def test_drives_that_do_not_fit_the_muscle_are_refused(tmp_path, capsys):
    activation = _table(np.full_like(TIMES, 0.2), "activation_1")
    with pytest.raises(ArgumentError, match="holds activation_1 .* muscle_model 'eq1' takes "
                                            "muscle_force_N"):
        make_plan("paper", "mujoco", drive=activation)
    with pytest.raises(ArgumentError, match="muscle_model 'hill' takes activation_1"):
        make_plan("paper", "mujoco", drive=_table(), muscle_model="hill")
    with pytest.raises(ArgumentError, match="would filter it as an excitation"):
        make_plan("paper", "mujoco", drive=activation, muscle_model="hill",
                  hill_activation="dynamics")
    with pytest.raises(ArgumentError, match="drive must be a file"):
        make_plan("paper", "mujoco", drive=(TIMES, FORCE))
    missing = tmp_path / "missing.csv"
    with pytest.raises(ArgumentError, match="does not exist"):
        make_plan("paper", "mujoco", drive=missing)
    line = _refused(capsys, ["simulate", "--drive-column", "x"])
    assert "give the file" in line


# --- studies and the command line --------------------------------------------------------
def test_a_sweep_under_a_table_gives_the_single_runs_and_holds_its_table(tmp_path):
    from mtc_mujoco.studies.sweep.run import CSV_NAME, parse_param_spec, read_sweep_csv, run_sweep

    out = tmp_path / "sweep"
    specs = [parse_param_spec("body_mass_kg=30,50")]
    report = run_sweep("paper", "mujoco", specs, out, threads=2, batch=1, plots=None,
                       drive=_table())
    assert (report.ran, report.failed) == (2, 0)
    for row in read_sweep_csv(out / CSV_NAME):
        single = simulate("paper", "mujoco", body_mass_kg=row["body_mass_kg"], drive=_table())
        for key, value in single.summary.items():
            if key != "parameters":
                assert row[key] == value, key
    settings = json.loads((out / "sweep.json").read_text())
    assert settings["drive"]["sha256"] == _table().sha256
    # resumed with the same table: nothing runs; with another, refused
    again = run_sweep("paper", "mujoco", specs, out, plots=None, drive=_table())
    assert (again.ran, again.skipped) == (0, 2)
    with pytest.raises(ArgumentError, match="holds a sweep with other settings"):
        run_sweep("paper", "mujoco", specs, out, plots=None, drive=_table(FORCE * 0.99))
    with pytest.raises(ArgumentError, match="force_amplitude_N is swept, but under a drive"):
        run_sweep("paper", "mujoco", [parse_param_spec("force_amplitude_N=800,900")],
                  tmp_path / "other", plots=None, drive=_table())
    assert not (tmp_path / "other").exists()


def test_sensitivity_refuses_an_eq1_range_under_a_table(tmp_path):
    from mtc_mujoco.studies.sensitivity.analysis import run_sensitivity

    with pytest.raises(ArgumentError, match="force_frequency_rad_per_s is swept, but under"):
        run_sensitivity("paper", "mujoco", "morris", [("force_frequency_rad_per_s", 5.0, 6.0)],
                        4, None, tmp_path / "s", drive=_table(), progress=False)
    assert not (tmp_path / "s").exists()


def test_cli_simulate_export_and_compare_take_a_drive(tmp_path, capsys):
    path = tmp_path / "force.csv"
    path.write_text(drive_csv_text(_table()))
    assert main(["simulate", "--engine", "analytic", "--drive", str(path), "--duration",
                 repr(WINDOW_S), "--out", str(tmp_path / "run")]) == 0
    assert (tmp_path / "run" / "drive.csv").read_text() == path.read_text()
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    eq1 = simulate("paper", "analytic").summary
    _same_peaks(eq1, summary)
    # an Eq. 1 run into the same folder removes the table it no longer runs under
    assert main(["simulate", "--engine", "analytic", "--out", str(tmp_path / "run"),
                 "--force"]) == 0
    assert not (tmp_path / "run" / "drive.csv").exists()
    assert main(["compare", "--drive", str(path)]) == 0
    if opensim_available():
        assert main(["export-osim", "--drive", str(path), "--out", str(tmp_path / "m.osim")]) == 0
        text = (tmp_path / "m.osim").read_text()
        assert "drive_table" in text and "GCVSpline" in text


@pytest.mark.slow
def test_an_exported_osim_runs_the_table_as_the_engine_does(tmp_path):
    """The .osim holds the table at full precision: OpenSim loads it and runs the same run."""
    pytest.importorskip("opensim")
    import opensim as osim

    from mtc_mujoco.engines.opensim.engine import simulate_opensim
    from mtc_mujoco.engines.opensim.model import write_osim

    plan = make_plan("paper", "opensim", drive=_table(), timestep_s=5e-3)
    write_osim(plan.params, "paper", tmp_path / "m.osim", drive=plan.drive)
    built, _, _ = simulate_opensim(plan)
    loaded, _, _ = simulate_opensim(plan, model=osim.Model(str(tmp_path / "m.osim")))
    for key in ("muscle_force_N", "tendon_force_N", "tendon_elongation_m"):
        # the same model and integrator from the same numbers: rounding only
        assert_allclose(loaded[key], built[key], rtol=1e-12, err_msg=key)


@pytest.mark.slow
def test_a_warp_batch_follows_the_table():
    pytest.importorskip("mujoco_warp")
    from mtc_mujoco.engines.registry import plan_variant
    from mtc_mujoco.engines.warp.batch import run_warp_batch

    base = make_plan("paper", "mujoco", duration_s=WINDOW_S, drive=_table())
    variants = [Parameters(), Parameters(body_mass_kg=50.0)]
    rows = run_warp_batch([plan_variant(base, p) for p in variants], device="cpu")
    for row, params in zip(rows, variants, strict=True):
        c = simulate("paper", "mujoco", params=params, duration_s=WINDOW_S,
                     drive=_table()).summary
        # float32 against float64: the warp backend's own bound on the tendon peaks
        # (tests/engines/test_warp.py)
        for key in ("tendon_force_peak_N", "tendon_elongation_peak_mm"):
            assert_allclose(row.summary[key], c[key], rtol=1e-4, err_msg=key)
