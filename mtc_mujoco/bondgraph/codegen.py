"""Generated numeric code for a causal bond graph: ``compile_graph(graph) -> CompiledGraph``.

The state equations are derived once per graph *structure* (:mod:`.symbolic`: trees to sympy,
derivative-causality and algebraic-loop unknowns eliminated) and turned into plain Python:

* ``rhs(t, x)``: the right-hand side with ``math`` on floats (scalar, for ``solve_ivp``);
* ``outputs(t, X)``: every bond's effort and flow and every one-port's ``e_<el>``/``f_<el>`` with
  numpy over all samples at once (``X`` is n_states x n_samples);
* ``evaluator(names)``: the same for a few variables (e.g. solver events).

Common sub-expressions are shared (``sympy.cse``).  The derivation and generated source are cached
on a structural key (topology, causal assignment, element kinds and law types, and the symbolic
forms of the leaves with their numbers as parameter symbols), so building the same graph again
with other numbers costs the tree walk for the checks and an ``exec`` of cached code.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable, Sequence
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt
import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter

from mtc_mujoco.bondgraph.causality import GraphLike
from mtc_mujoco.bondgraph.equations import Model
from mtc_mujoco.bondgraph.symbolic import (
    Converter,
    Derivation,
    Leaves,
    derive,
    structure_key,
    tidy,
)

_CACHE_SIZE = 64  # graph structures kept (a sweep over numbers needs one)
_CACHE: OrderedDict[tuple, Derivation] = OrderedDict()
_STATS = {"hits": 0, "misses": 0}
_NEWTON_TOL, _MAX_NEWTON = 1e-12, 50


class CacheInfo(TypedDict):
    """The derivation cache's size and counts (`cache_info`)."""

    structures: int
    hits: int
    misses: int


def cache_info() -> CacheInfo:
    """``{"structures": n, "hits": h, "misses": m}`` of the derivation cache."""
    return {"structures": len(_CACHE), "hits": _STATS["hits"], "misses": _STATS["misses"]}


def clear_cache() -> None:
    """Forget every cached derivation (the next compile derives again)."""
    _CACHE.clear()
    _STATS.update(hits=0, misses=0)


# --------------------------------------------------------------------------------------------
# Printers
# --------------------------------------------------------------------------------------------
class _ScalarPrinter(PythonCodePrinter):
    def _print_Heaviside(self, expr: sp.Heaviside) -> str:
        x = self._print(expr.args[0])
        return f"(1.0 if {x} > 0 else (0.0 if {x} < 0 else 0.5))"


class _ArrayPrinter(NumPyPrinter):
    def _print_Max(self, expr: sp.Max) -> str:
        out = self._print(expr.args[0])
        for a in expr.args[1:]:
            out = f"numpy.maximum({out}, {self._print(a)})"
        return out

    def _print_Min(self, expr: sp.Min) -> str:
        out = self._print(expr.args[0])
        for a in expr.args[1:]:
            out = f"numpy.minimum({out}, {self._print(a)})"
        return out

    def _print_Piecewise(self, expr: sp.Piecewise) -> str:
        # nested numpy.where: fine on scalars and arrays
        pieces = list(expr.args)
        out = "numpy.nan"
        if pieces[-1].cond == True:  # noqa: E712 - sympy's true, not Python's
            out = self._print(pieces.pop().expr)
        for e, c in reversed(pieces):
            out = f"numpy.where({self._print(c)}, {self._print(e)}, {out})"
        return out


def _printer(scalar: bool) -> _ScalarPrinter | _ArrayPrinter:
    settings = {"allow_unknown_functions": True, "fully_qualified_modules": True}
    return _ScalarPrinter(settings) if scalar else _ArrayPrinter(settings)


def _unpack(names: list, what: str) -> str:
    return f"    {', '.join(str(n) for n in names)}{',' if len(names) == 1 else ''} = {what}"


