"""A small, general bond-graph library: structure, causality, state equations, simulation.

Conventions (Karnopp/Margolis/Rosenberg "System Dynamics", 20-sim)
--------------------------------------------------------------------
* Every bond carries an effort ``e`` and a flow ``f``; the bond's half arrow points from its
  *tail* element to its *head* element and ``e*f`` is the power flowing tail -> head.
* One-port elements see the bond through their own sign convention.  Passive elements
  (C, I, R) use "power in": their port flow is ``f_el = +f_bond`` when the bond points into
  them and ``-f_bond`` otherwise.  Sources (Se, Sf) use "power delivered": ``f_el = +f_bond``
  when the bond points out of them.  The effort is never flipped, ``e_el = e_bond``, so
  ``e_el * f_el`` is the power into a C/I/R (delivered by a source).
* C:  ``dq/dt = f_el``, ``e_el = law.effort(q)``.   I: ``dp/dt = e_el``, ``f_el = law.flow(p)``.
  R:  ``e_el = law.effort(f_el)`` or ``f_el = law.flow(e_el)``.
* 0-junction: common effort, signed flows sum to zero.  1-junction: common flow, signed
  efforts sum to zero.  Sign is +1 for a bond pointing into the junction.
* TF / MTF: port 1 is the bond INTO the transformer, port 2 the bond OUT of it, and
  ``e1 = n*e2``, ``f2 = n*f1`` (power conserving).  An MTF modulus is ``n(t, s)`` where ``s``
  is a dict of the current state values (including auxiliary displacements).
* Causal stroke: on every bond one side imposes the effort and the other imposes the flow.
  The stroke is drawn at the end where the effort is *applied*, i.e. next to the element
  that receives the effort (and therefore sets the flow).  E.g. ``Se ---|`` has its stroke at
  the head end, far from the source.

Sequential causality assignment procedure (SCAP)
------------------------------------------------
1. Sources get their fixed causality; the consequences are propagated through junctions
   and transformers (a 0-junction has exactly one bond imposing the effort, a 1-junction
   exactly one bond imposing the flow, a TF passes effort through in one direction).
   Over-constrained junctions raise :class:`CausalityError` naming the junction.
2. Storage elements (creation order or ``preferred_order``) get integral causality in turn,
   each followed by propagation.  A storage element whose bond was already forced by an
   earlier propagation keeps that causality; if that is derivative causality it is reported
   as such.
3. Remaining R elements get an arbitrary causality (resistance form ``e = R(f)`` when the law
   has ``effort``) followed by propagation; these R's close algebraic loops.
4. Any still undetermined (junction-to-junction) bond gets an arbitrary causality.

Numerical resolution
--------------------
The causal assignment turns every bond effort/flow into an expression tree over states,
time, source values and element laws (also used to print the state equations).  Two kinds
of *unknowns* ``u`` break what cannot be evaluated explicitly:

* algebraic loops: the input of each arbitrarily assigned R (and of each arbitrary bond) is
  a "tear" variable; its residual is ``guess - value computed through the loop``;
* derivative causality: the output of a C (flow) or I (effort) in derivative causality.  Its
  input is imposed by the structure as ``h(t, x)``; the output is ``d/dt H`` with
  ``H = law.momentum(h)`` (I) or ``law.displacement(h)`` (C).  We compute
  ``dH/dt = grad_x H . xdot(u) + dH/dt|_x`` with central finite differences; since ``xdot``
  depends on ``u`` the residual is ``u - dH/dt(u)``.

All residuals are solved together by Newton iterations on a finite-difference Jacobian at
every ``rhs`` call (one step for a linear junction structure).  If some ``H`` depends on an
unknown itself (derivative causality chained through another unknown: a higher-index
system) :class:`CausalityError` is raised: merge the rigidly coupled storage elements.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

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
]

_ONE_PORTS = ("Se", "Sf", "C", "I", "R")
_SOURCES = ("Se", "Sf")
_STORAGE = ("C", "I")
_TWO_PORTS = ("TF", "MTF")
_JUNCTIONS = ("0", "1")
_FD_STEP = np.finfo(float).eps ** (1.0 / 3.0)  # optimal relative step of a central difference


class CausalityError(Exception):
    """Raised for causality conflicts and for derivative causality the library cannot resolve."""


# --------------------------------------------------------------------------------------------
# Constitutive laws
# --------------------------------------------------------------------------------------------
class Law:
    """Constitutive law of a C, I or R element; override the methods the element needs.

    * C laws: ``effort(q)``; optional ``displacement(e)`` (inverse, needed in derivative
      causality) and ``energy(q)``.
    * I laws: ``flow(p)``; optional ``momentum(f)`` (inverse) and ``energy(p)``.
    * R laws: ``effort(f)`` and/or ``flow(e)`` (needed when the R receives the effort).

    Any object with these method names works (duck typing); subclassing :class:`Law` only
    gives clear errors for missing methods.  ``check()`` validates parameters; it is called
    when the law is attached to an element so that errors can name the element.
    """

    def effort(self, x: float) -> float:
        raise NotImplementedError(f"{type(self).__name__} does not define effort()")

    def displacement(self, e: float) -> float:
        raise NotImplementedError(f"{type(self).__name__} does not define displacement()")

    def energy(self, x: float) -> float:
        raise NotImplementedError(f"{type(self).__name__} does not define energy()")

    def flow(self, x: float) -> float:
        raise NotImplementedError(f"{type(self).__name__} does not define flow()")

    def momentum(self, f: float) -> float:
        raise NotImplementedError(f"{type(self).__name__} does not define momentum()")

    def check(self) -> None:
        """Raise ValueError for invalid parameters (default: nothing to check)."""


def _require_positive_finite(value: float, what: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be a number, got {value!r}") from exc
    if not math.isfinite(number) or number <= 0.0:
        raise ValueError(f"{what} must be finite and > 0, got {value!r}")
    return number


class LinearC(Law):
    """Linear spring/capacitor: ``e = q / C``."""

    def __init__(self, compliance_m_per_N: float):
        self.compliance = compliance_m_per_N

    def check(self) -> None:
        self.compliance = _require_positive_finite(self.compliance, "compliance_m_per_N")

    def effort(self, q: float) -> float:
        return q / self.compliance

    def displacement(self, e: float) -> float:
        return self.compliance * e

    def energy(self, q: float) -> float:
        return 0.5 * q * q / self.compliance


class LinearI(Law):
    """Linear inertia: ``f = p / m``."""

    def __init__(self, inertia_kg: float):
        self.inertia = inertia_kg

    def check(self) -> None:
        self.inertia = _require_positive_finite(self.inertia, "inertia_kg")

    def flow(self, p: float) -> float:
        return p / self.inertia

    def momentum(self, f: float) -> float:
        return self.inertia * f

    def energy(self, p: float) -> float:
        return 0.5 * p * p / self.inertia


class LinearR(Law):
    """Linear damper/resistor: ``e = R f``."""

    def __init__(self, resistance_Ns_per_m: float):
        self.resistance = resistance_Ns_per_m

    def check(self) -> None:
        self.resistance = _require_positive_finite(self.resistance, "resistance_Ns_per_m")

    def effort(self, f: float) -> float:
        return self.resistance * f

    def flow(self, e: float) -> float:
        return e / self.resistance


def _has_method(law: object, name: str) -> bool:
    """True if ``law`` really implements ``name`` (not just the Law base placeholder)."""
    method = getattr(law, name, None)
    if not callable(method):
        return False
    if isinstance(law, Law):
        return getattr(type(law), name, None) is not getattr(Law, name)
    return True


# --------------------------------------------------------------------------------------------
# Graph structure
# --------------------------------------------------------------------------------------------
@dataclass(eq=False)
class Element:
    """A bond-graph element.  ``kind`` is one of Se, Sf, C, I, R, TF, MTF, 0, 1."""

    name: str
    kind: str
    law: object | None = None
    source: float | Callable[[float], float] | None = None
    modulus: float | Callable | None = None
    bonds: list[Bond] = field(default_factory=list)

    def __repr__(self) -> str:
        return f"{self.kind}:{self.name}"

    def source_value(self, t: float) -> float:
        return float(self.source(t)) if callable(self.source) else float(self.source)

    def modulus_value(self, t: float, states: dict[str, float]) -> float:
        return float(self.modulus(t, states)) if callable(self.modulus) else float(self.modulus)

    @property
    def port_in(self) -> Bond:
        """Port 1 of a TF/MTF: the bond pointing into it."""
        return next(b for b in self.bonds if b.head is self)

    @property
    def port_out(self) -> Bond:
        """Port 2 of a TF/MTF: the bond pointing out of it."""
        return next(b for b in self.bonds if b.tail is self)


@dataclass(eq=False)
class Bond:
    """A power bond; positive power flows from ``tail`` to ``head``."""

    name: str
    tail: Element
    head: Element

    def __repr__(self) -> str:
        return f"Bond({self.name}: {self.tail.name} -> {self.head.name})"

    def other(self, element: Element) -> Element:
        return self.head if element is self.tail else self.tail

    def sign_into(self, element: Element) -> float:
        """+1 if the bond points into ``element`` (junction sign convention), else -1."""
        return 1.0 if self.head is element else -1.0


def _port_sign(element: Element, bond: Bond) -> float:
    """Sign between bond flow and the element's own port flow (f_el = sign * f_bond)."""
    if element.kind in _SOURCES:
        return -bond.sign_into(element)  # power delivered: positive when the bond points out
    return bond.sign_into(element)  # power in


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


