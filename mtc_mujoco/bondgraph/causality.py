"""Causality: the sequential causality assignment procedure (SCAP) and its report.

The procedure is described in the package docstring (:mod:`mtc_mujoco.bondgraph`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from mtc_mujoco.bondgraph.elements import (
    _JUNCTIONS,
    _SOURCES,
    _STORAGE,
    _TWO_PORTS,
    Bond,
    CausalityError,
    Element,
    _has_method,
)


@dataclass
class CausalityReport:
    """Outcome of SCAP.

    ``strokes[bond]`` is 'head' or 'tail': the end carrying the causal stroke, i.e. the end
    whose element receives the effort.  ``effort_setters[bond]`` names the element that
    imposes the effort (the other end imposes the flow).
    """

    integral: list[str]
    derivative: list[str]
    arbitrary: list[str]
    algebraic_loops: bool
    strokes: dict[str, str]
    effort_setters: dict[str, str]
    arbitrary_bonds: list[str] = field(default_factory=list)

    def __str__(self) -> str:
        lines = [
            f"integral causality:   {', '.join(self.integral) or '-'}",
            f"derivative causality: {', '.join(self.derivative) or '-'}",
            f"arbitrary R:          {', '.join(self.arbitrary) or '-'}",
        ]
        if self.arbitrary_bonds:
            lines.append(f"arbitrary bonds:      {', '.join(self.arbitrary_bonds)}")
        lines.append(f"algebraic loops:      {'yes' if self.algebraic_loops else 'no'}")
        for bond, end in self.strokes.items():
            lines.append(f"  {bond}: stroke at {end}, effort set by {self.effort_setters[bond]}")
        return "\n".join(lines)


class GraphLike(Protocol):
    """What the causality, equation and simulation modules read of a graph (a `BondGraph`):
    typed here, below the latter two and beside the report it returns, so that none of them
    imports the graph module back."""

    name: str

    @property
    def elements(self) -> dict[str, Element]:
        """The graph's elements by name."""

    @property
    def bonds(self) -> dict[str, Bond]:
        """The graph's bonds by name."""

    @property
    def displacements(self) -> dict[str, Bond]:
        """The graph's auxiliary displacement states: name -> the bond whose flow they integrate."""

    @property
    def causality(self) -> CausalityReport:
        """The graph's causal assignment."""

    def validate(self) -> None:
        """Check every element's port count (raises ValueError)."""


# --------------------------------------------------------------------------
def assign(graph: GraphLike, preferred_order: list[str] | None = None) -> CausalityReport:
    """Run SCAP (see the package docstring) on ``graph`` and return the :class:`CausalityReport`."""
    graph.validate()
    elements, bonds = graph.elements, graph.bonds
    setter: dict[str, Element | None] = {b: None for b in bonds}
    for el in elements.values():  # 1. sources
        if el.kind in _SOURCES:
            bond = el.bonds[0]
            setter[bond.name] = el if el.kind == "Se" else bond.other(el)
    _propagate(elements, setter)
    for el in _storage_order(elements, preferred_order):  # 2. storage, integral preferred
        bond = el.bonds[0]
        if setter[bond.name] is None:
            setter[bond.name] = el if el.kind == "C" else bond.other(el)
            _propagate(elements, setter)
    arbitrary: list[str] = []
    for el in elements.values():  # 3. remaining resistors
        if el.kind != "R":
            continue
        bond = el.bonds[0]
        if setter[bond.name] is None:
            setter[bond.name] = el if _has_method(el.law, "effort") else bond.other(el)
            arbitrary.append(el.name)
            _propagate(elements, setter)
    arbitrary_bonds: list[str] = []
    for bond in bonds.values():  # 4. anything left
        if setter[bond.name] is None:
            setter[bond.name] = bond.tail
            arbitrary_bonds.append(bond.name)
            _propagate(elements, setter)
    _check_complete(elements, setter)
    return _make_report(elements, bonds, setter, arbitrary, arbitrary_bonds)


def _storage_order(
    elements: dict[str, Element], preferred_order: list[str] | None
) -> list[Element]:
    storage = [el for el in elements.values() if el.kind in _STORAGE]
    if preferred_order is None:
        return storage
    names = {el.name for el in storage}
    for name in preferred_order:
        if name not in names:
            raise ValueError(f"preferred_order: '{name}' is not a C or I element")
    ordered = [elements[name] for name in dict.fromkeys(preferred_order)]
    return ordered + [el for el in storage if el.name not in preferred_order]