def _codegen(d: Derivation, names: list[str] | None, scalar: bool) -> str:
    """Source of ``f(t, x)``: the rates (``names`` None: a list) or the named variables (a
    dict), with the solved unknowns substituted; ``x`` is a numpy array (scalar code) or a
    sequence of arrays over the samples."""
    printer = _printer(scalar)
    exprs = d.rates if names is None else [d.variables[n] for n in names]
    lines = ["def f(t, x):"]
    if scalar:
        lines.append("    t = float(t)")
    if d.state_syms:
        # Python floats: arithmetic on them is several times faster than on numpy scalars
        floats = "x.tolist() if type(x) is _ndarray else [float(v) for v in x]"
        lines.append(_unpack(d.state_syms, f"({floats})" if scalar else "x"))
    if d.implicit:  # the Newton fallback: its unknowns first (functions of t, x only)
        lines.append(_unpack(d.implicit, "_newton(t, x)"))
    # The solved unknowns substituted, one cse over everything: each common sub-expression
    # (a sine, a line's length, an eliminated unknown) is computed once per call.
    exprs = [e.xreplace(d.solved) for e in exprs] if d.solved else list(exprs)
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_c"), order="none")
    for sym, value in replacements:
        lines.append(f"    {sym} = {printer.doprint(value)}")
    outs = [printer.doprint(v) for v in reduced]
    if names is None:
        lines.append(f"    return [{', '.join(outs)}]")
    else:
        items = ", ".join(f"{n!r}: {o}" for n, o in zip(names, outs, strict=True))
        lines.append(f"    return {{{items}}}")
    source = "\n".join(lines) + "\n"
    return _newton_source(d, printer) + source if d.implicit else source


def _newton_source(d: Derivation, printer: _ScalarPrinter | _ArrayPrinter) -> str:
    """``_residual(t, x, u)`` and ``_jac(t, x, u)`` (row-major) of the implicit unknowns."""
    # Called only for implicit unknowns, and `derive` sets their Jacobian with them.
    assert d.jacobian is not None, "implicit unknowns without their Jacobian"
    src = []
    for fname, exprs in (("_residual", d.residuals), ("_jac", list(d.jacobian))):
        src.append(f"def {fname}(t, x, u):")
        if d.state_syms:
            src.append(_unpack(d.state_syms, "x"))
        src.append(_unpack(d.implicit, "u"))
        src.append(f"    return [{', '.join(printer.doprint(e) for e in exprs)}]")
    return "\n".join(src) + "\n"


def _vectorised(impl: Callable[..., Any]) -> Callable[..., Any]:
    """``impl`` on arrays if it works elementwise, else a loop over the elements."""
    loop = np.vectorize(impl, otypes=[float])

    def call(*args: Any) -> Any:  # floats or arrays, as the generated code passes them
        if all(np.ndim(a) == 0 for a in args):
            return impl(*args)
        try:
            out = np.asarray(impl(*args), dtype=float)
            if out.shape == np.broadcast(*args).shape:
                return out
        except (TypeError, ValueError):
            pass
        return loop(*args)

    return call


class _Newton:
    """Newton on the implicit unknowns with their symbolic Jacobian, on scalars (warm-started
    from the previous call) or on arrays of samples."""

    def __init__(self, ns: dict[str, Any], n: int) -> None:
        self.ns, self.n = ns, n
        self.guess = np.zeros(n)

    def __call__(
        self, t: float | np.ndarray, x: Sequence[float | np.ndarray]
    ) -> tuple[np.ndarray, ...]:
        residual, jacobian = self.ns["_residual"], self.ns["_jac"]
        shape = np.broadcast(t, *x).shape
        u = np.broadcast_to(self.guess.reshape((self.n,) + (1,) * len(shape)),
                            (self.n, *shape)).copy()
        for _ in range(_MAX_NEWTON):
            r = np.array(np.broadcast_arrays(*residual(t, x, list(u)), np.empty(shape))[:-1])
            j = np.array(np.broadcast_arrays(*jacobian(t, x, list(u)), np.empty(shape))[:-1])
            r = np.moveaxis(r, 0, -1)[..., None]
            j = np.moveaxis(j.reshape(self.n, self.n, *shape), (0, 1), (-2, -1))
            du = np.moveaxis(np.linalg.solve(j, -r)[..., 0], -1, 0)
            u = u + du
            if not np.all(np.isfinite(u)):
                raise FloatingPointError(f"non-finite implicit unknowns at t={t}")
            if np.max(np.abs(du)) <= _NEWTON_TOL * (1.0 + np.max(np.abs(u))):
                if not shape:
                    self.guess = u.copy()
                return tuple(u)
        raise RuntimeError(f"Newton on the implicit unknowns did not converge at t={t}")


