"""Every bond graph as printable text: the paper's toe- and ankle-pivot graphs, the free graph
with the real geometry, and their Hill-muscle versions (bonds, causality, state equations; the
Eq. 1 paper graphs also symbolically)."""

from __future__ import annotations

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.graphs import free_graph, hill_graphs, paper_graphs, paper_symbolic


def describe_graphs(scenario: str = "paper", pivot: str = "toe", tendon_law: str = "quadratic",
                    muscle_model: str = "eq1", latex: bool = False) -> str:
    """The graph of ``scenario`` ("paper": the paper's graph about ``pivot``; "free": the free
    graph) with this tendon law and muscle model, as text; ``latex`` adds the paper graph's
    symbolic state equations in LaTeX (Eq. 1 only: the Hill muscle's contractile element and
    the free graph's geometry are solved numerically)."""
    params = Parameters(tendon_law=tendon_law, muscle_model=muscle_model)
    if latex and (muscle_model == "hill" or scenario == "free"):
        raise ArgumentError(
            "<latex> prints the symbolic state equations of the Eq. 1 paper graphs; drop it, "
            "or use the paper scenario with the Eq. 1 muscle"
        )
    if muscle_model == "hill":
        if scenario == "free":
            graph, _ = hill_graphs.build_free(params, params.half_period_s)
        else:
            graph, _ = hill_graphs.build_paper(params, pivot, params.half_period_s)
        return paper_graphs.describe(graph)
    if scenario == "free":
        return paper_graphs.describe(free_graph.build(params))
    return "\n\n".join([
        paper_graphs.describe(paper_graphs.build(params, pivot)),
        paper_symbolic.describe(params, pivot, latex=latex),
    ])