def _propagate(elements: dict[str, Element], setter: dict[str, Element | None]) -> None:
    changed = True
    while changed:
        changed = False
        for el in elements.values():
            if el.kind in _JUNCTIONS:
                changed |= _junction_rule(el, setter)
            elif el.kind in _TWO_PORTS:
                changed |= _transformer_rule(el, setter)


def _junction_rule(j: Element, setter: dict[str, Element | None]) -> bool:
    """0: exactly one bond imposes the effort on j.  1: exactly one imposes the flow.

    For a 0-junction the 'dominant' bonds are those whose far end sets the effort; for a
    1-junction those whose far end sets the flow (so j sets their effort).
    """
    if j.kind == "0":
        dominant = [b for b in j.bonds if setter[b.name] not in (None, j)]
        what = "effort"
    else:
        dominant = [b for b in j.bonds if setter[b.name] is j]
        what = "flow"
    free = [b for b in j.bonds if setter[b.name] is None]
    if len(dominant) > 1:
        names = ", ".join(b.name for b in dominant)
        raise CausalityError(
            f"causality conflict at {j.kind}-junction '{j.name}': bonds {names} all impose "
            f"the common {what}; exactly one may (over-constrained by sources)"
        )
    if len(dominant) == 1:
        for b in free:  # the junction now imposes the common variable on every other bond
            setter[b.name] = j if j.kind == "0" else b.other(j)
        return bool(free)
    if len(free) == 1:  # the last free bond must be the dominant one
        b = free[0]
        setter[b.name] = b.other(j) if j.kind == "0" else j
        return True
    if not free:
        raise CausalityError(
            f"causality conflict at {j.kind}-junction '{j.name}': no bond imposes the common "
            f"{what} (all bonds impose the dual variable)"
        )
    return False


def _transformer_rule(tf: Element, setter: dict[str, Element | None]) -> bool:
    """Effort passes through a TF: exactly one of its two bonds has its effort set by it."""
    changed = False
    b1, b2 = tf.port_in, tf.port_out
    for known, other in ((b1, b2), (b2, b1)):
        s = setter[known.name]
        if s is None:
            continue
        wanted = other.other(tf) if s is tf else tf
        current = setter[other.name]
        if current is None:
            setter[other.name] = wanted
            changed = True
        elif current is not wanted:
            raise CausalityError(
                f"causality conflict at {tf.kind} '{tf.name}': bonds {b1.name} and {b2.name} "
                f"cannot both have their effort set {'by' if s is tf else 'towards'} it"
            )
    return changed


def _check_complete(elements: dict[str, Element], setter: dict[str, Element | None]) -> None:
    for el in elements.values():
        if el.kind in _JUNCTIONS:
            _junction_rule(el, setter)
            if el.kind == "0":
                count = sum(setter[b.name] is not el for b in el.bonds)
            else:
                count = sum(setter[b.name] is el for b in el.bonds)
            if count != 1:
                raise CausalityError(f"causality conflict at junction '{el.name}'")
        elif el.kind in _TWO_PORTS:
            _transformer_rule(el, setter)


def _make_report(
    elements: dict[str, Element],
    bonds: dict[str, Bond],
    setter: dict[str, Element | None],
    arbitrary: list[str],
    arbitrary_bonds: list[str],
) -> CausalityReport:
    integral: list[str] = []
    derivative: list[str] = []
    for el in elements.values():
        if el.kind in _STORAGE:
            sets_effort = setter[el.bonds[0].name] is el
            is_integral = sets_effort if el.kind == "C" else not sets_effort
            (integral if is_integral else derivative).append(el.name)
    strokes = {}
    for bond in bonds.values():
        # the stroke sits next to the element that *receives* the effort
        strokes[bond.name] = "head" if setter[bond.name] is bond.tail else "tail"
    effort_setters = {}
    for name, imposer in setter.items():
        # Step 4 of `assign` gave every bond still open a setter, so none is left None here.
        assert imposer is not None, f"bond {name} has no causality"
        effort_setters[name] = imposer.name
    return CausalityReport(
        integral=integral,
        derivative=derivative,
        arbitrary=arbitrary,
        algebraic_loops=bool(arbitrary or arbitrary_bonds),
        strokes=strokes,
        effort_setters=effort_setters,
        arbitrary_bonds=arbitrary_bonds,
    )