# --------------------------------------------------------------------------------------------
# The compiled graph
# --------------------------------------------------------------------------------------------
class CompiledGraph:
    """Generated ``rhs``/``outputs`` of a causal bond graph and its symbolic state equations.

    ``state_names`` (the order of ``x``), ``params`` (parameter symbol -> value), ``fallbacks``
    (what stays numeric, in words), ``cached`` (the derivation came from the cache) and
    ``compile_s`` (seconds this compile took: derivation and code on a miss, checks, leaves and
    ``exec`` on a hit).
    """

    compile_s = 0.0

    def __init__(
        self, graph: GraphLike, derivation: Derivation, leaves: Leaves, cached: bool
    ) -> None:
        self.name = graph.name
        self.derivation = derivation
        self.state_names = list(derivation.state_names)
        self.params = dict(leaves.params)
        self.cached = cached
        self._functions = dict(leaves.functions)
        self.fallbacks = _used_fallbacks(derivation, leaves)
        if derivation.implicit:
            self.fallbacks.append(
                f"unknowns {', '.join(str(u) for u in derivation.implicit)}: nonlinear in "
                "themselves, solved by Newton (symbolic Jacobian) at each call")
        self._evaluators: dict[tuple[tuple[str, ...], bool], Callable[..., Any]] = {}
        self.rhs = self._function("rhs", None, scalar=True)
        self._outputs = self._function("outputs", list(derivation.variables), scalar=False)

    def _function(
        self, purpose: str, names: list[str] | None, scalar: bool
    ) -> Callable[..., Any]:
        d = self.derivation
        key = (purpose, None if names is None else tuple(names), scalar)
        if key not in d.sources:  # generated once per structure, exec'd once per graph
            src = _codegen(d, names, scalar)
            d.sources[key] = (src, compile(src, f"<bond graph {purpose}>", "exec"))
        ns: dict[str, Any] = {"math": math, "numpy": np, "_ndarray": np.ndarray, **self.params}
        for name, impl in self._functions.items():
            ns[name] = impl if scalar else _vectorised(impl)
        if d.implicit:
            ns["_newton"] = _Newton(ns, len(d.implicit))
        exec(d.sources[key][1], ns)  # noqa: S102 - our own generated source
        return ns["f"]

    def source(self, purpose: str = "rhs") -> str:
        """The generated Python source of ``rhs``, ``outputs`` or an ``evaluator``."""
        for key, value in self.derivation.sources.items():
            if isinstance(key, tuple) and key[0] == purpose:
                return value[0]
        raise KeyError(f"no generated source for '{purpose}'")

    def evaluator(self, names: list[str], scalar: bool = True) -> Callable[..., Any]:
        """A generated ``(t, x) -> {name: value}`` for a few variables (e.g. solver events)."""
        unknown = [n for n in names if n not in self.derivation.variables]
        if unknown:
            raise ValueError(f"unknown variables {unknown}; see outputs() for the names")
        key = (tuple(names), scalar)
        if key not in self._evaluators:
            self._evaluators[key] = self._function("evaluator", list(names), scalar)
        return self._evaluators[key]

    def outputs(self, t: npt.ArrayLike, states: npt.ArrayLike) -> dict[str, np.ndarray]:
        """Every variable over all samples at once; ``states`` is n_states x n_samples."""
        t = np.asarray(t, dtype=float)
        values = self._outputs(t, tuple(np.asarray(states, dtype=float)))
        return {k: np.broadcast_to(np.asarray(v, dtype=float), t.shape).copy()
                for k, v in values.items()}

    def variables(self, t: float, x: Iterable[float]) -> dict[str, float]:
        """Every variable at one instant (as :meth:`CompiledSystem.variables`)."""
        values = self._outputs(float(t), tuple(float(v) for v in x))
        return {k: float(v) for k, v in values.items()}

    # -- printing ---------------------------------------------------------------------------
    def explicit_rates(self, simplify: bool = True) -> list[sp.Expr]:
        """The state equations with the solved unknowns substituted."""
        d = self.derivation
        out = [r.xreplace(d.solved) for r in d.rates]
        return [tidy(e) for e in out] if simplify else out

    def equations(self) -> str:
        """The symbolic state equations, eliminated unknowns, parameters and fallbacks."""
        d = self.derivation
        lines = [f"bond graph '{self.name}' (symbolic): states {', '.join(self.state_names)}"]
        for name, rate in zip(self.state_names, self.explicit_rates(), strict=True):
            lines.append(f"d({name})/dt = {rate}")
        if d.solved:
            lines.append("eliminated unknowns (derivative causality, algebraic loops):")
            lines += [f"  {u} = {tidy(s)}" for u, s in d.solved.items()]
        if d.implicit:
            lines.append("implicit unknowns (Newton with the symbolic Jacobian at each call):")
            lines += [f"  0 = {r}" for r in d.residuals]
        lines.append("parameters: " + ", ".join(f"{k} = {v:g}" for k, v in self.params.items()))
        lines.append("numeric fallbacks: " + ("; ".join(self.fallbacks) or "none"))
        return "\n".join(lines)

    def latex(self) -> str:
        """The state equations as a LaTeX ``aligned`` block."""
        rows = [rf"\frac{{d {sp.latex(s)}}}{{dt}} &= {sp.latex(r)}"
                for s, r in zip(self.derivation.state_syms, self.explicit_rates(), strict=True)]
        return "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"


