"""Symbolic state equations of a causal bond graph: the expression trees in sympy, and the
elimination of the unknowns the numeric engine solves at every right-hand-side call.

The trees' leaves are symbols (states, time, unknowns), parameter symbols bound at run time (so a
sweep over the numbers reuses one derivation and its code), and the laws' and callables'
symbolic forms (``sympy_law``, :class:`~.elements.Symbolic`), else a trace, else an opaque
function whose partial derivatives are central differences: the numeric fallback, for that part
only, listed by :meth:`~.codegen.CompiledGraph.equations`. Derivative-causality outputs
(``dH/dt`` with an exact ``sympy.diff`` gradient) and algebraic-loop tears are solved together by
LU when linear in the unknowns, else by Newton with their symbolic Jacobian in the generated code.
The docs' bond-graph page gives the leaves, the elimination and what stays numeric.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import numpy as np
import sympy as sp

from mtc_mujoco.bondgraph.causality import CausalityReport, GraphLike
from mtc_mujoco.bondgraph.elements import _FD_STEP, _STORAGE, Element, _has_method
from mtc_mujoco.bondgraph.equations import (
    Model,
    _Ctx,
    _evaluate,
    _LawCall,
    _Modulated,
    _Node,
    _SourceValue,
    _StateRef,
    _Sum,
    _UnknownRef,
)

# A law's symbolic methods, ((method, expression of _ARG), ...), and an element's leaf form:
# that, or one expression (a source's value, a transformer's modulus).
LawForm: TypeAlias = "tuple[tuple[str, sp.Expr], ...]"
Form: TypeAlias = "sp.Expr | LawForm"

T = sp.Symbol("t", real=True)
_ARG = sp.Symbol("_arg", real=True)  # placeholder argument of a law's symbolic method
_HOOK_FORMS: dict[tuple[type, str, tuple[str, ...]], LawForm] = {}  # -> method forms


# --------------------------------------------------------------------------------------------
# Opaque functions (the numeric fallback)
# --------------------------------------------------------------------------------------------
_OPAQUE: dict[tuple[str, int], type] = {}


def _opaque_class(name: str, nargs: int) -> type:
    """One sympy function class per name, so equal problems compare equal across graphs;
    ``d<i>__<name>`` is its partial derivative in argument ``i`` (central differences)."""
    key = (name, nargs)
    if key not in _OPAQUE:

        def fdiff(self: sp.Function, argindex: int = 1) -> sp.Expr:
            if "__" in self.func.__name__:
                raise NotImplementedError(f"second derivative of opaque {self.func.__name__}")
            return _opaque_class(f"d{argindex - 1}__{name}", nargs)(*self.args)

        _OPAQUE[key] = type(name, (sp.Function,), {"nargs": nargs, "fdiff": fdiff})
    return _OPAQUE[key]


def _fd_partial(impl: Callable[..., Any], index: int, scale: float) -> Callable[..., Any]:
    """Central difference of ``impl`` in argument ``index``, step relative to ``scale``."""

    def partial(*args: Any) -> Any:  # floats or arrays, as the generated code passes them
        a = args[index]
        step = _FD_STEP * np.maximum(scale, np.abs(a))
        up, down = list(args), list(args)
        up[index], down[index] = a + step, a - step
        return (impl(*up) - impl(*down)) / ((a + step) - (a - step))

    return partial


def _trace(function: Callable[..., Any], *args: Any) -> sp.Expr | None:
    """The sympy expression of ``function(*args)`` when it computes symbolically, else None."""
    try:
        out = function(*args)
    except Exception:  # noqa: BLE001 - any failure only means: not traceable
        return None
    if isinstance(out, sp.Expr) and not out.has(sp.nan, sp.zoo):
        return out
    return None


# --------------------------------------------------------------------------------------------
# Leaves: parameters, laws, sources, moduli
# --------------------------------------------------------------------------------------------
class Leaves:
    """The symbolic form of every element's numbers, law and callables for one graph.

    ``params`` maps parameter symbol names to values, ``functions`` opaque names to their
    Python implementations, ``fallbacks`` says what stays numeric; ``signature()`` is the part
    of the structural cache key that the leaves contribute.
    """

    def __init__(
        self, graph: GraphLike, state_names: list[str], scales: dict[str, float] | None
    ) -> None:
        self.state_syms = {n: sp.Symbol(n, real=True) for n in state_names}
        self.scales = scales or {}
        self.params: dict[str, float] = {}
        self.functions: dict[str, Callable[..., Any]] = {}
        self.fallbacks: dict[str, str] = {}  # opaque function name -> why it is numeric
        self.forms: dict[str, Form] = {}  # element name -> its leaf expression(s)
        for el in graph.elements.values():
            form = self._form(el)
            if form is not None:
                self.forms[el.name] = form

    # -- bookkeeping ------------------------------------------------------------------------
    def param(self, name: str, value: float) -> sp.Symbol:
        """Bind parameter ``name`` to ``value``; returns its symbol (ValueError if rebound)."""
        if name in self.params and self.params[name] != float(value):
            raise ValueError(f"parameter '{name}' is bound twice with different values")
        self.params[name] = float(value)
        return sp.Symbol(name, real=True)

    def bind(self, values: dict[str, float]) -> dict[str, sp.Symbol]:
        """Bind every name -> value of ``values``; returns name -> symbol."""
        return {k: self.param(k, v) for k, v in values.items()}

    def opaque(
        self,
        name: str,
        impl: Callable[..., Any],
        args: list[sp.Expr],
        why: str,
        scales: dict[int, float] | None = None,
        partials: dict[int, Callable[..., Any]] | None = None,
    ) -> sp.Expr:
        """An opaque sympy function ``name`` of ``args``, evaluated by ``impl`` with
        central-difference partials (steps scaled by ``scales``) where ``partials`` gives no
        exact one; ``why`` records why it stays numeric."""
        self.functions[name] = impl
        for i in range(len(args)):
            exact = (partials or {}).get(i)
            self.functions[f"d{i}__{name}"] = exact if exact is not None else _fd_partial(
                impl, i, (scales or {}).get(i, 1.0))
        self.fallbacks[name] = why
        return _opaque_class(name, len(args))(*args)

    def signature(self) -> tuple:
        """The leaves' part of the structural cache key: the sorted element forms."""
        return tuple(sorted(self.forms.items()))

    # -- per element ------------------------------------------------------------------------
    def _form(self, el: Element) -> Form | None:
        if el.kind in ("Se", "Sf"):
            return self._source(el)
        if el.kind in ("TF", "MTF"):
            return self._modulus(el)
        if el.kind in _STORAGE or el.kind == "R":
            return self._law(el)
        return None

    def _source(self, el: Element) -> sp.Expr:
        if el.symbolic is not None:
            return sp.sympify(el.symbolic.expr(T, self.bind(el.symbolic.params)))
        if not callable(el.source):  # a constant: its value at any time
            return self.param(el.name, el.source_value(0.0))
        traced = _trace(el.source, T)
        if traced is not None:
            return traced
        if el.rate is not None:
            return self.opaque(el.name, el.source, [T], f"{el.name}(t): opaque Python callable"
                               " (its time derivative, where needed, the given rate)",
                               partials={0: el.rate})
        return self.opaque(el.name, el.source, [T], f"{el.name}(t): opaque Python callable"
                           " (its time derivative, where needed, by central differences)")

    def _modulus(self, el: Element) -> sp.Expr:
        if not callable(el.modulus):  # a constant: its value at any time and state
            return self.param(f"n_{el.name}", el.modulus_value(0.0, {}))
        states = dict(self.state_syms)
        if el.symbolic is not None:
            return sp.sympify(el.symbolic.expr(T, states, self.bind(el.symbolic.params)))
        traced = _trace(el.modulus, T, states)
        if traced is not None:
            return traced
        names, modulus = list(states), el.modulus

        def impl(t: Any, *x: Any) -> Any:  # floats or arrays, as the generated code passes them
            return modulus(t, dict(zip(names, x, strict=True)))

        scales = {i + 1: self.scales.get(n, 1.0) for i, n in enumerate(names)}
        return self.opaque(f"n_{el.name}", impl, [T, *states.values()],
                           f"{el.name}.n(t, x): opaque Python callable (its partial derivatives,"
                           " where needed, by central differences)", scales)

    def _law(self, el: Element) -> LawForm:
        """((method, expression of _ARG), ...) for every law method the element may call."""
        law = el.law
        hook = getattr(law, "sympy_law", None)
        out: list[tuple[str, sp.Expr]] = []
        if callable(hook):
            values, methods = hook(el.name)
            p = self.bind(values)
            # A hook's expressions depend on the law's numbers only through `values` (its
            # contract), so they are built once per law type, element and parameter names.
            key = (type(law), el.name, tuple(sorted(values)))
            if key not in _HOOK_FORMS:
                _HOOK_FORMS[key] = tuple(
                    (m, sp.sympify(f(_ARG, p))) for m, f in sorted(methods.items())
                )
            out = list(_HOOK_FORMS[key])
        known = {m for m, _ in out}
        for method in ("effort", "flow", "displacement", "momentum"):
            if method in known or not _has_method(law, method):
                continue
            traced = _trace(getattr(law, method), _ARG)
            if traced is not None:
                out.append((method, traced))
            else:  # opaque (listed as a fallback only if the equations call it)
                why = (f"{el.name}.{method}(): opaque law (its derivative, where needed, by "
                       "central differences)")
                out.append((method, self.opaque(f"{el.name}_{method}", getattr(law, method),
                                                [_ARG], why)))
        return tuple(out)

    def law_call(self, el: Element, method: str, arg: sp.Expr) -> sp.Expr:
        """The symbolic law ``method`` of element ``el`` applied to the expression ``arg``."""
        return dict(self.forms[el.name])[method].xreplace({_ARG: arg})