# --------------------------------------------------------------------------------------------
# Expression trees (used both for printing and for numerical evaluation)
# --------------------------------------------------------------------------------------------
@dataclass
class _Ctx:
    t: float
    states: dict[str, float]
    unknowns: dict[str, float]
    cache: dict[int, float] = field(default_factory=dict)


def _evaluate(node: _Node, ctx: _Ctx) -> float:
    """Evaluate with memoisation: expression trees share sub-trees (they are DAGs)."""
    key = id(node)
    if key not in ctx.cache:
        ctx.cache[key] = node.compute(ctx)
    return ctx.cache[key]


class _Node:
    children: tuple[_Node, ...] = ()
    time_dependent = False

    def compute(self, ctx: _Ctx) -> float:
        raise NotImplementedError

    def render(self) -> str:
        raise NotImplementedError


class _SourceValue(_Node):
    def __init__(self, element: Element):
        self.element = element
        self.time_dependent = callable(element.source)

    def compute(self, ctx: _Ctx) -> float:
        return self.element.source_value(ctx.t)

    def render(self) -> str:
        return f"{self.element.name}(t)"


class _StateRef(_Node):
    def __init__(self, name: str):
        self.name = name

    def compute(self, ctx: _Ctx) -> float:
        return ctx.states[self.name]

    def render(self) -> str:
        return self.name


