"""The Hill muscle at millisecond steps: the root cause of the world-hung bead's first-order
step error reproduced (the muscle's damping dropped between kinematic branches), the bead hung
from the tibia, and MuJoCo against the Hill bond graph at the step rule's defaults, from rest,
with the counter-movement, with activation dynamics and with maximal effort."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.errors import SimulationDiverged
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.mujoco import steps
from mtc_mujoco.engines.registry import make_plan
from mtc_mujoco.studies.steps import hill_steps


def test_the_world_hung_bead_loses_the_cross_terms_and_the_tibia_keeps_them():
    # At t = 0 the muscle's damping is c = cos(alpha)^2 a0 F_max FL FV'(0) / v_max (5141 N s/m;
    # MuJoCo's mjd_muscleGain_vel evaluates the same expression: 1e-9). Bead from the world:
    # qDeriv puts -c on both sliders (two dampers to ground) and no cross term, and the tibia's
    # first-step acceleration is M / (M + h c) of the solver's (0.9078 at 0.8 ms). Bead from
    # the tibia: -c on the bead's slider relative to the tibia only, the bead follows the
    # tibia, M / (M + m_b h c / (m_b + h c)) (0.9988). The ratios are one linear solve of the
    # same forces: 1e-9.
    world, tibia = hill_steps.root_cause(8e-4)
    c = world.damping_N_s_per_m
    assert 5100 < c < 5200
    assert_allclose([world.qderiv[1, 1], world.qderiv[4, 4]], [-c, -c], rtol=1e-9)
    assert world.qderiv[1, 4] == world.qderiv[4, 1] == 0.0
    assert_allclose([tibia.qderiv[1, 1], tibia.qderiv[4, 4]], [0.0, -c], rtol=1e-9, atol=1e-9)
    for probe in (world, tibia):
        assert_allclose(probe.step_over_solver[1], probe.expected, rtol=1e-9)
    assert world.expected < 0.91 and tibia.expected > 0.998


def test_the_world_hung_layout_is_the_same_mechanism():
    # Only the bead's coordinates differ: the compiled models hold the same masses, the start
    # puts every site at the same place (1e-12 m) and the mass matrices describe the same
    # kinetic energy, T M_world T^T = M_tibia with the bead's z relative to the tibia (1e-12).
    from mtc_mujoco.engines.mujoco.quiet import mujoco
    from mtc_mujoco.engines.mujoco.variants import variant_model

    plan = make_plan("free", "mujoco", muscle_model="hill", counter_movement=True)
    models = hill_steps.world_hung_model(plan), variant_model(plan)
    sites, masses = [], []
    for model in models:
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
        mujoco.mj_forward(model, data)
        sites.append(data.site_xpos.copy())
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        masses.append(full)
        assert_allclose(model.body_mass, models[0].body_mass, rtol=0)
    assert_allclose(sites[0], sites[1], atol=1e-12)
    t = np.eye(5)
    t[4, 1] = 1.0  # the world z of the bead = tibia slide + its relative z
    assert_allclose(t.T @ masses[0] @ t, masses[1], atol=1e-12)


def test_the_step_rule_defaults():
    # 0.8 ms for the Hill muscle's free run and its activation dynamics, the bound taken at
    # the muscle's largest force; 0.1 ms for the jumps of the excitation modes
    hill = make_plan("free", "mujoco", muscle_model="hill")
    assert hill.timestep_s == 8e-4 <= hill.stability_limit_s
    dynamics = make_plan("free", "mujoco", muscle_model="hill", hill_activation="dynamics")
    assert dynamics.timestep_s == 8e-4
    maximal = make_plan("free", "mujoco", muscle_model="hill", hill_activation="maximal")
    assert maximal.timestep_s == steps.HILL_JUMP_TIMESTEP_S < maximal.stability_limit_s
    # the undamped bead at 14.5 kN: 2 sqrt(m / g'(x)) with g' = 2 sqrt(k2 F), 10 % inside
    force = maximal.params.hill_max_isometric_force_N * 1.4 * np.cos(
        maximal.params.hill_pennation_rad)
    k = 2.0 * np.sqrt(maximal.params.tendon_quadratic_stiffness_N_per_m2 * force)
    assert_allclose(maximal.stability_limit_s, 1.8 * np.sqrt(0.05 / k), rtol=1e-12)


def test_damped_bead_condition_is_the_schemes_own():
    # h^2 k < 4 m + 2 h c against the spectral radius of implicitfast's 2x2 update itself
    rng = np.random.default_rng(3)
    for _ in range(400):
        h, k = rng.uniform(1e-5, 3e-3), rng.uniform(1e4, 1e6)
        m, c = rng.uniform(0.01, 1.0), rng.choice([0.0, rng.uniform(0.0, 5e4)])
        update = np.array([[m / (m + h * c), -h * k / (m + h * c)],
                           [h * m / (m + h * c), 1.0 - h * h * k / (m + h * c)]])
        radius = np.max(np.abs(np.linalg.eigvals(update)))
        if abs(radius - 1.0) > 1e-6:  # away from the boundary itself
            assert bool(steps.damped_bead_stable(h, m, k, c)) == (radius < 1.0)


def test_a_run_past_the_damped_bead_is_refused():
    # a synthetic series: 10 kN in the tendon, no activation (no damping), past the undamped
    # limit at 1 ms; the check names the time and the step that would hold
    from mtc_mujoco.engines.mujoco.hill import check_bead_mode

    params = Parameters(muscle_model="hill", hill_activation="maximal")
    n = 5
    ts = {"time_s": np.arange(n) * 1e-3, "tendon_force_N": np.full(n, 1e4),
          "fibre_length_m": np.full(n, 0.048), "fibre_velocity_m_per_s": np.zeros(n),
          "activation": np.array([1.0, 1.0, 0.0, 0.0, 1.0])}
    check_bead_mode(params, {**ts, "activation": np.ones(n)}, 1e-3, 0.05)  # damped: stable
    with pytest.raises(SimulationDiverged, match=r"t = 0\.0020 s.*below 0\.000"):
        check_bead_mode(params, ts, 1e-3, 0.05)


def _held(rows) -> dict:
    return {r.column: r for r in rows if r.tolerance != float("inf")}


@pytest.mark.slow
@pytest.mark.parametrize("case", ["counter-movement", "dynamics"])
def test_hill_free_run_at_its_default_step_holds_the_graph(case):
    # the default 0.8 ms: tendon force within 1 % of the Hill graph (measured 0.35 % and 0.24 %)
    # and every held output of compare (the counter-movement and the activation dynamics;
    # from rest in test_hill.py)
    from mtc_mujoco.studies.compare.engines import compare

    rows, results = compare("free", muscle_model="hill", **hill_steps.CASES[case])
    held = _held(rows)
    assert results["mujoco"].summary["timestep_s"] == 8e-4
    assert all(r.passed for r in held.values()), [r.column for r in held.values() if not r.passed]
    assert held["tendon_force_N"].relative <= 1e-2


@pytest.mark.slow
@pytest.mark.parametrize("counter_movement", [False, True])
def test_maximal_effort_takes_off_in_both_engines_and_they_agree(counter_movement):
    # The tolerances: take-off within 2 ms, peak force 1 %, jump height 2 % or 0.1 mm,
    # whichever is larger; at the rule's 0.1 ms (measured 0.1 ms / 0 ms, 0.08 % / 0.07 %,
    # 0.066 / 0.031 mm) with compare's other outputs held as well.
    from mtc_mujoco.studies.compare.engines import compare

    rows, results = compare("free", muscle_model="hill", hill_activation="maximal",
                            counter_movement=counter_movement)
    held = _held(rows)
    assert all(r.passed for r in held.values()), [r.column for r in held.values() if not r.passed]
    for engine in ("mujoco", "bondgraph"):
        assert results[engine].summary["takeoff_reason"] == "plantarflexion_limit"
    mj, bg = (results[e].summary for e in ("mujoco", "bondgraph"))
    assert abs(mj["takeoff_time_s"] - bg["takeoff_time_s"]) <= 2e-3
    assert_allclose(mj["tendon_force_peak_N"], bg["tendon_force_peak_N"], rtol=1e-2)
    tolerance = max(2e-2 * bg["jump_height_m"], 1e-4)
    assert abs(mj["jump_height_m"] - bg["jump_height_m"]) <= tolerance
