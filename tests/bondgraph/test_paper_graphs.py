"""The paper's graphs built with the library: causality, printing, and the bond graph against the
closed form."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.engines import closed_form
from mtc_mujoco.engines.graphs import paper_graphs

SCHEMA_TENDON = (
    "tendon_force_N",
    "tendon_elongation_m",
    "tendon_velocity_m_per_s",
    "tendon_power_W",
)


def test_toe_pivot_causality(params):
    report = paper_graphs.build(params, "toe").causality
    # The tendon and the force plate store energy independently; the body is tied to the plate by
    # the lever and the muscle's spring sits under a force source: both derivative.
    assert sorted(report.integral) == ["C_tendon", "I_plate"]
    assert sorted(report.derivative) == ["C_muscle", "I_body"]
    assert not report.algebraic_loops


def test_ankle_pivot_causality(params):
    report = paper_graphs.build(params, "ankle").causality
    assert sorted(report.integral) == ["C_tendon", "I_forceplate"]
    assert report.derivative == ["C_muscle"]


@pytest.mark.parametrize("pivot", ["toe", "ankle"])
def test_graph_prints_bonds_strokes_and_state_equations(params, pivot):
    g = paper_graphs.build(params, pivot)
    text = paper_graphs.describe(g)
    for bond in ("b_contractile", "b_parallel_spring", "b_tendon", "b_heel_lever"):
        assert bond in text
    assert "causal stroke at" in text
    assert "d(q_C_tendon)/dt =" in text
    assert "f_C_muscle = d/dt[" in text  # the resolved derivative causality is shown


@pytest.mark.parametrize("pivot", ["toe", "ankle"])
@pytest.mark.parametrize("law", ["quadratic", "linear"])
def test_bond_graph_matches_closed_form(params, pivot, law):
    p = params.replace(tendon_law=law)
    t = np.linspace(0.0, p.half_period_s, 1201)
    graph, _ = paper_graphs.solve(p, t, pivot)
    exact = closed_form.solve(p, t, pivot)
    # Same equations; the graph integrates at rtol 1e-10 and its plate (1e8 inertia) turns by
    # ~1e-7 rad, which moves the tendon by < 1e-9 of its peak. The bound: 1e-6 of the peak.
    for column in SCHEMA_TENDON:
        peak = np.max(np.abs(exact[column]))
        assert_allclose(graph[column], exact[column], rtol=0, atol=1e-6 * peak, err_msg=column)


def test_toe_pivot_reactions_match_the_rigid_body_balance(params):
    t = np.linspace(0.0, params.half_period_s, 601)
    graph, _ = paper_graphs.solve(params, t, "toe")
    # The body is held still, so the toe carries the weight and the plate absorbs
    # M = T (l2 - l1) - W l1. 1e-6 of the peak as above.
    assert_allclose(graph["toe_reaction_force_N"], params.body_weight_N, rtol=1e-6)
    moment = graph["tendon_force_N"] * 0.05 - params.body_weight_N * 0.15
    assert_allclose(graph["toe_moment_Nm"], moment, atol=1e-6 * np.max(np.abs(moment)))


def test_ankle_pivot_estimate_is_self_consistent(params):
    from mtc_mujoco.engines.simulate import simulate

    s = simulate("paper", "bondgraph", pivot="ankle").summary
    # Balanced about the ankle, 3R returns the graph's own tendon force at the toe-force peak
    # (to integration accuracy, 1e-6); read the other way round the lever gives 1/9 of it.
    assert s["tendon_force_from_toe_force_N"] == pytest.approx(
        s["tendon_force_at_toe_force_peak_N"], rel=1e-6
    )
    assert s["tendon_force_from_toe_force_inverted_lever_N"] == pytest.approx(
        s["tendon_force_at_toe_force_peak_N"] / 9.0, rel=1e-6
    )
    assert s["inverted_lever_factor"] == pytest.approx(9.0, rel=1e-12)


@pytest.mark.parametrize(
    "overrides",
    [
        {"tendon_law": "linear", "tendon_compliance_m_per_N": 1e-12},
        {"tendon_quadratic_stiffness_N_per_m2": 1e14},
    ],
    ids=["linear, C = 1e-12 m/N", "quadratic, k2 = 1e14 N/m^2"],
)
def test_a_stiff_tendon_still_matches_the_closed_form(params, overrides):
    # A tendon that stretches by nanometres: the graph's tolerances and finite-difference probes
    # must follow the state's own scale (a micrometre probe crosses the tension-only kink at 0 and
    # halves the slope: T - F(0) came out as 2 (F - F(0))). Same 1e-6-of-peak bound as above.
    p = params.replace(**overrides)
    t = np.linspace(0.0, p.half_period_s, 401)
    graph, _ = paper_graphs.solve(p, t, "toe")
    exact = closed_form.solve(p, t, "toe")
    for column in SCHEMA_TENDON:
        peak = np.max(np.abs(exact[column]))
        assert_allclose(graph[column], exact[column], rtol=0, atol=1e-6 * peak, err_msg=column)
