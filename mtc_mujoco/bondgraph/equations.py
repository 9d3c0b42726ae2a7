"""Equations: expression trees for every effort and flow under a causal assignment, and the
unknowns (derivative causality, algebraic loops) that the numerical system solves per step."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from mtc_mujoco.bondgraph.causality import CausalityReport, GraphLike
from mtc_mujoco.bondgraph.elements import (
    _ONE_PORTS,
    _TWO_PORTS,
    Bond,
    CausalityError,
    Element,
    _has_method,
    _port_sign,
)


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
        self.modulated = element.modulated  # an MR's law also reads (t, states)
        self.time_dependent = element.modulated

    def compute(self, ctx: _Ctx) -> float:
        value = _evaluate(self.children[0], ctx)
        if self.modulated:
            return float(self._function(value, ctx.t, ctx.states))
        return float(self._function(value))

    def render(self) -> str:
        extra = ", t, x" if self.modulated else ""
        return f"{self.element.name}.{self.method}({self.children[0].render()}{extra})"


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
        else:  # a constant modulus (the same at any time and state)
            n = f"{self.element.modulus_value(0.0, {}):g}"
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
    if isinstance(node, _LawCall) and node.modulated:
        states.update(["*"])  # so may an MR's law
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


class Model:
    """Expression trees of every bond variable for one causal assignment."""

    def __init__(self, graph: GraphLike, report: CausalityReport):
        self.graph = graph
        self.report = report
        # The graph's tables, read once (its properties are copies).
        self._elements = graph.elements
        self._bonds = graph.bonds
        self._displacements = graph.displacements
        self.setter = {b: self._elements[report.effort_setters[b]] for b in self._bonds}
        self._memo: dict[tuple[str, str], _Node] = {}
        self._building: set[tuple[str, str]] = set()
        self.tears: dict[tuple[str, str], str] = self._tear_variables()
        self.state_names, self.state_exprs = self._states()
        self.unknowns = self._unknowns()

    # -- bookkeeping ------------------------------------------------------------------------
    def _tear_variables(self) -> dict[tuple[str, str], str]:
        tears = {}
        for name in self.report.arbitrary:
            element = self._elements[name]
            bond = element.bonds[0]
            # the tear is the R's *input*: flow if the R sets the effort, effort otherwise
            kind = "f" if self.setter[bond.name] is element else "e"
            tears[(kind, bond.name)] = f"{kind}_{bond.name}"
        for bond_name in self.report.arbitrary_bonds:
            tears[("e", bond_name)] = f"e_{bond_name}"
        return tears

    def _states(self) -> tuple[list[str], list[_Node]]:
        names, exprs = [], []
        for element in self._elements.values():
            if element.name not in self.report.integral:
                continue
            bond = element.bonds[0]
            if element.kind == "C":
                names.append(f"q_{element.name}")
                exprs.append(_signed(_port_sign(element, bond), self.flow(bond)))
            else:
                names.append(f"p_{element.name}")
                exprs.append(self.effort(bond))
        for name, bond in self._displacements.items():
            names.append(name)
            exprs.append(self.flow(bond))
        if len(set(names)) != len(names):
            raise ValueError(f"state names collide: {names}")
        return names, exprs

    def _unknowns(self) -> list[_Unknown]:
        unknowns = []
        for (kind, bond_name), name in self.tears.items():
            bond = self._bonds[bond_name]
            expr = self._build(kind, bond)
            owner = next(
                (e.name for e in (bond.head, bond.tail) if e.name in self.report.arbitrary),
                bond_name,
            )
            desc = f"algebraic loop broken at the input of {owner}"
            unknowns.append(_Unknown(name, "tear", expr, owner, desc))
        for element_name in self.report.derivative:
            element = self._elements[element_name]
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
        """Expression node of the effort on ``bond`` (memoised; a torn bond gives its unknown)."""
        return self._variable("e", bond)

    def flow(self, bond: Bond) -> _Node:
        """Expression node of the flow on ``bond`` (memoised; a torn bond gives its unknown)."""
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
        """Expression nodes of every reported variable: e_/f_ of each bond and one-port, and the
        q_/p_ of storage elements in derivative causality, keyed by variable name."""
        nodes: dict[str, _Node] = {}
        for bond in self._bonds.values():
            nodes[f"e_{bond.name}"] = self.effort(bond)
            nodes[f"f_{bond.name}"] = self.flow(bond)
        for el in self._elements.values():
            if el.kind in _ONE_PORTS:
                bond = el.bonds[0]
                nodes[f"e_{el.name}"] = self.effort(bond)
                nodes[f"f_{el.name}"] = _signed(_port_sign(el, bond), self.flow(bond))
        for unknown in self.unknowns:
            if unknown.kind == "derivative":
                el = self._elements[unknown.element]
                nodes[f"{'p' if el.kind == 'I' else 'q'}_{el.name}"] = unknown.expr
        return nodes

    def check_laws(self) -> None:
        """Each law must provide the methods its causality needs."""
        for el in self._elements.values():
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
        """Refuse derivative-causality unknowns that depend on other unknowns (higher index)."""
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
