"""The bond graph's compiled path (symbolic state equations, generated code) against its numeric
engine, the closed form's equations, its algebraic-loop fallbacks and its structural cache."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from cli_run import cli
from numpy.testing import assert_allclose

from mtc_mujoco.bondgraph import BondGraph, LinearI, LinearR, Symbolic, codegen
from mtc_mujoco.core.geometry import free_start
from mtc_mujoco.core.run_options import time_grid
from mtc_mujoco.engines.graphs import free_graph, paper_graphs, paper_symbolic

# Compiled and numeric paths integrate the same equations with the same DOP853 at rtol 1e-10
# (1e-9 for the free graph). They differ by rounding in the right-hand side and by the numeric
# engine's central differences of dH/dx (relative step eps^(1/3) ~ 6e-6, error ~ 4e-11) and its
# Newton tolerance (1e-12), which the step control turns into trajectories apart by the order of
# the tolerance: measured <= 1.3e-9 of each peak (paper), <= 8e-10 (free). 1e-8 of each peak
# holds that with margin and is 100x tighter than the engines' closed-form bound (1e-6).
AGREEMENT = 1e-8


def _assert_columns_agree(got: dict, ref: dict) -> None:
    assert set(got) == set(ref)
    for key, values in ref.items():
        peak = np.max(np.abs(values))
        assert_allclose(got[key], values, rtol=0, atol=AGREEMENT * peak, err_msg=key)


@pytest.mark.parametrize("pivot", ["toe", "ankle"])
def test_compiled_paper_graph_agrees_with_the_numeric_engine(params, pivot):
    t = time_grid(params.half_period_s, 2e-3)
    compiled, _ = paper_graphs.solve(params, t, pivot)
    numeric, _ = paper_graphs.solve(params, t, pivot, compiled=False)
    _assert_columns_agree(compiled, numeric)


def test_compiled_free_graph_agrees_with_the_numeric_engine(params):
    # The first 30 ms (the numeric engine needs ~25 s for the whole jump); geometry error is
    # the integration drift of each path itself (~1e-15 m), not compared.
    t = time_grid(0.03, 1e-3)
    start = free_start(params)
    compiled, _, _ = free_graph.solve(params, t, start)
    numeric, _, _ = free_graph.solve(params, t, start, compiled=False)
    for ts in (compiled, numeric):
        assert np.max(np.abs(ts.pop("tendon_geometry_error_m"))) < 1e-12
    _assert_columns_agree(compiled, numeric)


def test_toe_pivot_equations_reduce_to_the_closed_form(params):
    reductions = paper_symbolic.toe_reduction(paper_symbolic.compiled(params, "toe"))
    assert len(reductions) == 3
    for r in reductions:
        assert r.residual == 0, (r.label, r.residual)
    # and a wrong closed form would not reduce: a spring constant off by 2 leaves a residual
    l1, l2, k_m = sp.symbols("l1 l2 k_m", positive=True)
    wrong = sp.simplify(reductions[0].graph - reductions[0].closed_form.subs(k_m, 2 * k_m))
    assert wrong != 0


def test_paper_graph_has_no_numeric_fallback_and_eliminates_both_unknowns(params):
    cg = paper_symbolic.compiled(params, "toe")
    assert cg.fallbacks == []
    assert sorted(str(u) for u in cg.derivation.solved) == ["e_I_body", "f_C_muscle"]
    assert not cg.derivation.implicit


class CubicR:
    """e = a f + b f^3: a nonlinear law closing an algebraic loop (no closed inverse used)."""

    def __init__(self, a, b):
        self.a, self.b = a, b

    def effort(self, f):
        return self.a * f + self.b * f**3


class CubeFlowR:
    def flow(self, e):
        return 0.5 * e + 0.2 * e**3


def _loop_graph(r1, r2) -> BondGraph:
    """Sf(t) into a 0-junction with two R's (SCAP leaves one arbitrary: an algebraic loop),
    beside a driven I with a damper; both sources opaque Python callables."""
    g = BondGraph("loop")
    j0 = g.zero("J0")
    g.bond(g.Sf("Sf", flow=lambda t: 1.0 + np.sin(3.0 * t)), j0, "b_sf")
    g.bond(j0, g.R("R1", r1), "b_r1")
    g.bond(j0, g.R("R2", r2), "b_r2")
    j1 = g.one("J1")
    g.bond(g.Se("Se", effort=lambda t: np.cos(t)), j1, "b_se")
    g.bond(j1, g.I("I", LinearI(2.0)), "b_i")
    g.bond(j1, g.R("R3", LinearR(0.7)), "b_r3")
    g.assign_causality()
    return g


@pytest.mark.parametrize(
    "r1, r2, implicit",
    [(LinearR(2.0), LinearR(0.5), False), (CubicR(1.0, 0.5), CubeFlowR(), True)],
    ids=["linear loop: solved", "cubic loop: Newton fallback"],
)
def test_algebraic_loops_solved_or_left_to_newton(r1, r2, implicit):
    g = _loop_graph(r1, r2)
    assert g.causality.arbitrary
    cg = g.compile_symbolic()
    assert bool(cg.derivation.implicit) == implicit
    assert any("Sf(t): opaque" in f for f in cg.fallbacks)
    assert any("Newton" in f for f in cg.fallbacks) == implicit
    t = np.linspace(0.0, 2.0, 41)
    got = g.simulate(2.0, t_eval=t).values
    ref = g.simulate(2.0, t_eval=t, compiled=False).values
    _assert_columns_agree(got, ref)


def test_structure_is_derived_once_and_numbers_are_bound_per_graph(params):
    codegen.clear_cache()
    a = paper_symbolic.compiled(params, "toe")
    b = paper_symbolic.compiled(params.replace(body_mass_kg=55.0, force_amplitude_N=900.0))
    c = paper_symbolic.compiled(params.replace(tendon_law="linear"))
    assert (a.cached, b.cached, c.cached) == (False, True, False)
    assert b.params["m_I_body"] == 55.0 and b.params["F_A"] == 900.0
    x = [params.initial_elongation_m, 3.0, 0.0, 0.0]
    assert a.rhs(0.1, x) != b.rhs(0.1, x)
    assert codegen.cache_info()["structures"] == 2


def test_symbolic_form_needs_a_callable():
    g = BondGraph("bad")
    with pytest.raises(ValueError, match="Se_1': a symbolic form is only for a callable"):
        g.Se("Se_1", effort=2.0, symbolic=Symbolic(lambda t, p: 2.0))
    with pytest.raises(ValueError, match="MTF_1': symbolic must be a Symbolic"):
        g.MTF("MTF_1", modulus=lambda t, s: 1.0, symbolic="n = 1")


def test_graph_command_prints_the_symbolic_equations_and_latex():
    proc = cli("graph", "--pivot", "toe", "--latex")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "symbolic state equations" in out and "numeric fallbacks: none" in out
    assert "\\begin{aligned}" in out
    assert out.count("->  0\n") == 3


def test_an_unknown_expression_node_is_evaluated_by_the_tree_walk():
    # A node kind the converter has no symbolic form for (as a new element kind would bring):
    # it becomes an opaque function evaluated by the numeric engine's own tree walk.
    from mtc_mujoco.bondgraph.codegen import CompiledGraph
    from mtc_mujoco.bondgraph.equations import Model, _evaluate, _Node
    from mtc_mujoco.bondgraph.simulation import CompiledSystem
    from mtc_mujoco.bondgraph.symbolic import Converter, Leaves, derive

    class Doubled(_Node):
        def __init__(self, child):
            self.children = (child,)

        def compute(self, ctx):
            return 2.0 * _evaluate(self.children[0], ctx)

    g = BondGraph("doubled")
    j1 = g.one("J1")
    g.bond(g.Se("Se", effort=3.0), j1)
    g.bond(j1, g.I("I", LinearI(2.0)))
    g.bond(j1, g.R("R", LinearR(0.5)))
    model = Model(g, g.causality)
    model.state_exprs[0] = Doubled(model.state_exprs[0])
    leaves = Leaves(g, model.state_names, None)
    compiled = CompiledGraph(g, derive(model, Converter(model, leaves)), leaves, cached=False)
    assert any("Doubled node" in f for f in compiled.fallbacks)
    numeric = CompiledSystem(model)
    for p in (-1.0, 0.3, 4.0):
        # the same arithmetic on both sides: rounding only (1e-14 of the value)
        assert_allclose(compiled.rhs(0.0, [p]), numeric.rhs(0.0, [p]), rtol=1e-14)
        assert_allclose(compiled.rhs(0.0, [p])[0], 2.0 * (3.0 - 0.5 * p / 2.0), rtol=1e-14)


def test_a_tables_source_is_differentiated_by_its_given_rate(params):
    """A drive table's effort source has no symbolic form: the generated code calls it and its
    exact derivative (the spline's, `Se(rate=)`) where the muscle spring's derivative causality
    needs F'(t); the numeric engine differences it (one-sided at t = 0, where the table starts).

    The two agree to the solvers' tolerance, as for Eq. 1, but a spline is piecewise cubic: F'
    has a jump in its second derivative at every knot (each 1 ms), where DOP853's 8th-order error
    estimate is off, so the two paths' step choices part more (measured 1.1e-8 of the toe
    moment's peak against Eq. 1's 5e-10); 1e-7 of each peak holds that, 10x inside the engines'
    closed-form bound (1e-6)."""
    from mtc_mujoco.core.drive import TableDrive

    table_t = np.arange(601) * 1e-3
    table = TableDrive(table_t, 1300.0 + 1300.0 * np.sin(5.5 * table_t), "muscle_force_N")
    graph = paper_graphs.build(params, "toe", table)
    cg = graph.compile_symbolic(scales={"q_C_tendon": params.initial_elongation_m})
    assert cg.fallbacks and all("the given rate" in f for f in cg.fallbacks), cg.fallbacks
    t = time_grid(params.half_period_s, 2e-3)
    compiled, _ = paper_graphs.solve(params, t, "toe", drive=table)
    numeric, _ = paper_graphs.solve(params, t, "toe", compiled=False, drive=table)
    assert set(compiled) == set(numeric)
    for key, values in numeric.items():
        peak = np.max(np.abs(values))
        assert_allclose(compiled[key], values, rtol=0, atol=1e-7 * peak, err_msg=key)
