"""The paper graphs' symbolic state equations, and their reduction to the closed form.

With the toe-pivot graph's parameter symbols replaced by the paper's names (n_ankle = 1/l1,
n_heel = 1/l2, C_muscle = 1/k_m, J, m, W, k2), its taut-tendon branch must be, identically,

    dq/dt = (F'(t) - k_m (l2 - l1) omega) / (g'(q) + k_m),     omega = p / J,
    dp/dt = J (g(q) (l2 - l1) - W l1) / (J + m l1^2),           g(q) = k2 q^2,

the equations `studies.bench.bond_graph.hand_written_toe_pivot` integrates; with the plate held
(p = 0) the closed form's x(t) solves dq/dt (`engines.closed_form`). `toe_reduction` lets sympy
show each difference simplifies to 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from mtc_mujoco.bondgraph.codegen import CompiledGraph
from mtc_mujoco.bondgraph.symbolic import T
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.graphs import paper_graphs


@dataclass(frozen=True)
class Reduction:
    """One identity: ``label``, the graph's expression and the closed form's, and
    ``residual`` (sympy's simplification of their difference; 0 when they agree)."""

    label: str
    graph: sp.Expr
    closed_form: sp.Expr
    residual: sp.Expr


def compiled(params: Parameters, pivot: str = "toe") -> CompiledGraph:
    """The compiled (symbolic) form of a paper graph."""
    g = paper_graphs.build(params, pivot)
    return g.compile_symbolic(scales={"q_C_tendon": float(params.initial_elongation_m)})


def _taut(expr: sp.Expr) -> sp.Expr:
    """The branch of a tension-only Piecewise for a taut tendon (q > 0)."""
    expr = sp.piecewise_fold(expr)
    return expr.args[0][0] if isinstance(expr, sp.Piecewise) else expr


def toe_reduction(cg: CompiledGraph) -> list[Reduction]:
    """The toe-pivot graph's equations against the closed form's (see the module docstring)."""
    sym = {n: sp.Symbol(n, real=True) for n in [*cg.params, *cg.state_names]}
    l1, l2, k_m, J, m, W, k2 = sp.symbols("l1 l2 k_m J m W k2", positive=True)
    q, p = sym["q_C_tendon"], sym["p_I_plate"]
    names = {
        "n_TF_ankle": 1 / l1,
        "n_TF_heel": 1 / l2,
        "C_C_muscle": 1 / k_m,
        "m_I_plate": J,
        "m_I_body": m,
        "Se_weight": -W,
        "k2_C_tendon": k2,
    }
    missing = sorted(set(names) - set(sym))
    if missing:
        raise ValueError(f"the graph has no parameters {missing}: is it the quadratic toe pivot?")
    subs = {sym[k]: v for k, v in names.items()}
    rates = dict(zip(cg.state_names, cg.explicit_rates(simplify=False), strict=True))
    dq = _taut(rates["q_C_tendon"].xreplace(subs))
    dp = _taut(rates["p_I_plate"].xreplace(subs))
    force = sym["F_C"] + sym["F_A"] * sp.sin(sym["omega_F"] * T)
    d_force = sp.diff(force, T)
    omega = p / J
    hand_dq = (d_force - k_m * (l2 - l1) * omega) / (2 * k2 * q + k_m)
    hand_dp = J * (k2 * q**2 * (l2 - l1) - W * l1) / (J + m * l1**2)
    held = sp.simplify(dq.xreplace({p: 0}))
    x0 = sp.Symbol("x0", positive=True)
    x_closed = (-k_m + sp.sqrt(k_m**2 + 4 * k2 * (force + k_m * x0))) / (2 * k2)
    return [
        Reduction("dq/dt (taut tendon)", sp.simplify(dq), hand_dq, sp.simplify(dq - hand_dq)),
        Reduction("dp/dt (taut tendon)", sp.simplify(dp), hand_dp, sp.simplify(dp - hand_dp)),
        Reduction(
            "held plate (p = 0): dx/dt at the closed form's x(t)",
            held.xreplace({q: x_closed}),
            sp.diff(x_closed, T),
            sp.simplify(sp.diff(x_closed, T) - held.xreplace({q: x_closed})),
        ),
    ]


def describe(params: Parameters, pivot: str = "toe", latex: bool = False) -> str:
    """The symbolic state equations (what stays numeric included), the LaTeX form if asked, and
    for the toe pivot with the quadratic tendon the reduction to the closed form."""
    cg = compiled(params, pivot)
    parts = ["== symbolic state equations (derived once, generated as code) ==", cg.equations()]
    if latex:
        parts += ["== LaTeX ==", cg.latex()]
    if pivot == "toe" and params.tendon_law == "quadratic":
        lines = ["l1 = 1/n_TF_ankle, l2 = 1/n_TF_heel, k_m = 1/C_C_muscle, J = m_I_plate, "
                 "m = m_I_body, W = -Se_weight, k2 = k2_C_tendon;",
                 "Eq. 1: F = F_C + F_A sin(omega_F t); the plate's rate omega = p_I_plate/J"]
        for r in toe_reduction(cg):
            lines.append(f"{r.label}: {r.graph}")
            lines.append(f"  minus the closed form's {r.closed_form}  ->  {r.residual}")
        parts += ["== reduction to the closed form ==", "\n".join(lines)]
    return "\n\n".join(parts)
