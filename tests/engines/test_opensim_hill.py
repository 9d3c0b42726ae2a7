"""De Groote's curves against OpenSim's own, the `hill_curves` choice, and the Hill muscle in the
OpenSim engine (a DeGrooteFregly2016Muscle) against the Hill bond graph with the same curves.

OpenSim runs of the Hill muscle use a 1e-3 s output grid: the integrator picks its own steps
(the 0.05 kg junction bead between the tendon and the muscle's force-velocity damping sets them
near 10 us), the grid only sets where the state is measured.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.errors import ArgumentError, UnsupportedRun
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.registry import make_plan
from mtc_mujoco.engines.simulate import simulate

pytest.importorskip("opensim")
from mtc_mujoco.engines.opensim.quiet import osim  # noqa: E402 (its log out of the test's cwd)

GRID_S = 1e-3
# The curves are the same formulas with the same constants, evaluated in another order: they
# agree to a few units in the last place (measured 5e-15 at most); 1e-12 leaves room for that
# and for nothing else.
CURVE_ATOL = 1e-12


def _muscle(passive_strain: float = 0.6, tendon_strain: float = 0.049):
    """A DeGrooteFregly2016Muscle with these strains, its properties finalised (kT set)."""
    muscle = osim.DeGrooteFregly2016Muscle()
    muscle.set_passive_fiber_strain_at_one_norm_force(passive_strain)
    muscle.set_tendon_strain_at_one_norm_force(tendon_strain)
    muscle.finalizeFromProperties()
    return muscle


@pytest.mark.parametrize("passive_strain", [0.6, 0.7])
def test_degroote_length_curves_are_opensims(passive_strain):
    muscle = _muscle(passive_strain=passive_strain)
    L = np.linspace(0.2, 1.8, 81)
    for x in L:
        assert muscle_law.degroote_force_length(x) == pytest.approx(
            muscle.calcActiveForceLengthMultiplier(float(x)), abs=CURVE_ATOL
        )
        assert muscle_law.degroote_passive_force(x, passive_strain) == pytest.approx(
            muscle.calcPassiveForceMultiplier(float(x)), abs=CURVE_ATOL
        )
        # OpenSim integrates from L = 0.2; the package's energy counts from L = 1.
        integral = muscle.calcPassiveForceMultiplierIntegral(float(x))
        integral -= muscle.calcPassiveForceMultiplierIntegral(1.0)
        assert muscle_law.degroote_passive_energy(x, passive_strain) == pytest.approx(
            integral, abs=CURVE_ATOL
        )
    # The key points OpenSim's constants were chosen for: FL(1) = 1; FP(1 + e0) = 1.
    assert muscle_law.degroote_force_length(1.0) == pytest.approx(1.0, abs=CURVE_ATOL)
    assert muscle_law.degroote_passive_force(1.0 + passive_strain, passive_strain) == (
        pytest.approx(1.0, abs=CURVE_ATOL)
    )


def test_degroote_velocity_and_tendon_curves_are_opensims():
    fv = osim.DeGrooteFregly2016Muscle.calcForceVelocityMultiplier
    inverse = osim.DeGrooteFregly2016Muscle.calcForceVelocityInverseCurve
    for v in np.linspace(-1.0, 1.0, 81):
        assert muscle_law.degroote_force_velocity(v) == pytest.approx(fv(float(v)), abs=CURVE_ATOL)
    for f in np.linspace(0.0, 1.79, 80):
        assert muscle_law.degroote_inverse_force_velocity(f) == pytest.approx(
            inverse(float(f)), abs=CURVE_ATOL
        )
    assert muscle_law.degroote_force_velocity(-1.0) == pytest.approx(0.0, abs=CURVE_ATOL)
    assert muscle_law.degroote_force_velocity(0.0) == pytest.approx(1.0, abs=CURVE_ATOL)
    for strain in (0.033, 0.049, 0.1):
        muscle = _muscle(tendon_strain=strain)
        for x in np.linspace(1.0, 1.0 + 1.5 * strain, 31):
            assert muscle_law.degroote_tendon_force(x, strain) == pytest.approx(
                muscle.calcTendonForceMultiplier(float(x)), abs=CURVE_ATOL
            )
        for f in np.linspace(0.0, 1.5, 31):
            assert muscle_law.degroote_tendon_length(f, strain) == pytest.approx(
                muscle.calcTendonForceLengthInverseCurve(float(f)), abs=CURVE_ATOL
            )


def test_hill_curves_is_a_checked_choice_read_by_the_engines_that_have_it():
    with pytest.raises(ArgumentError, match="hill_curves must be one of mujoco, degroote2016"):
        Parameters(hill_curves="millard")
    # MuJoCo's muscle has its own curves: De Groote's asked of it is refused in one line.
    with pytest.raises(UnsupportedRun, match="has no hill_curves 'degroote2016'") as refused:
        make_plan("paper", "mujoco", muscle_model="hill", hill_curves="degroote2016")
    assert "\n" not in str(refused.value)
    with pytest.raises(UnsupportedRun, match="has no hill_curves 'mujoco'"):
        make_plan("paper", "opensim", muscle_model="hill", hill_curves="mujoco")
    # Not set by the call: each engine runs its own curves.
    assert make_plan("free", "opensim", muscle_model="hill").params.hill_curves == "degroote2016"
    assert make_plan("free", "mujoco", muscle_model="hill").params.hill_curves == "mujoco"
    bond = make_plan("paper", "bondgraph", muscle_model="hill", hill_curves="degroote2016")
    assert bond.params.hill_curves == "degroote2016"
    # De Groote's shapes are fixed: MuJoCo's shape fields are not read with them.
    with pytest.raises(ArgumentError, match="hill_fvmax is set but not read .* hill_curves mujoco"):
        make_plan("paper", "bondgraph", muscle_model="hill", hill_curves="degroote2016",
                  hill_fvmax=1.8)


def test_a_window_past_the_passive_force_is_refused_before_the_run():
    # De Groote's passive curve pulls at l_opt (1.8 % of F_max at strain 0.7), more than Eq. 1's
    # trough of 0 N at 3 pi / (2 omega): no activation gives that, so the plan is refused.
    params = Parameters(muscle_model="hill", hill_curves="degroote2016")
    assert muscle_law.HillMuscle(params).fp(params.hill_optimal_fibre_length_m) > 0.0
    with pytest.raises(ArgumentError, match=r"\(activation -0\.0181 < 0\); use a shorter"):
        make_plan("paper", "bondgraph", duration_s=0.9, params=params)
    # F(t) = 1300 (1 + sin 5.5 t) falls to the passive 188 N (cos(alpha) 1.8 % F_max) at 0.76 s
    make_plan("paper", "bondgraph", duration_s=0.7, params=params)


def test_degroote_properties_map_the_rigid_pennation_exactly():
    """OpenSim's zero-pennation muscle pulls as the package's rigidly pennate one at any line
    length and rate: set the bead's coordinates and speeds, read OpenSim's force along the line,
    and compute the package's cos(alpha) F_max (a FL(l_f) FV(v_f) + FP(l_f)) with
    l_f = l_start + cos(alpha) (L - L(0)), v_f = cos(alpha) dL/dt."""
    from mtc_mujoco.engines.opensim.model import build_model
    from mtc_mujoco.engines.opensim.muscle import MUSCLE_NAME, muscle_line_at_start_m

    params = Parameters(muscle_model="hill", hill_curves="degroote2016")
    model = build_model(params, "paper")
    state = model.initSystem()
    muscle = osim.DeGrooteFregly2016Muscle.safeDownCast(model.getForceSet().get(MUSCLE_NAME))
    hill = muscle_law.HillMuscle(params)
    c, line0 = hill.cos_alpha, muscle_line_at_start_m(params, "paper")
    ty = model.getCoordinateSet().get("junction_ty")
    y0 = ty.getValue(state)
    activation = float(hill.derived_activation(0.0))
    for shift_m, rate_m_per_s in ((0.0, 0.0), (-0.004, 0.05), (0.003, -0.2), (-0.008, -0.35)):
        ty.setValue(state, y0 + shift_m)  # the bead moves down the line to the knee above it
        ty.setSpeedValue(state, rate_m_per_s)
        model.realizeDynamics(state)
        fibre = hill.start_fibre_length_m + c * (-shift_m)
        expected = hill.line_force_N(activation, fibre, c * (-rate_m_per_s))
        # 1e-9 relative: the same arithmetic in another order (lengths from positions in ground)
        assert_allclose(muscle.getTendonForce(state), expected, rtol=1e-9)
        assert_allclose(muscle.getLength(state) - line0, -shift_m, atol=1e-12)


def test_degroote_tendon_cannot_be_the_quadratic_tendon():
    """The construction the OpenSim muscle does not use: De Groote's one-parameter tendon curve,
    fitted to the paper's quadratic law, misses its force by far more than the 1 % the engines
    are held to; the error is recomputed here from OpenSim's own tendon curve."""
    from mtc_mujoco.engines.opensim.muscle import degroote_properties, degroote_tendon_fit

    params = Parameters(muscle_model="hill", hill_curves="degroote2016")
    fit = degroote_tendon_fit(params)
    muscle = _muscle(tendon_strain=fit.strain_at_one_norm_force)
    norm = degroote_properties(params, "paper").max_isometric_force_N
    x = np.linspace(0.0, 0.0258, 259)  # to the paper's 25.8 mm at 2600 N
    curve = np.array([muscle.calcTendonForceMultiplier(1.0 + v / 0.25) for v in x]) * norm
    error_N = np.max(np.abs(curve - params.tendon_quadratic_stiffness_N_per_m2 * x**2))
    # The recomputed error on a coarser grid is at most the fit's (same curve, fewer points),
    # and both are well over 1 % of 2600 N.
    assert error_N <= fit.max_error_N * (1 + 1e-9)
    assert error_N > 0.9 * fit.max_error_N
    assert fit.max_error_of_peak > 0.05


