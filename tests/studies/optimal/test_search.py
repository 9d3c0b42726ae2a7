"""The global search's parts (studies.optimal.schedules, .problem, .search): the excitations it
runs, the problems' rules on paths, the distinct starts."""

from __future__ import annotations

import numpy as np
import pytest

from mtc_mujoco import Parameters
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.studies.optimal.options import (
    COUNTER_MOVEMENT_DIP_M,
    SEARCH_ENGINES,
    SPEED_TOLERANCE_M_PER_S,
    OptimalOptions,
)
from mtc_mujoco.studies.optimal.problem import check_fixed, fields_read, path_holds
from mtc_mujoco.studies.optimal.schedules import (
    SWITCH_GRID_S,
    constant_schedules,
    counter_movement_schedules,
    join,
    search_schedules,
)

TOLERANCE = SPEED_TOLERANCE_M_PER_S["mujoco"]  # the rules' table below, on MuJoCo's bound


def test_the_search_holds_the_single_counter_movement_family_on_a_5_ms_grid():
    batch = search_schedules(0.01, 0.45, 2048)
    assert len(batch) == 2048
    family = batch.take(np.flatnonzero(batch.family == "counter-movement"))
    onsets = family.switch_times_s[:, 0]
    # every onset from 5 ms to 0.45 s on the grid, u = a_min before and 1 after
    np.testing.assert_allclose(onsets, np.arange(1, 91) * SWITCH_GRID_S, rtol=0, atol=1e-12)
    assert np.all(family.levels[:, 0] == 0.01) and np.all(family.levels[:, 1:] == 1.0)
    # u = 1 from the start is among the constant excitations
    constant = batch.take(np.flatnonzero(batch.family == "constant"))
    assert np.any(np.all(constant.levels == 1.0, axis=1))
    # every level in [a_min, 1], every switch on the grid and sorted
    assert batch.levels.min() >= 0.01 and batch.levels.max() <= 1.0
    finite = batch.switch_times_s[np.isfinite(batch.switch_times_s)]
    np.testing.assert_allclose(finite / SWITCH_GRID_S, np.round(finite / SWITCH_GRID_S),
                               atol=1e-9)
    assert np.all(np.diff(np.nan_to_num(batch.switch_times_s, posinf=1.0), axis=1) >= 0)


def test_a_schedule_reads_as_its_held_table():
    family = counter_movement_schedules(0.01, 0.3)
    table = family.table(39, 0.5)  # onset 0.2 s
    params = Parameters(muscle_model="hill", hill_activation="excitation")
    t = np.linspace(0.0, 0.5, 1001)
    np.testing.assert_array_equal(table.hill_control(params, t),
                                  np.array([family.at(time)[39] for time in t]))
    # the effort of u = a_min for 0.2 s, then 1 to 0.3 s: 0.01^2 0.2 + 0.1
    assert family.take(np.array([39])).effort_u2_s(np.array([0.3]))[0] == pytest.approx(
        0.01**2 * 0.2 + 0.1, rel=1e-12)


