"""Elements, bonds and laws of the bond-graph library (the structure a graph is built from).

Sign conventions are in the package docstring (:mod:`mtc_mujoco.bondgraph`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import numpy as np

_ONE_PORTS = ("Se", "Sf", "C", "I", "R")
_SOURCES = ("Se", "Sf")
_STORAGE = ("C", "I")
_TWO_PORTS = ("TF", "MTF")
_JUNCTIONS = ("0", "1")
_FD_STEP = np.finfo(float).eps ** (1.0 / 3.0)  # optimal relative step of a central difference


# What a law's optional ``sympy_law(element)`` returns (see :class:`Law`): parameter values by
# name, and per method name ``f(x, p)`` giving a sympy expression (sympy has no type information).
SympyLaw: TypeAlias = tuple[dict[str, float], dict[str, Callable[[Any, dict[str, Any]], Any]]]

# A source's value as a function of time t [s]: called with a float by the numeric engine, with
# an array of times by the generated code, and with a sympy symbol when the library traces it.
TimeSource: TypeAlias = Callable[[Any], float | np.ndarray]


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
    * modulated R laws (an MR element): ``effort(f, t, s)`` and/or ``flow(e, t, s)``, with
      ``s`` the dict of current state values (as an MTF modulus sees them): a nonlinear,
      time- and state-modulated resistance, e.g. a Hill muscle's contractile element.

    Any object with these method names works (duck typing); subclassing :class:`Law` only
    gives clear errors for missing methods.  ``check()`` validates parameters; it is called
    when the law is attached to an element so that errors can name the element.

    Optional ``sympy_law(element_name) -> (values, methods)`` gives the law's symbolic form for
    the compiled path (:mod:`mtc_mujoco.bondgraph.codegen`): ``values`` maps parameter names to
    their numbers (bound at run time, so graphs that differ only in them share one derivation),
    ``methods`` maps a method name (``effort``, ``displacement``, ...) to ``f(x, p)`` returning a
    sympy expression of the argument ``x`` with ``p`` mapping each parameter name to its symbol;
    the expressions may depend on the law's numbers only through ``values`` (they are built once
    per law type, element name and parameter names).
    A law without it is traced (its method called on a sympy symbol) or, failing that, called as
    an opaque Python function (its derivative, where derivative causality needs one, by central
    differences).
    """

    def effort(self, x: float) -> float:
        """Effort for displacement ``x`` (C law) or for flow ``x`` (R law)."""
        raise NotImplementedError(f"{type(self).__name__} does not define effort()")

    def displacement(self, e: float) -> float:
        """Displacement for effort ``e``: the inverse of a C law's ``effort``."""
        raise NotImplementedError(f"{type(self).__name__} does not define displacement()")

    def energy(self, x: float) -> float:
        """Stored energy [J] at displacement or momentum ``x``."""
        raise NotImplementedError(f"{type(self).__name__} does not define energy()")

    def flow(self, x: float) -> float:
        """Flow for momentum ``x`` (I law) or for effort ``x`` (R law)."""
        raise NotImplementedError(f"{type(self).__name__} does not define flow()")

    def momentum(self, f: float) -> float:
        """Momentum for flow ``f``: the inverse of an I law's ``flow``."""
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
        """Refuse a compliance that is not positive and finite (ValueError)."""
        self.compliance = _require_positive_finite(self.compliance, "compliance_m_per_N")

    def effort(self, q: float) -> float:
        """Effort (N or N m) for displacement q: q / C."""
        return q / self.compliance

    def displacement(self, e: float) -> float:
        """Displacement (m or rad) for effort e: C e."""
        return self.compliance * e

    def energy(self, q: float) -> float:
        """Stored energy [J] at displacement q: q^2 / (2 C)."""
        return 0.5 * q * q / self.compliance

    def sympy_law(self, element: str) -> SympyLaw:
        """Symbolic form (see :class:`Law`): parameter ``C_<element>``."""
        key = f"C_{element}"
        return {key: self.compliance}, {
            "effort": lambda x, p: x / p[key],
            "displacement": lambda x, p: p[key] * x,
        }