@pytest.mark.slow  # about 12 s of OpenSim and 2 s of bond graph
def test_free_hill_jump_matches_the_bond_graph_with_de_grootes_curves():
    ours = simulate("free", "opensim", timestep_s=GRID_S, muscle_model="hill")
    graph = simulate("free", "bondgraph", timestep_s=GRID_S, muscle_model="hill",
                     hill_curves="degroote2016")
    s, g = ours.summary, graph.summary
    assert s["parameters"]["hill_curves"] == "degroote2016"
    # The tolerances: peak tendon force within 1 %, take-off within 2 ms where there is
    # one (the Hill muscle at Eq. 1's activation does not launch the body in pi/omega).
    assert_allclose(s["tendon_force_peak_N"], g["tendon_force_peak_N"], rtol=1e-2)
    assert s["takeoff_reason"] == g["takeoff_reason"]
    if g.get("takeoff_time_s") is not None:
        assert abs(s["takeoff_event_time_s"] - g["takeoff_event_time_s"]) < 2e-3
    # Energy: what the contractile element did is in the bodies, the tendon and the passive
    # element, to 1e-3 of its work (the engine's bound; measured 1e-5).
    assert s["energy_closure_relative"] < 1e-3
    # The muscle's state through OpenSim: the fibre within 1 % of the graph's over the run.
    n = min(len(ours.timeseries["time_s"]), len(graph.timeseries["time_s"]))
    fibre, fibre_g = ours.timeseries["fibre_length_m"][:n], graph.timeseries["fibre_length_m"][:n]
    assert np.max(np.abs(fibre - fibre_g)) < 1e-2 * np.max(fibre_g)


