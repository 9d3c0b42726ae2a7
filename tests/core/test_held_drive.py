"""A held excitation table (core.drive.TableDrive, held): the piecewise-constant
excitation of the optimal jump's search, read alike by MuJoCo and the bond graph."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import Parameters
from mtc_mujoco.core.drive import TableDrive
from mtc_mujoco.core.errors import ArgumentError

STEP = TableDrive(np.array([0.0, 0.2, 0.4, 0.5]), np.array([0.01, 1.0, 1.0, 1.0]),
                  kind="excitation_1", held=True)


def test_a_held_table_holds_each_sample_to_the_next():
    params = Parameters(muscle_model="hill", hill_activation="excitation")
    t = np.array([0.0, 0.1, 0.2 - 1e-6, 0.2, 0.2 + 1e-6, 0.45, 0.5])
    # the last sample at or before t, exactly (no interpolation)
    assert_allclose(STEP.hill_control(params, t), [0.01, 0.01, 0.01, 1.0, 1.0, 1.0, 1.0],
                    rtol=0, atol=0)
    # a grid time k dt rounded just below a switch reads the switch's level
    assert STEP.hill_control(params, 2000 * 1e-4) == 1.0
    assert STEP.value_range() == (0.01, 1.0)
    assert np.isnan(STEP._value(0.6))  # never extrapolated


def test_held_and_spline_tables_are_different_drives():
    values = np.array([0.2, 0.4, 0.6, 0.8])  # a ramp: its spline stays in [0, 1]
    spline = TableDrive(STEP.time_s, values, kind="excitation_1")
    held = TableDrive(STEP.time_s, values, kind="excitation_1", held=True)
    assert spline != held and spline.sha256 != held.sha256
    assert held.to_dict()["interpolation"] == "held"
    assert "interpolation" not in spline.to_dict()


@pytest.mark.parametrize("kind", ["activation_1", "muscle_force_N"])
def test_only_an_excitation_is_held(kind):
    with pytest.raises(ArgumentError, match="a held table is an excitation_1 table only"):
        TableDrive(STEP.time_s, STEP.values, kind=kind, held=True)


def test_mujoco_runs_a_held_table_as_the_step_excitation():
    from mtc_mujoco.engines.simulate import simulate

    base = Parameters(muscle_model="hill", hill_activation="excitation")
    held = simulate("free", "mujoco", params=base, drive=STEP, duration_s=0.45).summary
    step = simulate("free", "mujoco", params=base.replace(
        hill_excitation_initial=0.01, hill_excitation=1.0, hill_excitation_onset_s=0.2),
        duration_s=0.45).summary
    # the same controls at every step (u(t_k) of the same step function): the same numbers,
    # to rounding (1e-12 relative)
    for key in ("body_rise_peak_m", "takeoff_event_time_s", "tendon_force_peak_N"):
        assert_allclose(held[key], step[key], rtol=1e-12)