def _path(speeds: list[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v = np.array(speeds)
    h = np.concatenate([[0.0], np.cumsum(v[1:] * 0.01)])
    return h[None], v[None], np.zeros((1, len(v)))


@pytest.mark.parametrize(("speeds", "squat", "counter"), [
    ([0.0, 0.1, 0.3, 0.5], True, False),  # a push: no dip
    ([0.0, -0.2, -0.3, -0.1, 0.2, 0.6], False, True),  # down, then up, once
    ([0.0, 0.2, -0.2, -0.3, 0.1, 0.6], False, False),  # up first: two changes of sign
    ([0.0, -0.2, -0.3, 0.2, -0.1, 0.6], False, False),  # down, up, down, up
    ([0.0, -0.5 * TOLERANCE, 0.2, 0.5], True, False),  # within the tolerance
    ([0.0, -1.5 * TOLERANCE, 0.2, 0.5], False, False),  # beyond it, and less than the dip
])
def test_the_problems_rules_on_paths(speeds, squat, counter):
    h, v, angle = _path(speeds)
    assert bool(path_holds("squat", h, v, angle, TOLERANCE)[0]) is squat
    assert bool(path_holds("counter-movement", h, v, angle, TOLERANCE)[0]) is counter
    assert bool(path_holds("any-path", h, v, angle, TOLERANCE)[0])


def test_every_search_engine_has_its_speed_bound():
    assert set(SPEED_TOLERANCE_M_PER_S) == set(SEARCH_ENGINES)


def test_a_squat_on_the_models_runs_allows_no_dip_and_mujocos_bound_would_allow_one():
    # u = 1 from quiet standing never moves down; u = a_min for 5 ms, then 1, dips by about
    # 1.2e-4 m/s, a counter-movement that gains its flight 0.5 % (it was the squat's "best")
    from mtc_mujoco.studies.optimal import forward
    from mtc_mujoco.studies.optimal.found import problem_params
    from mtc_mujoco.studies.optimal.model import JumpModel

    params = problem_params(Parameters(), OptimalOptions(problem="squat"))
    constant = constant_schedules(params.hill_minimum_activation)
    family = counter_movement_schedules(params.hill_minimum_activation, 0.45)
    batch = join(constant.take(np.array([len(constant) - 1])), family.take(np.array([0])))
    assert np.all(batch.levels[0] == 1.0)  # the constant u = 1, then the earliest onset
    runs = forward.run_batch(JumpModel(params), batch, 0.3)
    h, v, theta = runs.height_m, runs.velocity_m_per_s, runs.foot_angle_rad
    assert np.nanmin(v[0]) >= 0.0
    assert -SPEED_TOLERANCE_M_PER_S["mujoco"] < np.nanmin(v[1]) < -1e-5
    held = path_holds("squat", h, v, theta, SPEED_TOLERANCE_M_PER_S["model"])
    assert held.tolist() == [True, False]
    assert path_holds("squat", h, v, theta, SPEED_TOLERANCE_M_PER_S["mujoco"]).tolist() == [
        True, True]


def test_a_counter_movement_goes_down_far_enough_and_the_plate_stays_above_its_bound():
    h, v, angle = _path([0.0, -0.5 * COUNTER_MOVEMENT_DIP_M / 0.01, 0.1, 0.3])
    assert not path_holds("counter-movement", h, v, angle, TOLERANCE)[0]  # half the dip
    h, v, angle = _path([0.0, 0.1, 0.3])
    assert not path_holds("any-path", h, v, angle - 1.0, TOLERANCE)[0]  # the plate below -pi/4


def test_the_fields_the_optimal_jump_reads():
    params = Parameters(muscle_model="hill")
    read = fields_read(params)
    for name in ("body_mass_kg", "hill_max_isometric_force_N", "hill_lmin",
                 "tendon_quadratic_stiffness_N_per_m2", "plantarflexion_limit_rad",
                 "hill_activation_time_constant_s"):
        assert name in read
    for name in ("force_amplitude_N", "force_offset_N", "initial_foot_angle_rad", "muscle_model",
                 "hill_excitation_onset_s", "tendon_compliance_m_per_N", "junction_mass_kg"):
        assert name not in read
    assert "hill_lmin" not in fields_read(params.replace(hill_curves="degroote2016"))
    with pytest.raises(ArgumentError, match="^force_amplitude_N is set but not read by the "
                                            r"optimal jump \(an Eq. 1 constant"):
        check_fixed(["force_amplitude_N"], params)


@pytest.mark.parametrize(("fields", "message"), [
    ({"problem": "drop"}, "problem"), ({"goal": "jump_height"}, "goal"),
    ({"mesh_intervals": 5}, "mesh_intervals"), ({"max_contact_s": 0.01}, "max_contact_s"),
    ({"target_jump_height_m": 0.01}, "target_jump_height_m.*goal effort"),
    ({"search_engine": "mujoco", "hill_curves": "degroote2016"}, "search_engine"),
    ({"starts": 0}, "starts"),
])
def test_bad_options_are_refused_in_one_line(fields, message):
    with pytest.raises(ArgumentError, match=message) as caught:
        OptimalOptions(**fields)
    assert "\n" not in str(caught.value)
