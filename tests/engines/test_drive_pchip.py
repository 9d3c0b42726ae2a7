"""Bounded drive tables (activation, excitation) read by PCHIP in every engine; force tables by
the natural cubic spline; --drive-column on a CSV of many columns.

The envelope here is an excitation sampled at 1 kHz that touches 1 and holds it (a clipped
sine): the natural spline through it overshoots 1 by 1.9e-5 between samples, past the 1e-6 the
range check allows, so the table would be refused under it; PCHIP keeps it inside [0, 1].
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.interpolate import CubicSpline, PchipInterpolator

from mtc_mujoco import TableDrive, simulate
from mtc_mujoco.cli import main
from mtc_mujoco.core.activation import floored_excitation
from mtc_mujoco.core.drive_files import read_drive
from mtc_mujoco.core.drive_kinds import SPLINE_SLACK_RELATIVE
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters

HILL = {"muscle_model": "hill", "hill_activation": "excitation"}
TIMES = np.arange(301) * 1e-3  # 0.3 s at 1 kHz
ENVELOPE = np.clip(0.05 + 1.2 * np.sin(np.pi * TIMES / 0.3), 0.0, 1.0)
FINE = np.linspace(0.0, 0.3, 300001)  # 1 us


def test_the_envelope_overshoots_under_the_natural_spline():
    # the premise: scipy's natural spline through these samples leaves [0, 1]
    overshoot = float(np.max(CubicSpline(TIMES, ENVELOPE, bc_type="natural")(FINE))) - 1.0
    assert overshoot > SPLINE_SLACK_RELATIVE


@pytest.mark.parametrize("kind", ["excitation_1", "activation_1"])
def test_a_bounded_table_is_pchip_and_stays_in_its_range(kind):
    table = TableDrive(TIMES, ENVELOPE, kind, "envelope")
    assert table.interpolation == "pchip"
    values = table.spline(FINE)
    assert values.min() >= 0.0 and values.max() <= 1.0
    # the interpolant is scipy's PCHIP, the same numbers
    assert_array_equal(values, PchipInterpolator(TIMES, ENVELOPE)(FINE))
    assert table.value_range() == (float(ENVELOPE.min()), 1.0)


def test_a_force_table_keeps_the_natural_spline():
    force = 1300.0 + 1300.0 * np.sin(5.5 * TIMES)
    table = TableDrive(TIMES, force, "muscle_force_N", "force")
    assert table.interpolation == "natural"
    assert_array_equal(table.spline(FINE), CubicSpline(TIMES, force, bc_type="natural")(FINE))
    assert_array_equal(table.force_rate_N_per_s(Parameters(), FINE),
                       CubicSpline(TIMES, force, bc_type="natural")(FINE, 1))


def test_mujoco_and_the_bond_graph_read_the_same_pchip():
    from mtc_mujoco.engines.mujoco.hill import hill_control_sequence

    params = Parameters(**HILL)
    table = TableDrive(TIMES, ENVELOPE, "excitation_1", "envelope")
    steps = np.arange(0, 3001) * 1e-4
    # MuJoCo's controls: the floored PCHIP at its step times, bit for bit
    controls = np.asarray(hill_control_sequence(params, steps, table)[:, 0])
    expected = floored_excitation(params, PchipInterpolator(TIMES, ENVELOPE)(steps))
    assert_array_equal(controls, expected)
    # the bond graph integrates the dynamics of the same u(t) (`hill_control`)
    assert_array_equal(table.hill_control(params, steps), expected)


@pytest.mark.slow
def test_mujoco_and_the_bond_graph_agree_under_the_envelope():
    table = TableDrive(TIMES, ENVELOPE, "excitation_1", "envelope")
    window = 0.06
    mujoco = simulate("free", "mujoco", duration_s=window, drive=table, **HILL)
    graph = simulate("free", "bondgraph", duration_s=window, drive=table, **HILL)
    # as for the smooth ramp of test_drive_excitation: MuJoCo's explicit 0.1 ms activation
    # step lags the exact a(t) by about h a' / 2, and the force follows a: a few 1e-3
    assert_allclose(mujoco.summary["tendon_force_peak_N"], graph.summary["tendon_force_peak_N"],
                    rtol=5e-3)


def test_drive_column_picks_a_column_of_any_csv(tmp_path, capsys):
    # a CSV like optimize's optimal_timeseries.csv: time, excitation, activation, more
    path = tmp_path / "optimal_timeseries.csv"
    rows = "\n".join(f"{t!r},{u!r},{0.5 * u!r},0.0" for t, u in zip(TIMES.tolist(),
                                                                   ENVELOPE.tolist(),
                                                                   strict=True))
    path.write_text(f"time_s,excitation,activation,foot_angle_rad\n{rows}\n")
    table = read_drive(path, "excitation", "excitation_1")
    assert_array_equal(table.values, ENVELOPE)
    assert table.column == "excitation"
    with pytest.raises(ArgumentError, match="holds 3 value columns"):
        read_drive(path, None, "excitation_1")
    assert main(["simulate", "--scenario", "free", "--engine", "mujoco", "--muscle", "hill",
                 "--hill-activation", "excitation", "--drive", str(path), "--drive-column",
                 "excitation", "--drive-kind", "excitation_1", "--duration", "0.02"]) == 0
    assert "tendon" in capsys.readouterr().out