def _used_fallbacks(d: Derivation, leaves: Leaves) -> list[str]:
    """The fallbacks whose opaque functions the equations really call."""
    if "functions used" not in d.sources:  # once per structure
        exprs = [*d.rates, *d.solved.values(), *d.residuals, *d.variables.values()]
        d.sources["functions used"] = {type(f).__name__ for e in exprs
                                       for f in e.atoms(sp.Function)}
    used = d.sources["functions used"]
    out = []
    for name, why in leaves.fallbacks.items():
        partials = sorted(n.split("__")[0] for n in used if n.endswith(f"__{name}"))
        if name in used or partials:
            out.append(why + (f"; partials {', '.join(partials)} used" if partials else ""))
    return out


def compile_graph(graph: GraphLike, scales: dict[str, float] | None = None) -> CompiledGraph:
    """Symbolic state equations of ``graph``'s causal assignment and their generated code.

    ``scales``: typical magnitudes of states (default 1), the relative steps of the central
    differences of opaque callables (see :mod:`.symbolic`).  Raises :class:`CausalityError` as
    the numeric engine does (a law without the method its causality needs, higher index).
    """
    start = time.perf_counter()
    model = Model(graph, graph.causality)
    model.check_laws()
    model.check_index()
    leaves = Leaves(graph, model.state_names, scales)
    key = (structure_key(graph, graph.causality), leaves.signature())
    cached = key in _CACHE
    if cached:
        _STATS["hits"] += 1
        _CACHE.move_to_end(key)
        Converter(model, leaves).bind_generic()
    else:
        _STATS["misses"] += 1
        _CACHE[key] = derive(model, Converter(model, leaves))
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    compiled = CompiledGraph(graph, _CACHE[key], leaves, cached)
    compiled.compile_s = time.perf_counter() - start
    return compiled


__all__ = ["CompiledGraph", "cache_info", "clear_cache", "compile_graph"]