@pytest.mark.slow  # about 15 s of OpenSim and 3 s of bond graph
def test_maximal_effort_jump_takes_off_as_in_the_bond_graph_with_de_grootes_curves():
    # u = 1 from the start through the package's activation dynamics, prescribed as a spline.
    ours = simulate("free", "opensim", muscle_model="hill", hill_activation="maximal")
    graph = simulate("free", "bondgraph", muscle_model="hill", hill_activation="maximal",
                     hill_curves="degroote2016", timestep_s=ours.plan.timestep_s)
    s, g = ours.summary, graph.summary
    assert s["takeoff_time_s"] is not None and g["takeoff_time_s"] is not None
    # The Hill issue's agreement for maximal effort: take-off within 2 ms, peak force within
    # 1 %, jump height within 2 % or 0.1 mm, whichever is larger (measured: 0 ms, 3.8e-4, 0.2 %).
    assert abs(s["takeoff_time_s"] - g["takeoff_time_s"]) < 2e-3
    assert_allclose(s["tendon_force_peak_N"], g["tendon_force_peak_N"], rtol=1e-2)
    tolerance_m = max(0.02 * g["jump_height_m"], 1e-4)
    assert abs(s["jump_height_m"] - g["jump_height_m"]) < tolerance_m


@pytest.mark.slow  # about 15 s: OpenSim's Hill run and two bond graphs
def test_compare_holds_opensims_hill_muscle_against_the_graph():
    from mtc_mujoco.studies.compare import opensim_hill as compare_opensim_hill

    base = make_plan("paper", "mujoco", muscle_model="hill", hill_activation="dynamics")
    rows, results = compare_opensim_hill.opensim_hill_rows(base)
    assert results["opensim"].summary["parameters"]["hill_activation"] == "dynamics"
    failed = [r for r in rows if not r.passed]
    assert not failed, failed
    held = {r.column for r in rows}
    assert {"tendon_force_peak_N", "activation", "fibre_velocity_m_per_s"} <= held
    # The activation dynamics' solution prescribed as a spline through 0.5 ms samples (1e-7 of
    # the peak between them), sampled here at its knots.
    activation = next(r for r in rows if r.column == "activation")
    assert activation.relative < 1e-6