# --------------------------------------------------------------------------------------------
# Expression trees -> sympy
# --------------------------------------------------------------------------------------------
class Converter:
    """Converts the numeric engine's expression trees (DAGs, memoised) to sympy."""

    def __init__(self, model: Model, leaves: Leaves):
        self.model, self.leaves = model, leaves
        self._memo: dict[int, sp.Expr] = {}
        self._generic = 0

    def __call__(self, node: _Node) -> sp.Expr:
        """The sympy expression of the expression-tree ``node`` (memoised by identity)."""
        key = id(node)
        if key not in self._memo:
            self._memo[key] = self._convert(node)
        return self._memo[key]

    def _convert(self, node: _Node) -> sp.Expr:
        if isinstance(node, _StateRef):
            return self.leaves.state_syms[node.name]
        if isinstance(node, _UnknownRef):
            return sp.Symbol(node.name, real=True)
        if isinstance(node, _Sum):
            return sp.Add(*[_number(c) * self(n) for c, n in node.terms])
        if isinstance(node, _SourceValue):
            return self.leaves.forms[node.element.name]
        if isinstance(node, _LawCall):
            return self.leaves.law_call(node.element, node.method, self(node.children[0]))
        if isinstance(node, _Modulated):
            n = self.leaves.forms[node.element.name]
            arg = self(node.children[0])
            return arg / n if node.divide else n * arg
        return self._generic_node(node)

    def bind_generic(self) -> None:
        """Bind the opaque functions of unknown node kinds without converting (a cache hit):
        the same walk, in the same order, as the conversion, so the names match."""
        seen: set[int] = set()

        def visit(node: _Node) -> None:
            if id(node) in seen:
                return
            seen.add(id(node))
            if isinstance(node, (_Sum, _LawCall, _Modulated)):
                for child in node.children:
                    visit(child)
            elif not isinstance(node, (_StateRef, _UnknownRef, _SourceValue)):
                self._memo[id(node)] = self._generic_node(node)

        for node in _walk_order(self.model):
            visit(node)

    def _generic_node(self, node: _Node) -> sp.Expr:
        """A node kind unknown here: an opaque function evaluated by its own ``compute``."""
        states = list(self.leaves.state_syms)
        unknowns = [u.name for u in self.model.unknowns]

        def impl(t: float, *values: float) -> float:
            ctx = _Ctx(float(t), dict(zip(states, map(float, values[: len(states)]),
                                          strict=True)),
                       dict(zip(unknowns, map(float, values[len(states):]), strict=True)))
            return _evaluate(node, ctx)

        self._generic += 1
        args = [T, *self.leaves.state_syms.values(), *(sp.Symbol(u, real=True) for u in unknowns)]
        scales = {i + 1: self.leaves.scales.get(n, 1.0) for i, n in enumerate(states)}
        return self.leaves.opaque(f"node{self._generic}_{type(node).__name__.strip('_')}", impl,
                                  args, f"{type(node).__name__} node: no symbolic form, evaluated"
                                  " by the numeric engine's tree walk", scales)


