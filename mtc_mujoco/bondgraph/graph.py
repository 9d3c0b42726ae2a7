"""Graph building: :class:`BondGraph`, its element factories, bonds and printing."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from mtc_mujoco.bondgraph import causality, simulation
from mtc_mujoco.bondgraph.causality import CausalityReport
from mtc_mujoco.bondgraph.elements import (
    _JUNCTIONS,
    _ONE_PORTS,
    _TWO_PORTS,
    Bond,
    Element,
    Symbolic,
    TimeSource,
    _has_method,
)
from mtc_mujoco.bondgraph.equations import Model
from mtc_mujoco.bondgraph.simulation import CompiledSystem, SimulationResult

if TYPE_CHECKING:  # imported where used: the compiled path imports sympy
    from mtc_mujoco.bondgraph.codegen import CompiledGraph


def _check_symbolic(name: str, value: object, symbolic: object) -> None:
    if symbolic is None:
        return
    if not isinstance(symbolic, Symbolic):
        raise ValueError(f"element '{name}': symbolic must be a Symbolic, got {symbolic!r}")
    if not callable(value):
        raise ValueError(f"element '{name}': a symbolic form is only for a callable value")


# --------------------------------------------------------------------------------------------
# The graph
# --------------------------------------------------------------------------------------------
class BondGraph:
    """A bond graph; build it with the element factories and :meth:`bond`."""

    def __init__(self, name: str = "bondgraph") -> None:
        self.name = name
        self._elements: dict[str, Element] = {}
        self._bonds: dict[str, Bond] = {}
        self._displacements: dict[str, Bond] = {}
        self._report: CausalityReport | None = None

    # -- construction -----------------------------------------------------------------------
    def _check_new_name(self, name: str) -> None:
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"name {name!r} must be a non-empty identifier string")
        if name in self._elements or name in self._bonds or name in self._displacements:
            raise ValueError(f"duplicate name '{name}' in bond graph '{self.name}'")

    def _add(self, element: Element) -> Element:
        self._check_new_name(element.name)
        self._elements[element.name] = element
        self._report = None
        return element

    def _source(
        self,
        name: str,
        kind: str,
        value: float | TimeSource,
        symbolic: Symbolic | None,
        rate: TimeSource | None = None,
    ) -> Element:
        if rate is not None and (not callable(value) or not callable(rate)):
            raise ValueError(f"source '{name}': a rate is the time derivative of a callable(t)")
        if not callable(value):
            try:
                ok = math.isfinite(float(value))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"source '{name}': value must be finite or callable(t)")
        _check_symbolic(name, value, symbolic)
        return self._add(Element(name, kind, source=value, symbolic=symbolic, rate=rate))

    def Se(
        self,
        name: str,
        effort: float | TimeSource,
        symbolic: Symbolic | None = None,
        rate: TimeSource | None = None,
    ) -> Element:
        """Effort source; ``effort`` is a constant or ``callable(t)`` (with, optionally, its
        :class:`Symbolic` form ``expr(t, p)`` for the compiled path, or, for a callable with no
        symbolic form, its exact time derivative ``rate(t)``, which the compiled path then uses
        where the graph differentiates the source instead of central differences)."""
        return self._source(name, "Se", effort, symbolic, rate)

    def Sf(
        self,
        name: str,
        flow: float | TimeSource,
        symbolic: Symbolic | None = None,
    ) -> Element:
        """Flow source; ``flow`` is a constant or ``callable(t)`` (optionally with its
        :class:`Symbolic` form ``expr(t, p)``)."""
        return self._source(name, "Sf", flow, symbolic)

    def _storage(self, name: str, kind: str, law: object, required: str) -> Element:
        if not _has_method(law, required):
            raise ValueError(f"element '{name}': a {kind} law must define {required}()")
        try:
            check = getattr(law, "check", None)  # optional (a law is any object; see Law)
            if callable(check):
                check()
        except ValueError as exc:
            raise ValueError(f"element '{name}': {exc}") from exc
        return self._add(Element(name, kind, law=law))

    def C(self, name: str, law: object) -> Element:
        """Capacitive (spring) element with a law providing ``effort(q)``."""
        return self._storage(name, "C", law, "effort")

    def I(self, name: str, law: object) -> Element:  # noqa: E743 - bond-graph element name
        """Inertial element with a law providing ``flow(p)``."""
        return self._storage(name, "I", law, "flow")

    def R(self, name: str, law: object) -> Element:
        """Resistive element with a law providing ``effort(f)`` and/or ``flow(e)``."""
        required = "effort" if _has_method(law, "effort") else "flow"
        return self._storage(name, "R", law, required)

    def MR(self, name: str, law: object) -> Element:
        """Modulated resistive element: a law with ``effort(f, t, s)`` and/or ``flow(e, t, s)``.

        ``t`` is the time and ``s`` the dict of state values (states and auxiliary
        displacements). It takes part in causality as an R; e.g. a Hill muscle's contractile
        element in conductance form, fibre velocity = flow(force, t, s).
        """
        element = self.R(name, law)
        element.modulated = True
        return element

    def TF(self, name: str, modulus: float) -> Element:
        """Transformer ``e1 = n*e2, f2 = n*f1`` (port 1 = bond in, port 2 = bond out)."""
        try:
            n = float(modulus)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"element '{name}': TF modulus must be a number") from exc
        if not math.isfinite(n) or n == 0.0:
            raise ValueError(f"element '{name}': TF modulus must be finite and non-zero, got {n}")
        return self._add(Element(name, "TF", modulus=n))

    def MTF(
        self,
        name: str,
        modulus: float | Callable[[float, dict], float],
        symbolic: Symbolic | None = None,
    ) -> Element:
        """Modulated transformer; ``modulus(t, s)`` with ``s`` a dict of state values (and,
        optionally, its :class:`Symbolic` form ``expr(t, s, p)`` for the compiled path)."""
        _check_symbolic(name, modulus, symbolic)
        if not callable(modulus):
            n = float(modulus)
            if not math.isfinite(n) or n == 0.0:
                raise ValueError(f"element '{name}': MTF modulus must be finite and non-zero")
            return self._add(Element(name, "MTF", modulus=n))
        return self._add(Element(name, "MTF", modulus=modulus, symbolic=symbolic))

    def zero(self, name: str) -> Element:
        """0-junction: common effort, flows sum to zero."""
        return self._add(Element(name, "0"))

    def one(self, name: str) -> Element:
        """1-junction: common flow, efforts sum to zero."""
        return self._add(Element(name, "1"))

    def _element(self, ref: Element | str) -> Element:
        name = ref.name if isinstance(ref, Element) else ref
        if name not in self._elements or (
            isinstance(ref, Element) and self._elements[name] is not ref
        ):
            raise ValueError(f"element {ref!r} is not part of bond graph '{self.name}'")
        return self._elements[name]

    def bond(
        self, from_element: Element | str, to_element: Element | str, name: str | None = None
    ) -> Bond:
        """Bond with power direction ``from_element -> to_element`` (auto name b1, b2, ...)."""
        tail, head = self._element(from_element), self._element(to_element)
        if tail is head:
            raise ValueError(f"element '{tail.name}' cannot be bonded to itself")
        if name is None:
            k = len(self._bonds) + 1
            while f"b{k}" in self._bonds or f"b{k}" in self._elements:
                k += 1
            name = f"b{k}"
        self._check_new_name(name)
        for el in (tail, head):
            if el.kind in _ONE_PORTS and el.bonds:
                raise ValueError(f"one-port '{el.name}' must have exactly one bond")
        if tail.kind in _TWO_PORTS and any(b.tail is tail for b in tail.bonds):
            raise ValueError(f"{tail.kind} '{tail.name}' already has its bond out (port 2)")
        if head.kind in _TWO_PORTS and any(b.head is head for b in head.bonds):
            raise ValueError(f"{head.kind} '{head.name}' already has its bond in (port 1)")
        bond = Bond(name, tail, head)
        tail.bonds.append(bond)
        head.bonds.append(bond)
        self._bonds[name] = bond
        self._report = None
        return bond

    def displacement(self, name: str, bond: Bond | str) -> str:
        """Auxiliary state ``name`` = time integral of ``bond``'s flow (e.g. an angle)."""
        bond_name = bond.name if isinstance(bond, Bond) else bond
        if bond_name not in self._bonds:
            raise ValueError(f"bond {bond!r} is not part of bond graph '{self.name}'")
        self._check_new_name(name)
        self._displacements[name] = self._bonds[bond_name]
        self._report = None
        return name

    @property
    def elements(self) -> dict[str, Element]:
        """A copy of the elements, keyed by name."""
        return dict(self._elements)

    @property
    def bonds(self) -> dict[str, Bond]:
        """A copy of the bonds, keyed by name."""
        return dict(self._bonds)

    @property
    def displacements(self) -> dict[str, Bond]:
        """A copy of the auxiliary displacement states: name -> the bond whose flow they
        integrate (see :meth:`displacement`)."""
        return dict(self._displacements)

    def validate(self) -> None:
        """Check port counts of every element (raises ValueError)."""
        for el in self._elements.values():
            n = len(el.bonds)
            if el.kind in _ONE_PORTS and n != 1:
                raise ValueError(f"one-port '{el.name}' must have exactly one bond, has {n}")
            if el.kind in _TWO_PORTS:
                n_in = sum(b.head is el for b in el.bonds)
                n_out = sum(b.tail is el for b in el.bonds)
                if (n_in, n_out) != (1, 1):
                    raise ValueError(
                        f"{el.kind} '{el.name}' needs exactly one bond in and one bond out, "
                        f"has {n_in} in and {n_out} out"
                    )
            if el.kind in _JUNCTIONS and n < 2:
                raise ValueError(f"junction '{el.name}' needs at least 2 bonds, has {n}")

    # -- causality --------------------------------------------------------------------------
    def assign_causality(self, preferred_order: list[str] | None = None) -> CausalityReport:
        """Run SCAP (see the package docstring) and return the :class:`CausalityReport`."""
        self._report = causality.assign(self, preferred_order)
        return self._report

    @property
    def causality(self) -> CausalityReport:
        """The current causal assignment (runs SCAP with defaults if needed)."""
        if self._report is None:
            return self.assign_causality()
        return self._report

    def describe_bonds(self) -> str:
        """One line per bond: direction, causal stroke, who imposes effort and flow."""
        report = self.causality
        lines = []
        for bond in self._bonds.values():
            end = report.strokes[bond.name]
            stroke_el = bond.head if end == "head" else bond.tail
            e_side = report.effort_setters[bond.name]
            f_side = bond.other(self._elements[e_side]).name
            lines.append(
                f"{bond.name}: {bond.tail.name} -> {bond.head.name} | power positive "
                f"{bond.tail.name} -> {bond.head.name} | causal stroke at {end} "
                f"({stroke_el.name} end) | effort imposed by {e_side}, flow imposed by {f_side}"
            )
        return "\n".join(lines)

    # -- equations --------------------------------------------------------------------------
    def _model(self) -> Model:
        return Model(self, self.causality)

    def state_equations(self) -> str:
        """Human-readable state equations plus implicit equations for the unknowns."""
        model = self._model()
        lines = [f"bond graph '{self.name}': states {', '.join(model.state_names) or '-'}"]
        for name, expr in zip(model.state_names, model.state_exprs, strict=True):
            lines.append(f"d({name})/dt = {expr.render()}")
        derivs = [u for u in model.unknowns if u.kind == "derivative"]
        tears = [u for u in model.unknowns if u.kind == "tear"]
        if derivs:
            lines.append("implicit equations (derivative causality, unknowns solved per step):")
            for u in derivs:
                lines.append(f"  {u.name} = d/dt[{u.expr.render()}]")
        if tears:
            lines.append("implicit equations (algebraic loops, unknowns solved per step):")
            for u in tears:
                lines.append(f"  {u.name} = {u.expr.render()}   ({u.description})")
        return "\n".join(lines)

    def compile(self, scales: dict[str, float] | None = None) -> CompiledSystem:
        """Numerical ODE system for the current causal assignment; `scales` gives states their
        typical magnitude (default 1) for the finite differences."""
        return CompiledSystem(self._model(), scales)

    def compile_symbolic(self, scales: dict[str, float] | None = None) -> CompiledGraph:
        """The state equations derived symbolically and generated as code
        (:class:`mtc_mujoco.bondgraph.codegen.CompiledGraph`: ``rhs``, ``outputs``,
        ``equations()``, ``latex()``); `scales` as for :meth:`compile`."""
        from mtc_mujoco.bondgraph.codegen import compile_graph

        return compile_graph(self, scales)

    def simulate(self, t_final: float, **options: Any) -> SimulationResult:
        """Integrate from t = 0 to ``t_final`` s; the options (x0, t_eval, rtol, atol, method,
        max_step, scales, compiled) are those of
        :func:`mtc_mujoco.bondgraph.simulation.simulate` (``compiled=False``: the numeric
        engine instead of the generated code)."""
        return simulation.simulate(self, t_final, **options)
