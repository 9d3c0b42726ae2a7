"""The optimal jump (studies.optimal.solve*, studies.optimal.files, the ``optimize`` command): the
model's equations against the package's numpy curves, MuJoCo's activation dynamics and the
bond graph, the collocation's convergence, mesh check, replays, the counter-movement, the
isolation from opensim, and bad input."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import Parameters
from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.activation import FLOAT_MATH, activation_rate, activation_rate_of
from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.geometry import free_start, plate_inertia_about_toe_kg_m2
from mtc_mujoco.core.isolation import run_apart
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal import solve as optimal
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel

needs_casadi = pytest.mark.skipif(importlib.util.find_spec("casadi") is None,
                                  reason="casadi is not installed (the extra 'optimal')")
HILL = Parameters(muscle_model="hill")


def casadi_values(function_name: str, params: Parameters, *args: np.ndarray) -> np.ndarray:
    """JumpModel's ``function_name`` built on CasADi SX symbols and evaluated at ``args`` (in
    a fresh process when opensim is loaded here: `core.isolation`)."""
    return run_apart("casadi", _casadi_values_here, function_name, params, args)


def _casadi_values_here(function_name, params, args):
    import casadi as ca

    from mtc_mujoco.studies.optimal.model import casadi_math

    symbols = [ca.SX.sym(f"x{i}") for i in range(len(args))]
    if function_name == "activation_rate_of":
        expr = activation_rate_of(casadi_math(), *symbols, 0.01, 0.04, 0.01)
    else:
        expr = getattr(JumpModel(params), function_name)(casadi_math(), *symbols)
    f = ca.Function("f", symbols, [expr])
    return np.array([float(f(*row)) for row in zip(*args, strict=True)])


@needs_casadi
def test_activation_rate_is_one_function_for_floats_numpy_and_casadi():
    rng = np.random.default_rng(1)
    u, a = rng.uniform(-0.2, 1.2, 200), rng.uniform(0.0, 1.0, 200)
    floats = np.array([activation_rate(ui, ai, 0.01, 0.04) for ui, ai in zip(u, a, strict=True)])
    # the same operations in the same order: equal to rounding (1e-13 relative)
    assert_allclose(activation_rate_of(NUMPY, u, a, 0.01, 0.04), floats, rtol=1e-13)
    assert activation_rate_of(FLOAT_MATH, 1.0, 0.5, 0.01, 0.04) == activation_rate(
        1.0, 0.5, 0.01, 0.04)
    smooth = np.array([activation_rate_of(FLOAT_MATH, ui, ai, 0.01, 0.04, 0.01)
                       for ui, ai in zip(u, a, strict=True)])
    assert_allclose(casadi_values("activation_rate_of", HILL, u, a), smooth, rtol=1e-13)


def test_smoothed_switch_is_mujocos_tausmooth():
    """The collocation's switch against MuJoCo's own mju_muscleDynamics with dynprm[2] = w."""
    import mujoco

    rng = np.random.default_rng(2)
    a = rng.uniform(0.0, 1.0, 300)
    u = np.clip(a + rng.uniform(-0.02, 0.02, 300), 0.0, 1.0)
    width = optimal.ACTIVATION_SWITCH_WIDTH
    mine = [activation_rate_of(FLOAT_MATH, ui, ai, 0.01, 0.04, width)
            for ui, ai in zip(u, a, strict=True)]
    theirs = [mujoco.mju_muscleDynamics(ui, ai, np.array([0.01, 0.04, width]))
              for ui, ai in zip(u, a, strict=True)]
    # one formula in C and in Python: equal to rounding (1e-12 relative, 1e-12 absolute)
    assert_allclose(mine, theirs, rtol=1e-12, atol=1e-12)
    # and it is a smoothing: outside |u - a| < w/2 the step's rate
    far = np.abs(u - a) > width / 2
    step = [activation_rate(ui, ai, 0.01, 0.04) for ui, ai in zip(u[far], a[far], strict=True)]
    assert_allclose(np.array(mine)[far], step, rtol=1e-13)


@needs_casadi
@pytest.mark.parametrize("curves", muscle_law.HILL_CURVES)
def test_model_curves_are_the_package_curves(curves):
    params = Parameters(muscle_model="hill", hill_curves=curves)
    model, muscle = JumpModel(params), muscle_law.HillMuscle(params)
    L = np.linspace(0.45, 1.7, 301)
    V = np.linspace(-1.2, 1.2, 301)
    lf, vf = L * muscle.l_opt_m, V * muscle.v_max_m_per_s
    # the same formulas in another arrangement: equal to rounding (1e-12 relative, 1e-14 abs)
    for mine, theirs in ((model.fl(NUMPY, L), muscle.fl(lf)), (model.fp(NUMPY, L), muscle.fp(lf)),
                         (model.fv(NUMPY, V), muscle.fv(vf))):
        assert_allclose(mine, theirs, rtol=1e-12, atol=1e-14)
    # and CasADi evaluates what numpy does (if_else for the piecewise set)
    assert_allclose(casadi_values("fl", params, L), muscle.fl(lf), rtol=1e-12, atol=1e-14)
    assert_allclose(casadi_values("fv", params, V), muscle.fv(vf), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("law", ["quadratic", "linear", "thelen"])
def test_model_tendon_is_the_package_tendon(law):
    params = Parameters(muscle_model="hill", tendon_law=law)
    x = np.linspace(-1e-3, 2e-2, 400)
    # the same law in another arrangement: equal to rounding (1e-12 relative, 1e-9 N)
    assert_allclose(JumpModel(params).tendon_force_N(NUMPY, x), tendon_law(params).force(x),
                    rtol=1e-12, atol=1e-9)


def test_model_mechanics_are_the_bond_graphs():
    """The plate's acceleration and the toe's reaction of the model against the free Hill
    graph's own (`hill_graphs.build_free`, the package's derivation) at several states."""
    from mtc_mujoco.core.drive import EQUATION_ONE
    from mtc_mujoco.engines.graphs import hill_graphs

    params, model = HILL, JumpModel(HILL)
    g, _ = hill_graphs.build_free(params, 0.3, EQUATION_ONE)
    system = g.compile(scales={"q_C_tendon": EQUATION_ONE.start_elongation_m(params)})
    inertia = plate_inertia_about_toe_kg_m2(params)
    l2 = params.toe_to_heel_m
    lf0 = model.muscle.start_fibre_length_m
    # a push (theta > 0) and a counter-movement's dip (theta < 0)
    states = ((0.0, 0.0, 0.0), (0.3, 2.0, -2e-3), (0.8, 5.0, -6e-3), (-0.15, -1.0, 4e-3))
    for theta, omega, dl in states:
        fibre = lf0 + dl
        x = float(model.tendon_elongation_m(NUMPY, theta, fibre))
        state = {"p_I_plate": inertia * omega, "q_C_tendon": x, "q_C_passive": fibre,
                 "foot_angle": theta}
        vector = np.array([state[name] for name in system.state_names])
        v = system.variables(0.05, vector)
        tendon = float(v["e_C_tendon"])
        alpha = float(model.plate_acceleration(NUMPY, theta, omega, tendon))
        # two derivations of one mechanism, both exact: equal to 1e-9 relative
        assert_allclose(alpha, float(v["e_I_plate"]) / inertia, rtol=1e-9, atol=1e-9)
        _, utz, _ = hill_graphs._line(params, theta)
        a_com = 0.5 * l2 * (math.cos(theta) * alpha - math.sin(theta) * omega**2)
        graph_reaction = params.foot_mass_kg * a_com + float(v["e_b_ankle_z"]) - tendon * utz
        assert_allclose(float(model.toe_reaction_N(NUMPY, theta, omega, alpha)), graph_reaction,
                        rtol=1e-9, atol=1e-6)
    assert model.tendon_elongation_m(NUMPY, 0.0, lf0) == pytest.approx(
        free_start(params).tendon_elongation_m, rel=1e-12)


@pytest.mark.parametrize(("options", "message"), [
    ({"mesh": optimal.MIN_MESH - 1}, "mesh"),
    ({"goal": "highest"}, "goal"),
    ({"goal": "effort", "target_jump_height_m": -0.01}, "target_jump_height_m"),
    ({"target_jump_height_m": 0.01}, "target_jump_height_m.*goal effort"),
    ({"solver": "moco"}, "solver moco solves"),
    ({"solver": "simplex"}, "solver"),
    ({"curves": "degroote2016", "clip": True}, "clip"),
    ({"max_iterations": 0}, "max_iterations"),
])
def test_bad_problems_are_refused_before_any_work(tmp_path, options, message):
    from mtc_mujoco.outputs.study_clips import optimize

    out = tmp_path / "opt"
    with pytest.raises(ArgumentError, match=message):
        optimize(out, **options)
    assert not out.exists()


def test_cli_refuses_a_coarse_mesh_in_one_line(tmp_path, capsys):
    from mtc_mujoco.cli import main

    code = main(["optimize", "--mesh", "5", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "--mesh" in err
    assert not (tmp_path / "o").exists()


@needs_casadi
@pytest.mark.slow  # the maximal-effort guess run (~8 s)
def test_a_solve_that_does_not_converge_is_a_run_failure_and_writes_nothing(tmp_path):
    from mtc_mujoco.outputs.study_clips import optimize

    out = tmp_path / "opt"
    # an unreachable flight (1 m from a lever that gives millimetres), stopped after 5
    # iterations: IPOPT's own non-convergence, reported with how far it got
    with pytest.raises(RunFailure, match=r"IPOPT did not converge \(Maximum_Iterations_Exceeded"
                                         r"\) after 5 iterations from the start"):
        optimize(out, goal="effort", mesh=30, target_jump_height_m=1.0, replay=False,
                 max_iterations=5, clip=False)
    assert not out.exists() or not [p for p in out.iterdir() if not p.name.startswith(".")]


@needs_casadi
@pytest.mark.slow  # solves on 60 and 30 intervals, replays in both engines, a clip (~60 s)
def test_optimal_jump_converges_replays_and_beats_maximal_excitation(tmp_path):
    from mtc_mujoco.outputs.rendering import GLUnavailable, check_gl
    from mtc_mujoco.outputs.study_clips import optimize
    from mtc_mujoco.studies.optimal.files import optimal_files

    try:
        check_gl()
        clip = True
    except GLUnavailable:
        clip = False
    out = tmp_path / "opt"
    s = optimize(out, mesh=60, clip=clip)
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == sorted(
        optimal_files(clip))
    written = json.loads((out / "optimal.json").read_text())
    assert written["solver"]["status"] in optimal.CONVERGED
    assert written["solver"]["constraint_violation"] < 1e-6  # IPOPT's tolerance is 1e-8
    # halving the mesh moves the goal by less than 0.5 % (the criterion)
    assert s["mesh_check"]["relative_change"] < 5e-3
    # the sanity bound: at least as high as u = 1 throughout, within the forward run's own
    # sampling of take-off (its last sample lies up to one 0.1 ms step past the event, at
    # ~0.4 m/s: 4e-5 m of rise, 3e-4 relative)
    bound = s["maximal_excitation"]["body_rise_peak_m"]
    assert s["body_rise_peak_m"] >= bound * (1.0 - 3e-4)
    bond, mj = s["replay"]["bondgraph"], s["replay"]["mujoco"]
    # the replays take off when the collocation says and rise as high, within 1 % (the
    # issue's criterion on the take-off and the goal)
    for replay in (bond, mj):
        assert replay["takeoff_reason"] == "plantarflexion_limit"
        assert abs(replay["takeoff_time_s_relative"]) < 1e-2
        assert abs(replay["body_rise_peak_m_relative"]) < 1e-2
    # the flight v^2 / (2 g) alone, 15 times as sensitive as the rise: the bond graph (the
    # collocation's own equations) within 1 %; MuJoCo's flight differs from the bond graph's
    # under any drive (its junction bead has mass, its integrator a step), so its replay is
    # held to 1 % after that gap, measured under maximal effort in both engines
    assert abs(bond["jump_height_m_relative"]) < 1e-2
    gap = _mujoco_maximal_flight_gap()
    assert abs((1.0 + mj["jump_height_m_relative"]) / (1.0 + gap) - 1.0) < 1e-2


def _mujoco_maximal_flight_gap() -> float:
    """MuJoCo's flight against the bond graph's, both under maximal effort (relative)."""
    from dataclasses import replace

    from mtc_mujoco.engines.simulate import simulate

    params = replace(HILL, hill_activation="maximal")
    mj = simulate("free", "mujoco", params=params).summary["jump_height_m"]
    bg = optimal.maximal_effort_run(HILL)[1]["jump_height_m"]
    return mj / bg - 1.0


@needs_casadi
@pytest.mark.slow  # two forward runs and two solves (~40 s)
def test_the_optimiser_chooses_a_counter_movement_that_beats_the_hand_made_one():
    from mtc_mujoco.studies.optimal.study import counter_movement_runs

    onset = 0.12
    standing = optimal.solve(HILL, optimal.OptimalProblem(mesh=50))
    cm = optimal.solve(HILL, optimal.OptimalProblem(
        mesh=50, allow_counter_movement=True, counter_movement_onsets_s=(onset,)))
    hand = counter_movement_runs(HILL, (onset,))[0]
    # the optimiser's counter-movement dips below the start and rises above the standing
    # optimum and above its own start guess (the hand-made counter-movement), within that
    # run's take-off sampling (3e-4, as for the maximal-effort bound)
    assert cm.summary["lowest_foot_angle_rad"] < -0.01
    assert cm.summary["body_rise_peak_m"] > standing.summary["body_rise_peak_m"]
    assert cm.summary["body_rise_peak_m"] >= hand["body_rise_peak_m"] * (1.0 - 3e-4)
    # standing keeps to its start angle (IPOPT's bound, to its tolerance)
    assert standing.summary["lowest_foot_angle_rad"] > -1e-6


@needs_casadi
@pytest.mark.skipif(importlib.util.find_spec("opensim") is None, reason="opensim missing")
@pytest.mark.slow  # a fresh interpreter, a spawned process and a 30-interval solve (~30 s)
def test_the_optimal_jump_solves_in_a_process_that_imported_opensim():
    # a fresh interpreter, so that opensim loads first whatever this one loaded
    script = (
        "import opensim, sys\n"
        "from mtc_mujoco import Parameters\n"
        "from mtc_mujoco.studies.optimal import solve as optimal\n"
        "if __name__ == '__main__':\n"
        "    jump = optimal.solve(Parameters(muscle_model='hill'),\n"
        "                         optimal.OptimalProblem(mesh=30))\n"
        "    print(jump.solver['status'], 'casadi' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, check=True)
    status, casadi_here = done.stdout.split()[-2:]
    assert status in optimal.CONVERGED
    assert casadi_here == "False"  # solved in the spawned process, not beside opensim
