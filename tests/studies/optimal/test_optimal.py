"""The optimal jump's model (studies.optimal.model): its equations against the package's numpy
curves, MuJoCo's activation dynamics and the bond graph; the start from quiet standing; the
isolation from opensim."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import Parameters
from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.activation import FLOAT_MATH, activation_rate, activation_rate_of
from mtc_mujoco.core.geometry import free_start, plate_inertia_about_toe_kg_m2
from mtc_mujoco.core.isolation import run_apart
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel
from mtc_mujoco.studies.optimal.options import ACTIVATION_SWITCH_WIDTH, CONVERGED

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
    width = ACTIVATION_SWITCH_WIDTH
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


def test_quiet_standing_is_at_rest_with_the_body_weight_on_the_toe():
    """From quiet standing, holding the start force (u = a0) keeps the body still, the toe's
    reaction the weight: the model's equations at rest, and MuJoCo's run."""
    from mtc_mujoco.core.muscle_law import HillMuscle
    from mtc_mujoco.studies.optimal.problem import standing_force_N, standing_params

    params = standing_params(Parameters())
    # W l1 / (l2 - l1): 400 N x 0.15 / 0.05 (exact in binary to 1e-12)
    assert standing_force_N(params) == pytest.approx(1200.0, rel=1e-12)
    model = JumpModel(params)
    start = free_start(params)
    tendon = float(model.tendon_force_N(NUMPY, start.tendon_elongation_m))
    # the plate's balance and the toe's reaction at rest: exact but for rounding (1e-9)
    alpha = float(model.plate_acceleration(NUMPY, 0.0, 0.0, tendon))
    assert abs(alpha) < 1e-9
    assert_allclose(float(model.toe_reaction_N(NUMPY, 0.0, 0.0, alpha)), params.body_weight_N,
                    rtol=1e-12)
    from mtc_mujoco.engines.mujoco.batch import run_plans
    from mtc_mujoco.engines.registry import make_plan

    a0 = HillMuscle(params).holding_activation()
    held = params.replace(hill_activation="excitation", hill_excitation_initial=a0,
                          hill_excitation=a0)
    row = run_plans([make_plan("free", "mujoco", params=held, duration_s=0.2)],
                    want_series=True)[0]
    # MuJoCo holds still to its bead's and soft loop closure's settling: below 0.1 mm/s and
    # 0.01 mm (measured 1.7e-5 m/s, 2e-6 m)
    assert np.max(np.abs(row.timeseries["body_velocity_m_per_s"])) < 1e-4
    assert np.max(np.abs(row.timeseries["body_height_m"])) < 1e-5


@needs_casadi
@pytest.mark.skipif(importlib.util.find_spec("opensim") is None, reason="opensim missing")
@pytest.mark.slow  # a fresh interpreter, a spawned process and a small solve (~30 s)
def test_the_optimal_jump_solves_in_a_process_that_imported_opensim():
    # a fresh interpreter, so that opensim loads first whatever this one loaded
    script = (
        "import opensim, sys\n"
        "from mtc_mujoco import Parameters\n"
        "from mtc_mujoco.studies.optimal.found import optimal_jump, problem_params\n"
        "from mtc_mujoco.studies.optimal.options import OptimalOptions\n"
        "if __name__ == '__main__':\n"
        "    options = OptimalOptions(problem='squat', mesh_intervals=40, search_runs=64,\n"
        "                             starts=1)\n"
        "    found = optimal_jump(problem_params(Parameters(), options), options,\n"
        "                         replay=False, mesh_check=False)\n"
        "    print(found.jump.solver_stats.status, 'casadi' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, check=True)
    status, casadi_here = done.stdout.split()[-2:]
    assert status in CONVERGED
    assert casadi_here == "False"  # solved in the spawned process, not beside opensim
