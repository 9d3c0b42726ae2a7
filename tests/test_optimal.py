"""The optimal jump (studies.optimal, studies.optimal_model, outputs.optimal_outputs, the
``optimize`` command): the model's equations against the package's numpy curves and its bond
graph, the collocation's convergence, mesh check, replays and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import Parameters
from mtc_mujoco.core import degroote_curves, muscle_law
from mtc_mujoco.core.activation import FLOAT_MATH, activation_rate, activation_rate_of
from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.geometry import free_start, plate_inertia_about_toe_kg_m2
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies import optimal
from mtc_mujoco.studies.optimal_model import NUMPY, JumpModel, casadi_math

try:
    import casadi as ca
except ModuleNotFoundError:
    ca = None
    pytest.skip("casadi is not installed (the extra 'optimal')", allow_module_level=True)
except ImportError:
    # OpenSim's wheels bundle their own CasADi: once an earlier test imported opensim, the
    # casadi package cannot load in this process: these tests are skipped here and run when
    # this file runs in a process of its own (pytest tests/test_optimal.py)
    ca = None
needs_casadi = pytest.mark.skipif(ca is None, reason="run in their own process (opensim loaded)")
HILL = Parameters(muscle_model="hill")


@pytest.mark.skipif(ca is not None, reason="casadi loads here")
def test_casadi_beside_opensim_is_a_missing_dependency_in_one_line():
    from mtc_mujoco.core.errors import MissingDependency

    with pytest.raises(MissingDependency, match="opensim was imported first"):
        optimal.solve(HILL, mesh=30)


def _casadi_value(function, *args):
    """Evaluate ``function`` of casadi_math() on SX symbols, then numerically at ``args``."""
    symbols = [ca.SX.sym(f"x{i}") for i in range(len(args))]
    f = ca.Function("f", symbols, [function(casadi_math(), *symbols)])
    return np.array([float(f(*row)) for row in zip(*args, strict=True)])


@needs_casadi
def test_activation_rate_is_one_function_for_floats_numpy_and_casadi():
    rng = np.random.default_rng(1)
    u, a = rng.uniform(-0.2, 1.2, 200), rng.uniform(0.0, 1.0, 200)
    tau_a, tau_d = 0.01, 0.04
    floats = np.array([activation_rate(ui, ai, tau_a, tau_d) for ui, ai in zip(u, a, strict=True)])
    arrays = activation_rate_of(NUMPY, u, a, tau_a, tau_d)
    symbolic = _casadi_value(lambda xp, x, y: activation_rate_of(xp, x, y, tau_a, tau_d), u, a)
    # the same operations in the same order: equal to rounding (1e-13 relative)
    assert_allclose(arrays, floats, rtol=1e-13)
    assert_allclose(symbolic, floats, rtol=1e-13)
    assert activation_rate_of(FLOAT_MATH, 1.0, 0.5, tau_a, tau_d) == activation_rate(
        1.0, 0.5, tau_a, tau_d)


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
    assert_allclose(_casadi_value(model.fl, L), muscle.fl(lf), rtol=1e-12, atol=1e-14)
    assert_allclose(_casadi_value(model.fv, V), muscle.fv(vf), rtol=1e-12, atol=1e-14)
    x = np.linspace(-1e-3, 5e-3, 50)
    assert_allclose(model.tendon_force_N(NUMPY, x), tendon_law(params).force(x), rtol=1e-14)
    if curves == "degroote2016":
        assert float(degroote_curves.degroote_force_length(1.0)) == pytest.approx(1.0)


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
    for theta, omega, dl in ((0.0, 0.0, 0.0), (0.3, 2.0, -2e-3), (0.8, 5.0, -6e-3)):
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


def test_bad_problems_are_refused_before_any_work(tmp_path):
    from mtc_mujoco.outputs.optimal_outputs import optimize

    out = tmp_path / "opt"
    with pytest.raises(ArgumentError, match="mesh"):
        optimize(out, mesh=optimal.MIN_MESH - 1)
    with pytest.raises(ArgumentError, match="goal"):
        optimize(out, goal="highest")
    with pytest.raises(ArgumentError, match="target_jump_height_m"):
        optimize(out, goal="effort", target_jump_height_m=-0.01)
    with pytest.raises(ArgumentError, match="tendon_law"):
        optimize(out, params=Parameters(tendon_law="thelen"))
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
    from mtc_mujoco.outputs.optimal_outputs import optimize

    out = tmp_path / "opt"
    # an unreachable flight (1 m from a lever that gives millimetres), stopped after 5
    # iterations: IPOPT's own non-convergence, reported with how far it got
    with pytest.raises(RunFailure, match=r"IPOPT did not converge \(Maximum_Iterations_Exceeded"
                                         r"\) after 5 iterations, constraint violation"):
        optimize(out, goal="effort", mesh=30, target_jump_height_m=1.0, replay=False,
                 max_iterations=5)
    assert not out.exists() or not [p for p in out.iterdir() if not p.name.startswith(".")]


@needs_casadi
@pytest.mark.slow  # solves on 40 and 20 intervals and replays in both engines (~25 s)
def test_optimal_jump_converges_replays_and_beats_maximal_excitation(tmp_path):
    from mtc_mujoco.outputs.optimal_outputs import OPTIMAL_FILES, optimize

    out = tmp_path / "opt"
    s = optimize(out, mesh=40)
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == sorted(
        OPTIMAL_FILES)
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
    # the replays take off where and when the collocation says, within 1 % (the issue's
    # criterion), on the goal itself (the rise) and on the take-off time
    for replay in (bond, mj):
        assert replay["takeoff_reason"] == "plantarflexion_limit"
        assert abs(replay["takeoff_time_s_relative"]) < 1e-2
        assert abs(replay["body_rise_peak_m_relative"]) < 1e-2
    # the flight v^2 / (2 g) alone (a 6 % share of the rise, so 15 times as sensitive): the
    # bond graph, the collocation's own equations, within 1 %; MuJoCo's flight differs from
    # the bond graph's under any drive (0.85 % under maximal effort: its junction bead and
    # step), and its replay of this 40-interval table is held to 5 % (1.2 % on 100 intervals,
    # docs/tutorials/optimal.md)
    assert abs(bond["jump_height_m_relative"]) < 1e-2
    assert abs(mj["jump_height_m_relative"]) < 5e-2