def _walk_order(model: Model) -> list[_Node]:
    """The roots in the order :func:`derive` converts them."""
    return [*model.state_exprs, *(u.expr for u in model.unknowns),
            *model.variable_nodes().values()]


def _number(c: float) -> sp.Expr:
    return sp.Integer(int(c)) if float(c).is_integer() else sp.Float(c)


def structure_key(graph: GraphLike, report: CausalityReport) -> tuple:
    """Topology, causal assignment and element kinds/law types: with the leaves' signature,
    everything the symbolic problem depends on (numbers excluded)."""
    elements = tuple(
        (el.name, el.kind, type(el.law).__qualname__ if el.law is not None else None)
        for el in graph.elements.values()
    )
    bonds = tuple((b.name, b.tail.name, b.head.name) for b in graph.bonds.values())
    displacements = tuple((n, b.name) for n, b in graph.displacements.items())
    causality = (
        tuple(sorted(report.effort_setters.items())),
        tuple(report.integral),
        tuple(report.derivative),
        tuple(report.arbitrary),
        tuple(report.arbitrary_bonds),
    )
    return elements, bonds, displacements, causality


# --------------------------------------------------------------------------------------------
# Elimination of the unknowns
# --------------------------------------------------------------------------------------------
@dataclass
class Derivation:
    """The state equations of one graph structure, with the unknowns eliminated where possible.

    ``rates`` (in t, x and the unknowns), ``solved`` (unknown -> explicit expression of t, x),
    ``implicit`` / ``residuals`` / ``jacobian`` for the unknowns left to Newton, ``variables``
    every reported effort and flow; ``seconds`` the time the elimination took.
    """

    state_names: list[str]
    state_syms: list[sp.Symbol]
    rates: list[sp.Expr]
    solved: dict[sp.Symbol, sp.Expr]
    implicit: list[sp.Symbol]
    residuals: list[sp.Expr]
    jacobian: sp.Matrix | None
    variables: dict[str, sp.Expr]
    seconds: float
    sources: dict = field(default_factory=dict)  # generated code per purpose