class _UnknownRef(_Node):
    def __init__(self, name: str):
        self.name = name

    def compute(self, ctx: _Ctx) -> float:
        return ctx.unknowns[self.name]

    def render(self) -> str:
        return self.name


class _LawCall(_Node):
    def __init__(self, element: Element, method: str, arg: _Node):
        self.element, self.method, self.children = element, method, (arg,)
        self._function = getattr(element.law, method)

    def compute(self, ctx: _Ctx) -> float:
        return float(self._function(_evaluate(self.children[0], ctx)))

    def render(self) -> str:
        return f"{self.element.name}.{self.method}({self.children[0].render()})"


class _Sum(_Node):
    """Signed sum ``sum(c_i * node_i)``; rendering flattens nested sums."""

    def __init__(self, terms: Iterable[tuple[float, _Node]]):
        self.terms = list(terms)
        self.children = tuple(node for _, node in self.terms)

    def compute(self, ctx: _Ctx) -> float:
        return sum(c * _evaluate(node, ctx) for c, node in self.terms)

    def flat_terms(self, sign: float = 1.0) -> list[tuple[float, _Node]]:
        out = []
        for c, node in self.terms:
            if isinstance(node, _Sum):
                out.extend(node.flat_terms(sign * c))
            else:
                out.append((sign * c, node))
        return out

    def render(self) -> str:
        parts = []
        for i, (c, node) in enumerate(self.flat_terms()):
            text = node.render() if abs(c) == 1.0 else f"{abs(c):g}*{node.render()}"
            if i == 0:
                parts.append(text if c > 0 else f"-{text}")
            else:
                parts.append(f"{'+' if c > 0 else '-'} {text}")
        return " ".join(parts) or "0"


def _signed(sign: float, node: _Node) -> _Node:
    return node if sign == 1.0 else _Sum([(sign, node)])


def _render_operand(node: _Node) -> str:
    text = node.render()
    if isinstance(node, _Sum) and (len(node.flat_terms()) > 1 or text.startswith("-")):
        return f"({text})"
    return text


class _Modulated(_Node):
    """``n * arg`` or ``arg / n`` for a TF/MTF modulus ``n``."""

    def __init__(self, element: Element, arg: _Node, divide: bool):
        self.element, self.children, self.divide = element, (arg,), divide
        self.time_dependent = callable(element.modulus)

    def compute(self, ctx: _Ctx) -> float:
        n = self.element.modulus_value(ctx.t, ctx.states)
        value = _evaluate(self.children[0], ctx)
        return value / n if self.divide else n * value

    def render(self) -> str:
        arg = _render_operand(self.children[0])
        if callable(self.element.modulus):
            n = f"{self.element.name}.n(t, x)"
        else:
            n = f"{float(self.element.modulus):g}"
        return f"{arg}/{n}" if self.divide else f"{n}*{arg}"


def _dependencies(node: _Node, memo: dict | None = None) -> tuple[frozenset, frozenset, bool]:
    """(unknown names, state names, depends explicitly on time) of an expression."""
    memo = {} if memo is None else memo
    key = id(node)
    if key in memo:
        return memo[key]
    unknowns: set[str] = set()
    states: set[str] = set()
    timed = node.time_dependent
    if isinstance(node, _UnknownRef):
        unknowns.add(node.name)
    if isinstance(node, _StateRef):
        states.add(node.name)
    if isinstance(node, _Modulated) and callable(node.element.modulus):
        states.update(["*"])  # an MTF modulus may read any state
    for child in node.children:
        u, s, tt = _dependencies(child, memo)
        unknowns |= u
        states |= s
        timed = timed or tt
    memo[key] = (frozenset(unknowns), frozenset(states), timed)
    return memo[key]


