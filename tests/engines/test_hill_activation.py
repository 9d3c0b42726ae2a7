"""The Hill muscle's activation modes (derived, dynamics, excitation, maximal): the excitation
u(t), the start activation that holds F(0), the dynamics against their closed form, the
minimum activation and the checks; the singular conductance form of the bond graph refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.activation import OPENSIM_MINIMUM_ACTIVATION
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.registry import make_plan

MAXIMAL = Parameters(muscle_model="hill", hill_activation="maximal")


def test_every_mode_starts_at_the_activation_that_holds_the_start_force():
    # a0 F_max FL(l_start) + F_max FP(l_start), along the line, is F(0) (1300 N), for any start
    # fibre length inside the active range (exact arithmetic but one division: 1e-12)
    for start in (0.9, 1.0, 1.05):
        params = MAXIMAL.replace(hill_start_fibre_length_per_optimal=start)
        muscle = muscle_law.HillMuscle(params)
        a0 = muscle.holding_activation()
        line = muscle.line_force_N(a0, muscle.start_fibre_length_m, 0.0)
        assert_allclose(line, params.force_offset_N, rtol=1e-12)
        assert_allclose(muscle.activation_function(0.1)(0.0), a0, rtol=1e-12)


def test_maximal_activation_follows_the_closed_form_of_the_dynamics():
    # u = 1: da/dt = (1 - a) / (tau_a (0.5 + 1.5 a)), separable: t(a) = tau_a (2 ln((1 - a0) /
    # (1 - a)) - 1.5 (a - a0)); the solver's a(t) put back into it gives t to its rtol 1e-10
    # (1e-7 here: the inversion amplifies by 1 / (da/dt) near a = 1, below 0.999)
    muscle = muscle_law.HillMuscle(MAXIMAL)
    a0, tau = muscle.holding_activation(), MAXIMAL.hill_activation_time_constant_s
    t = np.linspace(0.0, 0.1, 201)
    a = muscle.activation_function(0.1)(t)
    keep = a < 0.999
    back = tau * (2.0 * np.log((1.0 - a0) / (1.0 - a[keep])) - 1.5 * (a[keep] - a0))
    assert_allclose(back, t[keep], rtol=1e-7, atol=1e-12)
    assert np.all(np.diff(a) > 0) and a[-1] < 1.0


def test_step_excitation_and_its_floor():
    params = Parameters(muscle_model="hill", hill_activation="excitation",
                        hill_excitation=0.6, hill_excitation_initial=0.0,
                        hill_excitation_onset_s=0.05)
    muscle = muscle_law.HillMuscle(params)
    u = muscle.excitation()
    # below the onset the floor a_min (OpenSim's 0.01), from it on the level: exact
    assert u(0.0) == OPENSIM_MINIMUM_ACTIVATION and u(0.049) == OPENSIM_MINIMUM_ACTIVATION
    assert u(0.05) == 0.6 and u(0.2) == 0.6
    a = muscle.activation_function(0.2)
    t = np.linspace(0.0, 0.2, 401)
    values = a(t)
    # deactivation towards a_min before the onset, never below it; activation towards 0.6 after
    assert np.all(values >= OPENSIM_MINIMUM_ACTIVATION) and np.all(values <= 0.6)
    before, after = values[t < 0.05], values[t >= 0.05]
    assert np.all(np.diff(before) < 0) and np.all(np.diff(after) > 0)
    # at the onset the activation is continuous (the solver is restarted there, not its state)
    assert_allclose(a(0.05 - 1e-9), a(0.05 + 1e-9), atol=1e-6)


def test_peak_line_force_bounds_the_step():
    # maximal: cos(alpha) F_max fvmax (a = 1); derived: Eq. 1's peak 2600 N at zero fibre
    # speed is cos(alpha) a_peak F_max FL(1), so its eccentric plateau is 1.4 x 2600 N
    maximal = muscle_law.HillMuscle(MAXIMAL)
    assert_allclose(maximal.peak_line_force_N(),
                    math.cos(MAXIMAL.hill_pennation_rad) * MAXIMAL.hill_max_isometric_force_N
                    * MAXIMAL.hill_fvmax, rtol=1e-12)
    derived = muscle_law.HillMuscle(Parameters(muscle_model="hill"))
    assert_allclose(derived.peak_line_force_N(), 2600.0 * 1.4, rtol=1e-12)


def test_damping_is_the_slope_of_the_line_force():
    # c = d(line force)/d(line rate): against a central difference of line_force_N in the
    # fibre speed (v_f = cos(alpha) v_line); the curves are quadratic, so 1e-8 relative
    muscle = muscle_law.HillMuscle(MAXIMAL)
    c = math.cos(MAXIMAL.hill_pennation_rad)
    for v_f in (-0.3, -0.1, 0.0 + 1e-4, 0.05, 0.3):
        h = 1e-7
        slope = (muscle.line_force_N(0.7, 0.045, v_f + c * h)
                 - muscle.line_force_N(0.7, 0.045, v_f - c * h)) / (2 * h)
        assert_allclose(muscle.damping_N_s_per_m(0.7, 0.045, v_f), slope, rtol=1e-6)
    # flat FV (beyond v_max shortening, past the eccentric plateau): no damping at all
    assert muscle.damping_N_s_per_m(1.0, 0.048, -1.01 * muscle.v_max_m_per_s) == 0.0
    assert muscle.damping_N_s_per_m(1.0, 0.048, 0.5 * muscle.v_max_m_per_s) == 0.0


@pytest.mark.parametrize(("fields", "match"), [
    ({"hill_excitation": 1.5}, "hill_excitation must lie in"),
    ({"hill_minimum_activation": 0.0}, "hill_minimum_activation must be > 0"),
    ({"hill_excitation_onset_s": -0.1}, "hill_excitation_onset_s must be >= 0"),
    ({"force_offset_N": 11000.0, "force_amplitude_N": 0.0}, "needs activation"),
    ({"force_offset_N": 50.0, "force_amplitude_N": 0.0}, "below hill_minimum_activation"),
])
def test_bad_activation_fields_are_refused(fields, match):
    with pytest.raises(ArgumentError, match=match):
        MAXIMAL.replace(**fields)


def test_fields_a_mode_does_not_read_are_refused():
    # the step excitation's fields only with "excitation"; Eq. 1's amplitude not with the
    # excitation modes (they take the start force alone); the time constants not with derived
    for mode, name, value in (
        ("maximal", "hill_excitation", 0.5),
        ("maximal", "force_amplitude_N", 1000.0),
        ("derived", "hill_minimum_activation", 0.02),
    ):
        with pytest.raises(ArgumentError, match=f"{name} is set but not read"):
            make_plan("free", "mujoco", muscle_model="hill", hill_activation=mode,
                      **{name: value})
    make_plan("free", "bondgraph", muscle_model="hill", hill_activation="excitation",
              hill_excitation=0.5, hill_excitation_onset_s=0.02)


def test_the_modes_are_offered_where_the_hill_muscle_is():
    from mtc_mujoco.core.run_options import HILL_ACTIVATIONS
    from mtc_mujoco.engines.registry import REGISTRY

    assert HILL_ACTIVATIONS == ("derived", "dynamics", "excitation", "maximal")
    for engine in ("mujoco", "bondgraph"):
        assert REGISTRY[engine].capabilities.hill_activations == HILL_ACTIVATIONS


def test_cli_hill_activation_option(capsys):
    from mtc_mujoco.cli import main

    assert main(["simulate", "--engine", "mujoco", "--scenario", "free", "--muscle", "hill",
                 "--hill-activation", "maximal", "--duration", "0.02"]) == 0
    assert "Hill muscle" in capsys.readouterr().out
    assert main(["simulate", "--engine", "mujoco", "--muscle", "hill", "--hill-activation",
                 "maximal", "--set", "hill_activation=dynamics"]) == 2
    assert "--hill-activation maximal and hill_activation=dynamics disagree" in (
        capsys.readouterr().err)
    assert main(["simulate", "--engine", "mujoco", "--hill-activation", "maximal"]) == 2
    assert "--muscle hill" in capsys.readouterr().err


def test_mujoco_keyframe_starts_the_excitation_modes():
    # the keyframe holds u(0) as ctrl and a0 as the activation state; the model applies the
    # activation the step ends with (actearly)
    from mtc_mujoco.engines.mujoco.model import build_model

    model = build_model("free", MAXIMAL)
    key = model.key("start")
    a0 = muscle_law.HillMuscle(MAXIMAL).holding_activation()
    assert key.ctrl[0] == 1.0 and key.act[0] == a0
    assert model.actuator_actearly[0] and model.na == 1


def test_the_conductance_form_refuses_where_it_has_no_value():
    from mtc_mujoco.core.errors import SimulationDiverged
    from mtc_mujoco.engines.graphs.hill_graphs import ContractileLaw, no_solution

    muscle = muscle_law.HillMuscle(MAXIMAL)
    law = ContractileLaw(muscle, lambda t: OPENSIM_MINIMUM_ACTIVATION)
    l_opt = muscle.l_opt_m
    isometric = OPENSIM_MINIMUM_ACTIVATION * muscle.F_max_N
    assert law.flow(isometric, 0.0, {"q_C_passive": l_opt}) == 0.0  # held: still
    with pytest.raises(FloatingPointError, match="at t = 0.1230 s.*no isometric force"):
        law.flow(100.0, 0.123, {"q_C_passive": 0.4 * l_opt})
    try:
        law.flow(100.0, 0.123, {"q_C_passive": 0.4 * l_opt})
    except FloatingPointError as error:
        failure = no_solution(error)
    assert isinstance(failure, SimulationDiverged) and "massless junction" in str(failure)


def test_past_the_eccentric_plateau_the_fibres_give_way():
    # MuJoCo's FV is flat from V = fvmax - 1 on: at and past fvmax times the isometric force
    # the fibres lengthen by the slip continuation FV = fvmax + SLIP_SLOPE (V - (fvmax - 1)),
    # continuous at the plateau and inverse to the law's effort (1e-12: round-off)
    from mtc_mujoco.engines.graphs.hill_graphs import SLIP_SLOPE, ContractileLaw

    muscle = muscle_law.HillMuscle(MAXIMAL)
    law = ContractileLaw(muscle, lambda t: 0.3)
    states = {"q_C_passive": muscle.l_opt_m}
    isometric, y = 0.3 * muscle.F_max_N, muscle.fvmax - 1.0
    below = law.flow((muscle.fvmax - 1e-9) * isometric, 0.0, states) / muscle.v_max_m_per_s
    at = law.flow(muscle.fvmax * isometric, 0.0, states) / muscle.v_max_m_per_s
    past = law.flow((muscle.fvmax + 0.01) * isometric, 0.0, states) / muscle.v_max_m_per_s
    assert_allclose([below, at], y, rtol=1e-4)  # sqrt near the plateau: 1e-9 of force -> 1e-4
    assert_allclose(past, y + 0.01 / SLIP_SLOPE, rtol=1e-12)
    for ratio in (1.2, muscle.fvmax, muscle.fvmax + 0.01):
        v = law.flow(ratio * isometric, 0.0, states)
        assert_allclose(law.effort(v, 0.0, states), ratio * isometric, rtol=1e-12)


def test_mujocos_activation_state_is_read_back_from_its_force():
    # The activation column steps MuJoCo's own recursion; MuJoCo's force sensor holds the same
    # state: with actearly, sample k's contractile force is act_(k+1) F_max FL FV (1e-9: the
    # force is a product of the curves, each evaluated by MuJoCo and by muscle_law to 1e-12)
    from mtc_mujoco.engines.simulate import simulate

    ts = simulate("free", "mujoco", duration_s=0.05, params=MAXIMAL).timeseries
    muscle = muscle_law.HillMuscle(MAXIMAL)
    isometric = muscle.F_max_N * muscle.fl(ts["fibre_length_m"]) * muscle.fv(
        ts["fibre_velocity_m_per_s"])
    assert np.all(isometric > 0.0)
    assert_allclose(ts["contractile_force_N"][:-1] / isometric[:-1], ts["activation"][1:],
                    rtol=1e-9)
    assert ts["activation"][0] == muscle.holding_activation()