def test_activation_dynamics_follow_each_runs_own_time_constants():
    """OpenSim 4.6's De Groote muscle would keep the first run's time constants for the whole
    process; the model prescribes the package's solution instead, so each run has its own."""
    last = {}
    for tau_s in (0.01, 0.05):  # the second would have the first's activation
        kw = dict(muscle_model="hill", hill_activation="dynamics", duration_s=0.1,
                  timestep_s=1e-2, hill_activation_time_constant_s=tau_s)
        ours = simulate("paper", "opensim", **kw).timeseries["activation"]
        graph = simulate("paper", "bondgraph", hill_curves="degroote2016", **kw)
        # At the spline's knots the prescribed activation is the solution itself (rounding).
        assert_allclose(ours, graph.timeseries["activation"], rtol=1e-12)
        last[tau_s] = ours[-1]
    assert last[0.05] < 0.95 * last[0.01]  # the slower activation lags: the runs differ


def test_opensim_refuses_what_its_model_cannot_represent_in_one_line(tmp_path):
    for overrides, words in (
        ({"tendon_law": "thelen"}, "has no tendon_law 'thelen'"),
        ({"muscle_model": "hill", "tendon_law": "thelen"}, "has no tendon_law 'thelen'"),
        ({"muscle_model": "hill", "hill_curves": "mujoco"}, "has no hill_curves 'mujoco'"),
    ):
        with pytest.raises(UnsupportedRun, match=words) as refused:
            simulate("free", "opensim", **overrides)
        assert "\n" not in str(refused.value)


def test_activation_offset_and_amplitude_are_eq1s():
    from mtc_mujoco.engines.opensim.muscle import degroote_properties

    params = Parameters(muscle_model="hill", hill_curves="degroote2016")
    props = degroote_properties(params, "paper")
    hill = muscle_law.HillMuscle(params)
    t = np.linspace(0.0, params.half_period_s, 7)
    sine = props.activation_offset + props.activation_amplitude * np.sin(
        params.force_frequency_rad_per_s * t
    )
    # Eq. 1's a(t) is affine in sin(omega t): the Sine is it to rounding.
    assert_allclose(sine, hill.derived_activation(t), rtol=1e-13)
    assert props.max_isometric_force_N == pytest.approx(
        params.hill_max_isometric_force_N * math.cos(params.hill_pennation_rad), rel=1e-15
    )