class LinearI(Law):
    """Linear inertia: ``f = p / m``."""

    def __init__(self, inertia_kg: float):
        self.inertia = inertia_kg

    def check(self) -> None:
        """Refuse an inertia that is not positive and finite (ValueError)."""
        self.inertia = _require_positive_finite(self.inertia, "inertia_kg")

    def flow(self, p: float) -> float:
        """Flow (m/s or rad/s) for momentum p: p / m."""
        return p / self.inertia

    def momentum(self, f: float) -> float:
        """Momentum (N s or N m s) for flow f: m f."""
        return self.inertia * f

    def energy(self, p: float) -> float:
        """Kinetic energy [J] at momentum p: p^2 / (2 m)."""
        return 0.5 * p * p / self.inertia

    def sympy_law(self, element: str) -> SympyLaw:
        """Symbolic form (see :class:`Law`): parameter ``m_<element>``."""
        key = f"m_{element}"
        return {key: self.inertia}, {
            "flow": lambda x, p: x / p[key],
            "momentum": lambda x, p: p[key] * x,
        }


class LinearR(Law):
    """Linear damper/resistor: ``e = R f``."""

    def __init__(self, resistance_Ns_per_m: float):
        self.resistance = resistance_Ns_per_m

    def check(self) -> None:
        """Refuse a resistance that is not positive and finite (ValueError)."""
        self.resistance = _require_positive_finite(self.resistance, "resistance_Ns_per_m")

    def effort(self, f: float) -> float:
        """Effort (N or N m) for flow f: R f."""
        return self.resistance * f

    def flow(self, e: float) -> float:
        """Flow (m/s or rad/s) for effort e: e / R."""
        return e / self.resistance

    def sympy_law(self, element: str) -> SympyLaw:
        """Symbolic form (see :class:`Law`): parameter ``R_<element>``."""
        key = f"R_{element}"
        return {key: self.resistance}, {
            "effort": lambda x, p: p[key] * x,
            "flow": lambda x, p: x / p[key],
        }


def _has_method(law: object, name: str) -> bool:
    """True if ``law`` really implements ``name`` (not just the Law base placeholder)."""
    method = getattr(law, name, None)
    if not callable(method):
        return False
    if isinstance(law, Law):
        return getattr(type(law), name, None) is not getattr(Law, name)
    return True


@dataclass(frozen=True)
class Symbolic:
    """Symbolic form of a source ``f(t)`` or an MTF modulus ``n(t, s)``, for the compiled path.

    ``expr(t, p)`` (source) or ``expr(t, s, p)`` (MTF; ``s`` maps state names to symbols)
    returns a sympy expression; ``p`` maps each name in ``params`` to its symbol, whose number
    (``params[name]``) is bound at run time, so graphs that differ only in these numbers share
    one derivation and one generated code.  It must compute what the Python callable computes.
    """

    expr: Callable
    params: dict[str, float] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# Graph structure
# --------------------------------------------------------------------------------------------
@dataclass(eq=False)
class Element:
    """A bond-graph element.  ``kind`` is one of Se, Sf, C, I, R, TF, MTF, 0, 1."""

    name: str
    kind: str
    law: object | None = None
    source: float | TimeSource | None = None
    modulus: float | Callable | None = None
    bonds: list[Bond] = field(default_factory=list)
    symbolic: Symbolic | None = None  # symbolic form of a callable source / modulus
    rate: TimeSource | None = None  # a callable source's exact time derivative, if given
    # An MR: an R (kind "R") whose law also reads time and the states (see Law).
    modulated: bool = False

    def __repr__(self) -> str:
        return f"{self.kind}:{self.name}"

    def source_value(self, t: float) -> float:
        """The source's effort or flow at time ``t`` [s] (a constant or a callable of t)."""
        if callable(self.source):
            return float(self.source(t))
        # Only called on an Se/Sf, and BondGraph.Se/Sf always give one its value.
        assert self.source is not None, f"source {self.name} has no value"
        return float(self.source)

    def modulus_value(self, t: float, states: dict[str, float]) -> float:
        """The TF/MTF modulus at time ``t`` [s] given the ``states`` (a constant or a callable)."""
        if callable(self.modulus):
            return float(self.modulus(t, states))
        # Only called on a TF/MTF, and BondGraph.TF/MTF always give one its modulus.
        assert self.modulus is not None, f"transformer {self.name} has no modulus"
        return float(self.modulus)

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
        """The element at the other end of this bond from ``element``."""
        return self.head if element is self.tail else self.tail

    def sign_into(self, element: Element) -> float:
        """+1 if the bond points into ``element`` (junction sign convention), else -1."""
        return 1.0 if self.head is element else -1.0


def _port_sign(element: Element, bond: Bond) -> float:
    """Sign between bond flow and the element's own port flow (f_el = sign * f_bond)."""
    if element.kind in _SOURCES:
        return -bond.sign_into(element)  # power delivered: positive when the bond points out
    return bond.sign_into(element)  # power in