# --------------------------------------------------------------------------------------------
# From causal graph to expressions
# --------------------------------------------------------------------------------------------
@dataclass
class _Unknown:
    name: str
    kind: str  # "tear" or "derivative"
    expr: _Node  # tear: value computed through the loop; derivative: H(t, x)
    element: str
    description: str


class _Model:
    """Expression trees of every bond variable for one causal assignment."""

    def __init__(self, graph: BondGraph, report: CausalityReport):
        self.graph = graph
        self.report = report
        self.setter = {b: graph._elements[report.effort_setters[b]] for b in graph._bonds}
        self._memo: dict[tuple[str, str], _Node] = {}
        self._building: set[tuple[str, str]] = set()
        self.tears: dict[tuple[str, str], str] = self._tear_variables()
        self.state_names, self.state_exprs = self._states()
        self.unknowns = self._unknowns()

    # -- bookkeeping ------------------------------------------------------------------------
    def _tear_variables(self) -> dict[tuple[str, str], str]:
        tears = {}
        for name in self.report.arbitrary:
            element = self.graph._elements[name]
            bond = element.bonds[0]
            # the tear is the R's *input*: flow if the R sets the effort, effort otherwise
            kind = "f" if self.setter[bond.name] is element else "e"
            tears[(kind, bond.name)] = f"{kind}_{bond.name}"
        for bond_name in self.report.arbitrary_bonds:
            tears[("e", bond_name)] = f"e_{bond_name}"
        return tears

    def _states(self) -> tuple[list[str], list[_Node]]:
        names, exprs = [], []
        for element in self.graph._elements.values():
            if element.name not in self.report.integral:
                continue
            bond = element.bonds[0]
            if element.kind == "C":
                names.append(f"q_{element.name}")
                exprs.append(_signed(_port_sign(element, bond), self.flow(bond)))
            else:
                names.append(f"p_{element.name}")
                exprs.append(self.effort(bond))
        for name, bond in self.graph._displacements.items():
            names.append(name)
            exprs.append(self.flow(bond))
        if len(set(names)) != len(names):
            raise ValueError(f"state names collide: {names}")
        return names, exprs

    def _unknowns(self) -> list[_Unknown]:
        unknowns = []
        for (kind, bond_name), name in self.tears.items():
            bond = self.graph._bonds[bond_name]
            expr = self._build(kind, bond)
            owner = next(
                (e.name for e in (bond.head, bond.tail) if e.name in self.report.arbitrary),
                bond_name,
            )
            desc = f"algebraic loop broken at the input of {owner}"
            unknowns.append(_Unknown(name, "tear", expr, owner, desc))
        for element_name in self.report.derivative:
            element = self.graph._elements[element_name]
            bond = element.bonds[0]
            if element.kind == "I":
                h = _LawCall(
                    element, "momentum", _signed(_port_sign(element, bond), self.flow(bond))
                )
                name = f"e_{element.name}"
            else:
                h = _LawCall(element, "displacement", self.effort(bond))
                name = f"f_{element.name}"
            desc = f"derivative causality of {element.name}"
            unknowns.append(_Unknown(name, "derivative", h, element.name, desc))
        return unknowns

    # -- bond variables ---------------------------------------------------------------------
    def effort(self, bond: Bond) -> _Node:
        return self._variable("e", bond)

    def flow(self, bond: Bond) -> _Node:
        return self._variable("f", bond)

    def _variable(self, kind: str, bond: Bond) -> _Node:
        key = (kind, bond.name)
        if key in self.tears:
            return _UnknownRef(self.tears[key])
        if key not in self._memo:
            self._memo[key] = self._build(kind, bond)
        return self._memo[key]

    def _build(self, kind: str, bond: Bond) -> _Node:
        key = (kind, bond.name)
        if key in self._building:
            raise CausalityError(
                f"unresolved algebraic loop through the {'effort' if kind == 'e' else 'flow'}"
                f" of bond '{bond.name}'"
            )
        self._building.add(key)
        try:
            if kind == "e":
                return self._build_effort(bond, self.setter[bond.name])
            return self._build_flow(bond, bond.other(self.setter[bond.name]))
        finally:
            self._building.discard(key)

    def _junction_sum(self, junction: Element, bond: Bond, kind: str) -> _Node:
        """Variable of ``bond`` from the junction balance sum_j sign_j * v_j = 0."""
        s_b = bond.sign_into(junction)
        terms = [
            (-s_b * other.sign_into(junction), self._variable(kind, other))
            for other in junction.bonds
            if other is not bond
        ]
        return _Sum(terms)

    def _build_effort(self, bond: Bond, el: Element) -> _Node:
        if el.kind == "Se":
            return _SourceValue(el)
        if el.kind == "C":  # integral causality
            return _LawCall(el, "effort", _StateRef(f"q_{el.name}"))
        if el.kind == "I":  # derivative causality: unknown output
            return _UnknownRef(f"e_{el.name}")
        if el.kind == "R":
            return _LawCall(el, "effort", _signed(_port_sign(el, bond), self.flow(bond)))
        if el.kind == "0":
            inbound = next(b for b in el.bonds if self.setter[b.name] is not el)
            return self.effort(inbound)
        if el.kind == "1":
            return self._junction_sum(el, bond, "e")
        if el.kind in _TWO_PORTS:
            if bond is el.port_in:  # e1 = n * e2
                return _Modulated(el, self.effort(el.port_out), divide=False)
            return _Modulated(el, self.effort(el.port_in), divide=True)  # e2 = e1 / n
        raise CausalityError(f"internal error: {el!r} cannot set the effort of '{bond.name}'")

    def _build_flow(self, bond: Bond, el: Element) -> _Node:
        sign = _port_sign(el, bond) if el.kind in _ONE_PORTS else 1.0
        if el.kind == "Sf":
            return _signed(sign, _SourceValue(el))
        if el.kind == "I":  # integral causality
            return _signed(sign, _LawCall(el, "flow", _StateRef(f"p_{el.name}")))
        if el.kind == "C":  # derivative causality: unknown output
            return _signed(sign, _UnknownRef(f"f_{el.name}"))
        if el.kind == "R":
            return _signed(sign, _LawCall(el, "flow", self.effort(bond)))
        if el.kind == "0":
            return self._junction_sum(el, bond, "f")
        if el.kind == "1":
            inbound = next(b for b in el.bonds if self.setter[b.name] is el)
            return self.flow(inbound)
        if el.kind in _TWO_PORTS:
            if bond is el.port_out:  # f2 = n * f1
                return _Modulated(el, self.flow(el.port_in), divide=False)
            return _Modulated(el, self.flow(el.port_out), divide=True)  # f1 = f2 / n
        raise CausalityError(f"internal error: {el!r} cannot set the flow of '{bond.name}'")

    # -- reporting variables ----------------------------------------------------------------
    def variable_nodes(self) -> dict[str, _Node]:
        nodes: dict[str, _Node] = {}
        for bond in self.graph._bonds.values():
            nodes[f"e_{bond.name}"] = self.effort(bond)
            nodes[f"f_{bond.name}"] = self.flow(bond)
        for el in self.graph._elements.values():
            if el.kind in _ONE_PORTS:
                bond = el.bonds[0]
                nodes[f"e_{el.name}"] = self.effort(bond)
                nodes[f"f_{el.name}"] = _signed(_port_sign(el, bond), self.flow(bond))
        for unknown in self.unknowns:
            if unknown.kind == "derivative":
                el = self.graph._elements[unknown.element]
                nodes[f"{'p' if el.kind == 'I' else 'q'}_{el.name}"] = unknown.expr
        return nodes

    def check_laws(self) -> None:
        """Each law must provide the methods its causality needs."""
        for el in self.graph._elements.values():
            if el.kind not in ("C", "I", "R"):
                continue
            sets_effort = self.setter[el.bonds[0].name] is el
            if el.kind == "C":
                needed = "effort" if sets_effort else "displacement"
            elif el.kind == "I":
                needed = "flow" if not sets_effort else "momentum"
            else:
                needed = "effort" if sets_effort else "flow"
            if not _has_method(el.law, needed):
                raise CausalityError(
                    f"element '{el.name}' needs a law with {needed}() in its assigned causality"
                )

    def check_index(self) -> None:
        for unknown in self.unknowns:
            if unknown.kind != "derivative":
                continue
            depends_on, _, _ = _dependencies(unknown.expr)
            if depends_on:
                raise CausalityError(
                    f"this graph has a higher-index derivative causality the library cannot "
                    f"resolve: the input of '{unknown.element}' depends on the unknowns "
                    f"{sorted(depends_on)}; merge the rigidly coupled storage elements"
                )