def derive(model: Model, converter: Converter) -> Derivation:
    """Convert ``model``'s trees and eliminate its unknowns (see the module docstring)."""
    start = time.perf_counter()
    state_syms = [converter.leaves.state_syms[n] for n in model.state_names]
    rates = [converter(e) for e in model.state_exprs]
    # The unknowns' expressions live in their own dict: the model's _Unknown records stay as
    # the numeric engine made them.  (Same order as _walk_order.)
    unknown_exprs = {u.name: converter(u.expr) for u in model.unknowns}
    variables = {k: converter(n) for k, n in model.variable_nodes().items()}
    usyms = [sp.Symbol(u.name, real=True) for u in model.unknowns]
    residuals = []
    for u, us in zip(model.unknowns, usyms, strict=True):
        expr = unknown_exprs[u.name]
        if u.kind == "tear":
            residuals.append(us - expr)
        else:  # derivative causality: u = dH/dt along the motion
            dh = sp.diff(expr, T) + sum(
                sp.diff(expr, x) * r for x, r in zip(state_syms, rates, strict=True)
            )
            residuals.append(us - dh)
    solved: dict[sp.Symbol, sp.Expr] = {}
    implicit, left, jac = [], [], None
    if usyms:
        r = sp.Matrix(residuals)
        a = r.jacobian(usyms)
        in_kinks = any(f.has(*usyms) for f in r.atoms(sp.Piecewise))
        if not (a.free_symbols & set(usyms)) and not in_kinks:
            b = -r.xreplace({u: 0 for u in usyms})
            solution = a.applyfunc(sp.cancel).LUsolve(b)
            solved = dict(zip(usyms, solution, strict=True))
        else:  # nonlinear in the unknowns: Newton on the symbolic Jacobian (numeric fallback)
            implicit, left, jac = usyms, residuals, a
    return Derivation(list(model.state_names), state_syms, rates, solved, implicit, left, jac,
                      variables, time.perf_counter() - start)


def tidy(e: sp.Expr) -> sp.Expr:
    """A printable form: piecewise folded, each branch's rational function cancelled."""
    e = sp.piecewise_fold(e)
    if isinstance(e, sp.Piecewise):
        return sp.Piecewise(*[(sp.factor_terms(sp.cancel(a)), c) for a, c in e.args])
    return sp.factor_terms(sp.cancel(e))
