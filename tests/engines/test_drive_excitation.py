"""An excitation table (drive kind ``excitation_1``) for the Hill muscle with hill_activation
"excitation": the table's u(t) through the first-order activation dynamics from the holding
activation a0, in MuJoCo and the bond graph (free scenario).

Checks against what the test builds itself: a constant-1 table against hill_activation
"maximal" (u = 1 too) and a constant-u table against the step excitation with onset 0 (u from
t = 0): the same u(t) and a0 reach each engine, so the runs must agree to rounding; a smooth
ramp against the documented law da/dt = (u - a) / tau (tau = tau_act (0.5 + 1.5 a) while u > a,
else tau_deact / (0.5 + 1.5 a)), integrated here with scipy's solve_ivp (the bond graph) and
stepped here by explicit Euler as MuJoCo's dyntype muscle steps it (MuJoCo).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from mtc_mujoco import TableDrive, simulate
from mtc_mujoco.cli import main
from mtc_mujoco.core.drive_files import drive_csv_text, read_drive
from mtc_mujoco.core.errors import ArgumentError, UnsupportedRun
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.registry import make_plan

HILL = {"muscle_model": "hill", "hill_activation": "excitation"}
WINDOW_S = 0.04  # the free scenario's first 40 ms: the ramp's rise and the force's response
TIMES = np.arange(101) * 5e-4  # 0 to 50 ms at 2 kHz: past the window and its 1 ms margin
ENGINES = ("mujoco", "bondgraph")
KEYS = ("tendon_force_peak_N", "tendon_force_peak_time_s", "tendon_elongation_peak_mm")
# The same u(t) and a0 reach the engine in both runs (the PCHIP of a constant is that
# constant, exactly: its slopes are zero), so they agree bit for bit; 1e-12 leaves room for
# rounding only.
SAME_RTOL = 1e-12


def _table(values, times=TIMES) -> TableDrive:
    return TableDrive(times, values, "excitation_1", "test excitation")


def _same(a, b) -> None:
    for key in KEYS:
        assert_allclose(b.summary[key], a.summary[key], rtol=SAME_RTOL, err_msg=key)
    for column in ("activation", "tendon_force_N", "fibre_length_m"):
        assert_allclose(b.timeseries[column], a.timeseries[column], rtol=SAME_RTOL,
                        atol=0, err_msg=column)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_constant_one_table_is_the_maximal_effort(engine):
    maximal = simulate("free", engine, duration_s=WINDOW_S, muscle_model="hill",
                       hill_activation="maximal")
    table = simulate("free", engine, duration_s=WINDOW_S, drive=_table(np.ones_like(TIMES)),
                     **HILL)
    _same(maximal, table)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_constant_table_is_the_step_excitation_from_t0(engine):
    step = simulate("free", engine, duration_s=WINDOW_S, hill_excitation=0.6,
                    hill_excitation_onset_s=0.0, **HILL)
    table = simulate("free", engine, duration_s=WINDOW_S,
                     drive=_table(np.full_like(TIMES, 0.6)), **HILL)
    _same(step, table)


def _ramp(t):
    """A smooth rise of the excitation from 0.2 to 0.9 about t = 15 ms over ~5 ms."""
    return 0.2 + 0.35 * (1.0 + np.tanh((np.asarray(t) - 0.015) / 0.005))


def _holding_activation(params: Parameters) -> float:
    """a0 at the start fibre length l_opt: MuJoCo's curves give FL(1) = 1 and no passive force
    there, so the isometric line force cos(alpha) a F_max is Eq. 1's C when
    a0 = C / (cos(alpha) F_max)."""
    return params.force_offset_N / (math.cos(params.hill_pennation_rad)
                                    * params.hill_max_isometric_force_N)


def _rate(u, a, params: Parameters):
    """The documented law (the module's docstring), with u and a clipped to [0, 1] in tau."""
    a_c = min(max(a, 0.0), 1.0)
    tau = (params.hill_activation_time_constant_s * (0.5 + 1.5 * a_c) if u > a_c
           else params.hill_deactivation_time_constant_s / (0.5 + 1.5 * a_c))
    return (u - a) / tau


def _spline_error(table: TableDrive) -> float:
    """The largest miss of the table's interpolant (an excitation's PCHIP, scipy's) on the ramp
    it samples, on a 5 us grid: measured 1.1e-5, at t = 14.4 ms where the ramp is steepest
    (PCHIP is third-order accurate on smooth samples, a natural spline fourth)."""
    s = np.linspace(0.0, TIMES[-1], 10001)
    return float(np.max(np.abs(table.spline(s) - _ramp(s))))


def test_a_smooth_ramp_follows_the_activation_law_in_the_bond_graph():
    """The tolerance: the spline's miss on the ramp (`_spline_error`) bounds the activation's,
    the first-order filter having a gain <= 1 (a is a weighted mean of a0 and past u); plus 1e-9
    for the solvers (rtol 1e-10 on a <= 1). Measured: 4.1e-7."""
    params = Parameters(**HILL)
    table = _table(_ramp(TIMES))
    result = simulate("free", "bondgraph", duration_s=WINDOW_S, drive=table, **HILL)
    t = result.timeseries["time_s"]
    expected = solve_ivp(lambda s, y: [_rate(float(_ramp(s)), y[0], params)], (0.0, t[-1]),
                         [_holding_activation(params)], t_eval=t, rtol=1e-11, atol=1e-13,
                         method="LSODA").y[0]
    assert_allclose(result.timeseries["activation"], expected, rtol=0,
                    atol=_spline_error(table) + 1e-9)
    assert result.timeseries["activation"][-1] > 0.7  # the ramp raised it from a0 = 0.125


def test_a_smooth_ramp_is_mujocos_excitation_at_every_step():
    """MuJoCo's activation state under ctrl u(t_k): act_(k+1) = act_k + h (u_k - act_k) / tau
    from a0 (explicit Euler, stepped here on the ramp itself). The tolerance: the controls are
    the spline at t_k, off the ramp by at most `_spline_error`; each step is a convex
    combination of act and u (h < tau), so the difference never grows past it. Measured:
    4.0e-7."""
    params = Parameters(**HILL)
    table = _table(_ramp(TIMES))
    result = simulate("free", "mujoco", duration_s=WINDOW_S, drive=table, **HILL)
    t = result.timeseries["time_s"]
    act = [_holding_activation(params)]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        act.append(act[k] + h * _rate(float(_ramp(t[k])), act[k], params))
    assert_allclose(result.timeseries["activation"], act, rtol=0,
                    atol=_spline_error(table) + 1e-12)
    graph = simulate("free", "bondgraph", duration_s=WINDOW_S, drive=table, **HILL)
    # MuJoCo's 0.1 ms explicit step lags the exact a(t) by about h a' / 2 (a' up to ~40 /s on
    # the ramp: 2e-3; measured 7e-4 of a = 0.78), and the force follows a, so the tendon force
    # peaks agree to a few 1e-3 (measured 1.0e-3)
    assert_allclose(result.summary["tendon_force_peak_N"], graph.summary["tendon_force_peak_N"],
                    rtol=5e-3)


def test_the_table_reads_from_files_and_the_step_fields_are_not_read(tmp_path):
    path = tmp_path / "u.csv"
    path.write_text(drive_csv_text(_table(_ramp(TIMES))))
    assert path.read_text().startswith("time_s,excitation_1\n")
    table = read_drive(path)
    assert table.kind == "excitation_1"
    sto = tmp_path / "u.sto"
    rows = "\n".join(f"{float(t)!r}\t{float(u)!r}"
                     for t, u in zip(TIMES, _ramp(TIMES), strict=True))
    sto.write_text(f"u\nendheader\ntime\tsoleus_r\n{rows}\n")
    assert read_drive(sto, drive_kind="excitation_1") == table  # the same samples, same sha256
    sto.write_text(f"u\nendheader\ntime\texcitation_1\n{rows}\n")
    assert read_drive(sto) == table  # its kind from the column's name
    plan = make_plan("free", "mujoco", drive=path, **HILL)
    assert plan.duration_s == pytest.approx(TIMES[-1], abs=1e-12)  # the table's end
    for name, value in (("hill_excitation", 0.5), ("hill_excitation_onset_s", 0.01),
                        ("hill_excitation_initial", 0.1)):
        with pytest.raises(ArgumentError, match=f"{name} is set but not read .*excitation u"):
            make_plan("free", "mujoco", drive=table, **{name: value}, **HILL)
    with pytest.raises(ArgumentError, match="force_amplitude_N is set but not read .*only the "
                                            "start force"):
        make_plan("free", "mujoco", drive=table, force_amplitude_N=1000.0, **HILL)
    make_plan("free", "mujoco", drive=table, force_offset_N=1400.0, **HILL)  # the start force


def _refused(capsys, argv) -> str:
    assert main(argv) == 2
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    return lines[0]


def test_bad_excitation_tables_are_refused_in_one_line(tmp_path, capsys):
    high = tmp_path / "high.csv"
    high.write_text("time_s,excitation_1\n0,0.1\n0.01,1.2\n0.02,0.3\n0.05,0.4\n")
    with pytest.raises(ArgumentError, match="excitation_1 at t = 0.01 s is 1.2, outside "
                                            r"\[0, 1\] \(an excitation lies in"):
        make_plan("free", "mujoco", drive=high, **HILL)
    line = _refused(capsys, ["simulate", "--scenario", "free", "--muscle", "hill", "--set",
                             "hill_activation=excitation", "--drive", str(high), "--out",
                             str(tmp_path / "out")])
    assert "an excitation lies in [0, 1]" in line
    assert not (tmp_path / "out").exists()
    table = _table(_ramp(TIMES))
    for mode, why in (("derived", "is the activation itself"),
                      ("dynamics", "takes Eq. 1's derived activation"),
                      ("maximal", "sets the excitation u = 1 itself")):
        with pytest.raises(ArgumentError, match=f"is an excitation; hill_activation '{mode}' "
                                                f"{why}.*use hill_activation excitation"):
            make_plan("free", "mujoco", drive=table, muscle_model="hill", hill_activation=mode)
    with pytest.raises(ArgumentError, match="muscle_model 'eq1' takes muscle_force_N"):
        make_plan("free", "mujoco", drive=table)
    with pytest.raises(ArgumentError, match="spans 0 to 0.05 s; the run asks for 0.1 s"):
        make_plan("free", "bondgraph", drive=table, duration_s=0.1, **HILL)


def test_a_sweep_under_an_excitation_table_may_vary_the_start_force_only():
    from mtc_mujoco.studies.sweep.run import check_swept_drive

    plan = make_plan("free", "mujoco", drive=_table(_ramp(TIMES)), **HILL)
    check_swept_drive(plan, ["force_offset_N", "body_mass_kg"])  # read: the start force
    with pytest.raises(ArgumentError, match="force_amplitude_N is swept"):
        check_swept_drive(plan, ["force_amplitude_N"])


def test_mujocos_step_bound_takes_the_largest_activation_the_table_can_give():
    """The bound's force is the eccentric plateau cos(alpha) a_peak F_max fvmax (MuJoCo's
    curves), a_peak the table's largest excitation, or a0 where the table stays below it (the
    dynamics start at a0 and fall from there)."""
    from mtc_mujoco.engines.mujoco.steps import bound_force_N

    params = Parameters(**HILL)
    plateau = math.cos(params.hill_pennation_rad) * params.hill_max_isometric_force_N \
        * params.hill_fvmax
    low = _table(np.full_like(TIMES, 0.05))  # below a0 = 0.125
    # (rtol 1e-12: the same products, in another order)
    assert_allclose(bound_force_N(params, low), _holding_activation(params) * plateau,
                    rtol=1e-12)
    assert_allclose(bound_force_N(params, _table(_ramp(TIMES))),
                    float(np.max(_table(_ramp(TIMES)).spline(np.linspace(0, 0.05, 10001))))
                    * plateau, rtol=1e-6)  # the spline's largest value, found on a 5 us grid


def test_opensim_refuses_the_excitation_table():
    with pytest.raises(UnsupportedRun) as error:
        make_plan("free", "opensim", drive=_table(_ramp(TIMES)), **HILL)
    assert "\n" not in str(error.value) and "excitation" in str(error.value)


def test_an_excitation_table_within_the_window_but_not_its_margin_runs():
    """The dynamics stop at the table's end when it ends inside the 1 ms margin past the
    window: a table exactly as long as the run is taken."""
    times = np.arange(81) * 5e-4  # ends at 40 ms, the window's end
    result = simulate("free", "bondgraph", duration_s=WINDOW_S, drive=_table(_ramp(times),
                                                                             times), **HILL)
    assert np.all(np.isfinite(result.timeseries["activation"]))