# --------------------------------------------------------------------------------------------
# Numerical system
# --------------------------------------------------------------------------------------------
class CompiledSystem:
    """ODE form ``xdot = rhs(t, x)`` of a causal bond graph (see module docstring)."""

    _MAX_NEWTON = 30
    _NEWTON_TOL = 1e-12

    def __init__(self, model: _Model, scales: dict[str, float] | None = None):
        model.check_laws()
        model.check_index()
        self.state_names: list[str] = list(model.state_names)
        # Typical magnitude of each state (default 1): the finite-difference step for d/dt of
        # derivative-causality inputs is relative to it, so a state of nanometres is not probed
        # with micrometre steps (which would cross a tension-only law's kink at zero).
        self._scales = np.ones(len(self.state_names))
        for name, value in (scales or {}).items():
            if name not in self.state_names:
                raise ValueError(f"scales: unknown state '{name}'; states are {self.state_names}")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"scales: '{name}' needs a positive magnitude, got {value}")
            self._scales[self.state_names.index(name)] = float(value)
        self._state_exprs = model.state_exprs
        self._unknowns = model.unknowns
        self.unknown_names: list[str] = [u.name for u in model.unknowns]
        self._u = np.zeros(len(self._unknowns))
        self._variable_nodes = model.variable_nodes()
        self._h_info = []
        index = {name: i for i, name in enumerate(self.state_names)}
        for unknown in self._unknowns:
            if unknown.kind == "derivative":
                _, states, timed = _dependencies(unknown.expr)
                idx = range(len(index)) if "*" in states else sorted(index[s] for s in states)
                self._h_info.append((unknown.expr, list(idx), timed))

    def _ctx(self, t: float, x: np.ndarray, u: np.ndarray) -> _Ctx:
        states = dict(zip(self.state_names, map(float, x), strict=True))
        unknowns = dict(zip(self.unknown_names, map(float, u), strict=True))
        return _Ctx(float(t), states, unknowns)

    def _rates(self, ctx: _Ctx) -> np.ndarray:
        return np.array([_evaluate(e, ctx) for e in self._state_exprs], dtype=float)

    def _h_slopes(self, t: float, x: np.ndarray) -> list[tuple[np.ndarray, float]]:
        """grad_x H and the explicit dH/dt for each derivative-causality element."""
        slopes = []
        for h, indices, timed in self._h_info:
            grad = np.zeros(len(x))
            for i in indices:
                step = _FD_STEP * max(self._scales[i], abs(x[i]))
                xp, xm = x.copy(), x.copy()
                xp[i] += step
                xm[i] -= step
                hp = _evaluate(h, self._ctx(t, xp, self._u))
                hm = _evaluate(h, self._ctx(t, xm, self._u))
                grad[i] = (hp - hm) / (xp[i] - xm[i])
            dh_dt = 0.0
            if timed:
                step = _FD_STEP * max(1.0, abs(t))
                hp = _evaluate(h, self._ctx(t + step, x, self._u))
                hm = _evaluate(h, self._ctx(t - step, x, self._u))
                dh_dt = (hp - hm) / (2.0 * step)
            slopes.append((grad, dh_dt))
        return slopes

    def _residual(self, t, x, u, slopes) -> np.ndarray:
        ctx = self._ctx(t, x, u)
        xdot = self._rates(ctx)
        r = np.empty(len(u))
        k = 0
        for i, unknown in enumerate(self._unknowns):
            if unknown.kind == "tear":
                r[i] = u[i] - _evaluate(unknown.expr, ctx)
            else:
                grad, dh_dt = slopes[k]
                r[i] = u[i] - (grad @ xdot + dh_dt)
                k += 1
        return r

    def _jacobian(self, t, x, u, slopes) -> np.ndarray:
        jac = np.empty((len(u), len(u)))
        for j in range(len(u)):
            step = _FD_STEP * max(1.0, abs(u[j]))
            up, um = u.copy(), u.copy()
            up[j] += step
            um[j] -= step
            jac[:, j] = (self._residual(t, x, up, slopes) - self._residual(t, x, um, slopes)) / (
                up[j] - um[j]
            )
        return jac

    def solve_unknowns(self, t: float, x: np.ndarray) -> np.ndarray:
        """Newton solve of the derivative-causality outputs and algebraic-loop tears."""
        if not self._unknowns:
            return self._u
        slopes = self._h_slopes(t, x)
        u = self._u.copy()  # warm start from the previous call
        for iteration in range(self._MAX_NEWTON):
            r = self._residual(t, x, u, slopes)
            if not np.all(np.isfinite(r)):
                raise FloatingPointError(f"non-finite residual of {self.unknown_names} at t={t}")
            if iteration % 4 == 0:  # chord method: refresh the Jacobian now and then
                jac = self._jacobian(t, x, u, slopes)
            try:
                du = np.linalg.solve(jac, -r)
            except np.linalg.LinAlgError as exc:
                raise CausalityError(
                    f"singular Jacobian for unknowns {self.unknown_names} at t={t}"
                ) from exc
            u = u + du
            if np.max(np.abs(du)) <= self._NEWTON_TOL * (1.0 + np.max(np.abs(u))):
                self._u = u
                return u
        raise RuntimeError(f"Newton iteration for {self.unknown_names} did not converge at t={t}")

    def rhs(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        u = self.solve_unknowns(t, x)
        return self._rates(self._ctx(t, x, u))

    def variables(self, t: float, x) -> dict[str, float]:
        """Every bond's ``e_<bond>``/``f_<bond>`` and every 1-port's ``e_<el>``/``f_<el>``."""
        x = np.asarray(x, dtype=float)
        ctx = self._ctx(t, x, self.solve_unknowns(t, x))
        return {name: _evaluate(node, ctx) for name, node in self._variable_nodes.items()}


@dataclass
class SimulationResult:
    """``t`` (array) and ``values[name]`` (array over t) for every state and variable."""

    t: np.ndarray
    values: dict[str, np.ndarray]
    state_names: list[str]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]


