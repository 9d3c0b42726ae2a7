"""The optimal jump found, not only converged (studies.optimal.found): from quiet standing, each
problem's optimum against its own global search and the baselines it must beat, with its
certificate and its rule checked on the replay.

Every optimum must reach the best forward run of its search: its replay on the search's engine
at most `SEARCH_MARGIN` (0.1 %) below it (the issue's criterion; the collocation's own
discretisation, measured by the replays, is 0.05 % on the default mesh)."""

from __future__ import annotations

import importlib.util

import pytest

from mtc_mujoco import Parameters
from mtc_mujoco.studies.optimal.found import optimal_jump, problem_params
from mtc_mujoco.studies.optimal.options import PROBLEMS, SEARCH_MARGIN, OptimalOptions

needs_casadi = pytest.mark.skipif(importlib.util.find_spec("casadi") is None,
                                  reason="casadi is not installed (the extra 'optimal')")


def _found(options: OptimalOptions, replay: bool = False):
    return optimal_jump(problem_params(Parameters(), options), options, replay=replay,
                        mesh_check=False)


def _held_against_search(found) -> None:
    """The certificate's own check, stated again: the optimum and its replay on the search's
    engine reach the search's best within the margin, the rule holds on the replay."""
    c = found.certificate
    assert c.starts_converged >= 1 and c.starts_tried >= c.starts_converged
    # the rise reported is the body's highest point: the flight's top (take-off height plus
    # v^2 / 2g) unless the body was higher in contact; for the rise goal, at least the goal
    jump, h = found.jump, found.jump.timeseries["body_height_m"]
    top = h[-1] - h[0] + jump.jump_height_m
    assert jump.body_rise_peak_m == pytest.approx(max(top, h.max() - h[0]), rel=1e-12)
    if jump.goal == "rise":  # the goal is the top: the same to the solver's tolerance
        assert jump.body_rise_peak_m >= jump.goal_value * (1.0 - 1e-8)
    assert found.jump.goal_value >= c.best_search_value * (1.0 - SEARCH_MARGIN)
    assert c.replay_against_search_relative >= -SEARCH_MARGIN
    own = next(r for r in c.replays if r.replay_engine == c.search_engine)
    assert own.path_rule_holds
    assert own.takeoff_reason == found.jump.takeoff_reason


@needs_casadi
@pytest.mark.parametrize("goal", ["rise", "flight"])
def test_a_small_squat_is_held_against_its_search(goal):
    """The reduced sibling of the slow checks below: a squat from the fixed families only
    (the constants and the counter-movement onsets, 111 runs), one start, 80 intervals. For
    the flight, the family's earliest onset dips by 1.2e-4 m/s and gains 0.5 %: a search that
    counted it as a squat held the optimum to a run the squat's rule forbids."""
    options = OptimalOptions(problem="squat", goal=goal, search_runs=64, starts=1,
                             mesh_intervals=80)
    found = _found(options)
    _held_against_search(found)
    c = found.certificate
    assert c.search_runs == 111  # the fixed families need more than the 64 asked for
    assert c.best_counter_movement_family_value is None  # no onset keeps the squat's rule
    # maximal constant excitation keeps the squat's rule: the optimum is at least as good
    # (the collocation against a forward run, within the margin)
    assert found.jump.goal_value >= c.best_constant_excitation_value * (1 - SEARCH_MARGIN)


@pytest.fixture(scope="module", params=["mujoco", "degroote2016"])
def optima(request):
    """Each problem's optimum at the default settings (2048 runs, 4 starts, 200 intervals),
    for one curve set."""
    out = {}
    for problem in PROBLEMS:
        out[problem] = _found(OptimalOptions(problem=problem, hill_curves=request.param))
    return out


@needs_casadi
@pytest.mark.slow  # three searches of 2048 runs and 24 IPOPT solves per curve set (~5 min)
def test_every_optimum_reaches_its_search_and_its_baselines(optima):
    for found in optima.values():
        _held_against_search(found)
        assert found.certificate.search_runs >= 2000
    squat, cm, free = (optima[p] for p in PROBLEMS)
    # the baselines, as the reported rise (the collocation's) against the forward runs:
    # the squat at least maximal constant excitation (u = 1 keeps its rule) ...
    assert squat.jump.body_rise_peak_m >= squat.certificate.best_constant_excitation_value
    # ... the counter-movement at least the best of u = a_min until an onset, then 1 (every
    # onset on a 5 ms grid, those that keep the rule) ...
    family = cm.certificate.best_counter_movement_family_value
    assert family is not None and cm.jump.body_rise_peak_m >= family
    assert cm.jump.lowest_body_height_m < 0.0
    # ... and any path at least the counter-movement's (its rule is one of any-path's paths)
    assert free.jump.body_rise_peak_m >= cm.jump.body_rise_peak_m * (1.0 - SEARCH_MARGIN)


@needs_casadi
@pytest.mark.slow  # a search of 256 runs on MuJoCo's batch and 2 solves (~2 min)
def test_an_optimum_reaches_its_search_on_mujocos_batch():
    options = OptimalOptions(problem="counter-movement", search_engine="mujoco",
                             search_runs=256, starts=2)
    found = _found(options)
    _held_against_search(found)
    assert found.certificate.search_engine == "mujoco"


@needs_casadi
def test_a_take_off_speed_that_unloads_the_toe_says_so(caplog):
    """The goal takeoff_speed (Moco's problem) does not hold the toe's load: from a
    counter-movement its optimum pulls the toe's reaction below zero, and the run says so."""
    options = OptimalOptions(problem="counter-movement", goal="takeoff_speed", search_runs=64,
                             starts=1, mesh_intervals=80)
    with caplog.at_level("WARNING", logger="mtc_mujoco.optimal"):
        found = _found(options)
    assert found.jump.least_toe_reaction_N < 0.0
    assert f"falls to {found.jump.least_toe_reaction_N:.1f} N" in caplog.text
    assert "the goals rise and flight do" in caplog.text
