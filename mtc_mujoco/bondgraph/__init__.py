"""A small, general bond-graph library: structure, causality, state equations, simulation.

Modules by concept: :mod:`.elements` (elements, bonds, laws), :mod:`.graph` (building a graph),
:mod:`.causality` (SCAP), :mod:`.equations` (expression trees, unknowns), :mod:`.simulation`
(the numerical system and its integration), :mod:`.symbolic` (the trees in sympy, the unknowns
eliminated) and :mod:`.codegen` (generated code for them: the default path of ``simulate``).

The sign and causality conventions are Karnopp/Margolis/Rosenberg's ("System Dynamics") and
20-sim's: ``e*f`` is the power from a bond's tail to its head, passive elements (C, I, R, MR) see
"power in", sources "power delivered"; junctions sign +1 a bond pointing into them; a TF's port 1
is the bond into it, ``e1 = n*e2``, ``f2 = n*f1``. The conventions, the causality procedure and the
numerical resolution of algebraic loops and derivative causality are on the docs' bond-graph page.
"""

from mtc_mujoco.bondgraph.causality import CausalityReport
from mtc_mujoco.bondgraph.elements import (
    Bond,
    CausalityError,
    Element,
    Law,
    LinearC,
    LinearI,
    LinearR,
    Symbolic,
)
from mtc_mujoco.bondgraph.graph import BondGraph
from mtc_mujoco.bondgraph.simulation import CompiledSystem, SimulationResult

__all__ = [
    "Bond",
    "BondGraph",
    "CausalityError",
    "CausalityReport",
    "CompiledSystem",
    "Element",
    "Law",
    "LinearC",
    "LinearI",
    "LinearR",
    "SimulationResult",
    "Symbolic",
]