# --------------------------------------------------------------------------------------------
# The graph
# --------------------------------------------------------------------------------------------
class BondGraph:
    """A bond graph; build it with the element factories and :meth:`bond`."""

    def __init__(self, name: str = "bondgraph"):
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

    def _source(self, name: str, kind: str, value) -> Element:
        if not callable(value):
            try:
                ok = math.isfinite(float(value))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"source '{name}': value must be finite or callable(t)")
        return self._add(Element(name, kind, source=value))

    def Se(self, name: str, effort: float | Callable[[float], float]) -> Element:
        """Effort source; ``effort`` is a constant or ``callable(t)``."""
        return self._source(name, "Se", effort)

    def Sf(self, name: str, flow: float | Callable[[float], float]) -> Element:
        """Flow source; ``flow`` is a constant or ``callable(t)``."""
        return self._source(name, "Sf", flow)

    def _storage(self, name: str, kind: str, law, required: str) -> Element:
        if not _has_method(law, required):
            raise ValueError(f"element '{name}': a {kind} law must define {required}()")
        try:
            if callable(getattr(law, "check", None)):
                law.check()
        except ValueError as exc:
            raise ValueError(f"element '{name}': {exc}") from exc
        return self._add(Element(name, kind, law=law))

    def C(self, name: str, law) -> Element:
        """Capacitive (spring) element with a law providing ``effort(q)``."""
        return self._storage(name, "C", law, "effort")

    def I(self, name: str, law) -> Element:  # noqa: E743 - bond-graph element name
        """Inertial element with a law providing ``flow(p)``."""
        return self._storage(name, "I", law, "flow")

    def R(self, name: str, law) -> Element:
        """Resistive element with a law providing ``effort(f)`` and/or ``flow(e)``."""
        required = "effort" if _has_method(law, "effort") else "flow"
        return self._storage(name, "R", law, required)

    def TF(self, name: str, modulus: float) -> Element:
        """Transformer ``e1 = n*e2, f2 = n*f1`` (port 1 = bond in, port 2 = bond out)."""
        try:
            n = float(modulus)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"element '{name}': TF modulus must be a number") from exc
        if not math.isfinite(n) or n == 0.0:
            raise ValueError(f"element '{name}': TF modulus must be finite and non-zero, got {n}")
        return self._add(Element(name, "TF", modulus=n))

    def MTF(self, name: str, modulus: float | Callable[[float, dict], float]) -> Element:
        """Modulated transformer; ``modulus(t, s)`` with ``s`` a dict of state values."""
        if not callable(modulus):
            n = float(modulus)
            if not math.isfinite(n) or n == 0.0:
                raise ValueError(f"element '{name}': MTF modulus must be finite and non-zero")
            return self._add(Element(name, "MTF", modulus=n))
        return self._add(Element(name, "MTF", modulus=modulus))

    def zero(self, name: str) -> Element:
        """0-junction: common effort, flows sum to zero."""
        return self._add(Element(name, "0"))

    def one(self, name: str) -> Element:
        """1-junction: common flow, efforts sum to zero."""
        return self._add(Element(name, "1"))

    def _element(self, ref) -> Element:
        name = ref.name if isinstance(ref, Element) else ref
        if name not in self._elements or (
            isinstance(ref, Element) and self._elements[name] is not ref
        ):
            raise ValueError(f"element {ref!r} is not part of bond graph '{self.name}'")
        return self._elements[name]

    def bond(self, from_element, to_element, name: str | None = None) -> Bond:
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

    def displacement(self, name: str, bond) -> str:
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
        return dict(self._elements)

    @property
    def bonds(self) -> dict[str, Bond]:
        return dict(self._bonds)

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
        """Run SCAP (see module docstring) and return the :class:`CausalityReport`."""
        self.validate()
        setter: dict[str, Element | None] = {b: None for b in self._bonds}
        for el in self._elements.values():  # 1. sources
            if el.kind in _SOURCES:
                bond = el.bonds[0]
                setter[bond.name] = el if el.kind == "Se" else bond.other(el)
        self._propagate(setter)
        for el in self._storage_order(preferred_order):  # 2. storage, integral preferred
            bond = el.bonds[0]
            if setter[bond.name] is None:
                setter[bond.name] = el if el.kind == "C" else bond.other(el)
                self._propagate(setter)
        arbitrary = []
        for el in self._elements.values():  # 3. remaining resistors
            bond = el.bonds[0] if el.kind == "R" else None
            if bond is not None and setter[bond.name] is None:
                setter[bond.name] = el if _has_method(el.law, "effort") else bond.other(el)
                arbitrary.append(el.name)
                self._propagate(setter)
        arbitrary_bonds = []
        for bond in self._bonds.values():  # 4. anything left
            if setter[bond.name] is None:
                setter[bond.name] = bond.tail
                arbitrary_bonds.append(bond.name)
                self._propagate(setter)
        self._check_complete(setter)
        self._report = self._make_report(setter, arbitrary, arbitrary_bonds)
        return self._report

    def _storage_order(self, preferred_order: list[str] | None) -> list[Element]:
        storage = [el for el in self._elements.values() if el.kind in _STORAGE]
        if preferred_order is None:
            return storage
        names = {el.name for el in storage}
        for name in preferred_order:
            if name not in names:
                raise ValueError(f"preferred_order: '{name}' is not a C or I element")
        ordered = [self._elements[name] for name in dict.fromkeys(preferred_order)]
        return ordered + [el for el in storage if el.name not in preferred_order]

    def _propagate(self, setter: dict[str, Element | None]) -> None:
        changed = True
        while changed:
            changed = False
            for el in self._elements.values():
                if el.kind in _JUNCTIONS:
                    changed |= self._junction_rule(el, setter)
                elif el.kind in _TWO_PORTS:
                    changed |= self._transformer_rule(el, setter)

    @staticmethod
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

    @staticmethod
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

    def _check_complete(self, setter: dict[str, Element | None]) -> None:
        for el in self._elements.values():
            if el.kind in _JUNCTIONS:
                self._junction_rule(el, setter)
                if el.kind == "0":
                    count = sum(setter[b.name] is not el for b in el.bonds)
                else:
                    count = sum(setter[b.name] is el for b in el.bonds)
                if count != 1:
                    raise CausalityError(f"causality conflict at junction '{el.name}'")
            elif el.kind in _TWO_PORTS:
                self._transformer_rule(el, setter)

    def _make_report(self, setter, arbitrary, arbitrary_bonds) -> CausalityReport:
        integral, derivative = [], []
        for el in self._elements.values():
            if el.kind in _STORAGE:
                sets_effort = setter[el.bonds[0].name] is el
                is_integral = sets_effort if el.kind == "C" else not sets_effort
                (integral if is_integral else derivative).append(el.name)
        strokes = {}
        for bond in self._bonds.values():
            # the stroke sits next to the element that *receives* the effort
            strokes[bond.name] = "head" if setter[bond.name] is bond.tail else "tail"
        return CausalityReport(
            integral=integral,
            derivative=derivative,
            arbitrary=arbitrary,
            algebraic_loops=bool(arbitrary or arbitrary_bonds),
            strokes=strokes,
            effort_setters={b: el.name for b, el in setter.items()},
            arbitrary_bonds=arbitrary_bonds,
        )

    @property
    def causality(self) -> CausalityReport:
        """The current causal assignment (runs SCAP with defaults if needed)."""
        if self._report is None:
            self.assign_causality()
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
    def _model(self) -> _Model:
        return _Model(self, self.causality)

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

    def simulate(
        self,
        t_final: float,
        x0: dict[str, float] | None = None,
        t_eval=None,
        rtol: float = 1e-10,
        atol: float | dict[str, float] = 1e-12,
        method: str = "DOP853",
        max_step: float = np.inf,
        scales: dict[str, float] | None = None,
    ) -> SimulationResult:
        """Integrate from t=0 to ``t_final`` with ``scipy.integrate.solve_ivp``.

        ``atol`` is one absolute tolerance for every state, or a dict giving some states their
        own (the rest keep 1e-12): a state that is small in its units (a stiff spring's
        displacement of nanometres) needs an absolute tolerance scaled to it, or the solver
        accepts errors as large as the state itself.
        """
        system = self.compile(scales)
        x_start = self._state_vector(system, x0 or {}, "x0", 0.0)
        if isinstance(atol, dict):
            atol = self._state_vector(system, atol, "atol", 1e-12)
        sol = solve_ivp(
            system.rhs,
            (0.0, float(t_final)),
            x_start,
            method=method,
            t_eval=t_eval,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
        if not sol.success:
            raise RuntimeError(f"integration of '{self.name}' failed: {sol.message}")
        if not np.all(np.isfinite(sol.y)):
            raise RuntimeError(f"integration of '{self.name}' produced non-finite states")
        values: dict[str, list[float]] = {
            name: list(row) for name, row in zip(system.state_names, sol.y, strict=True)
        }
        samples = [system.variables(t, sol.y[:, k]) for k, t in enumerate(sol.t)]
        for key in samples[0] if samples else []:
            if key not in values:
                values[key] = [s[key] for s in samples]
        arrays = {k: np.asarray(v, dtype=float) for k, v in values.items()}
        for key, arr in arrays.items():
            if not np.all(np.isfinite(arr)):
                raise RuntimeError(f"simulation of '{self.name}' produced non-finite '{key}'")
        return SimulationResult(t=sol.t, values=arrays, state_names=system.state_names)

    @staticmethod
    def _state_vector(system, values: dict[str, float], what: str, default: float) -> np.ndarray:
        vector = np.full(len(system.state_names), default)
        for name, value in values.items():
            if name not in system.state_names:
                raise ValueError(f"{what}: unknown state '{name}'; states are {system.state_names}")
            vector[system.state_names.index(name)] = float(value)
        return vector
