"""A free graph's system integrated to take-off: solve_ivp with the take-off margins as terminal
events, the series ending at the first sample at or past take-off (as MuJoCo's does).

The free graph with the bead (`free_graph`) and the Hill muscle's free graph (`hill_graphs`)
both integrate through `integrate_to_takeoff`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol, TypeAlias

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.takeoff import takeoff_margins

RTOL, ATOL = 1e-9, 1e-12
METHOD = "DOP853"

# A system's right-hand side dx/dt(t, x), as solve_ivp calls it.
Rhs: TypeAlias = Callable[[float, np.ndarray], np.ndarray]
# What the take-off events read at (t, x): the toe reaction [N] and the foot angle [rad].
Columns: TypeAlias = Callable[[float, np.ndarray], Mapping[str, Real]]


class OdeSystem(Protocol):
    """What `integrate_to_takeoff` reads of a graph's system: its states' order and rhs
    (a `CompiledSystem`, or the compiled path's pair)."""

    @property
    def state_names(self) -> list[str]:
        """The order of the state vector x."""
        ...

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt at time ``t`` [s] and state ``x``."""
        ...


def integrate_to_takeoff(
    params: Parameters, system: OdeSystem, x0: dict[str, float], times: npt.ArrayLike,
    columns: Columns, stretch_m: float | None = None,
) -> tuple[list[float], list[np.ndarray], float | None]:
    """solve_ivp of a free graph's system (``.rhs``, ``.state_names``) on `times`, stopped at
    take-off.

    The integration stops at the first zero of the take-off margins (solver events on
    `takeoff_margins`, the toe reaction and foot angle read from ``columns(t, x)``), then steps
    on to the next sample of `times`, so the series ends, as MuJoCo's does, at the first sample
    at or past take-off (`find_takeoff`). ``stretch_m``: the tendon's start stretch, which
    scales its tolerance (default Eq. 1's, `Parameters.initial_elongation_m`). Returns (sample
    times, sample state vectors, event time or None).
    """
    names = system.state_names
    x_start = np.zeros(len(names))
    for name, value in x0.items():
        x_start[names.index(name)] = value
    angle_index = names.index("foot_angle")
    # Per-state absolute tolerance: the tendon's scaled to its own stretch (a stiff tendon
    # stretches by nanometres), the rest at ATOL.
    atol = np.full(len(names), ATOL)
    stretch = params.initial_elongation_m if stretch_m is None else stretch_m
    atol[names.index("q_C_tendon")] = min(ATOL, 1e-10 * stretch)

    toe_event, limit_event = events = _takeoff_events(params, columns, angle_index)
    times = np.asarray(times, dtype=float)
    if min(toe_event(0.0, x_start), limit_event(0.0, x_start)) <= 0.0:
        # Past take-off at t = 0 (no stance phase): the terminal events see only crossings, so
        # the whole window would be integrated for nothing; the first two samples settle it.
        times = times[:2]
    sol = solve_ivp(
        system.rhs,
        (0.0, float(times[-1])),
        x_start,
        method=METHOD,
        t_eval=times,
        events=events,
        rtol=RTOL,
        atol=atol,
    )
    if not sol.success:
        raise RuntimeError(f"integration of the free graph failed: {sol.message}")
    samples_t, samples_x = list(sol.t), list(sol.y.T)
    t_event = None
    if sol.status == 1 and len(sol.t) < len(times):  # stopped at take-off: one sample past it
        t_event = float(next(te[0] for te in sol.t_events if len(te)))
        x_event = next(ye[0] for ye in sol.y_events if len(ye))
        t_next = float(times[len(sol.t)])
        step = solve_ivp(
            system.rhs, (t_event, t_next), x_event, method=METHOD, rtol=RTOL, atol=atol
        )
        samples_t.append(t_next)
        samples_x.append(step.y[:, -1])
    return samples_t, samples_x, t_event


@dataclass(frozen=True)
class _Falling:
    """A terminal solve_ivp event: ``margin(t, x)`` falling through zero."""

    margin: Callable[[float, np.ndarray], float]
    terminal: bool = True
    direction: int = -1

    def __call__(self, t: float, x: np.ndarray) -> float:
        return self.margin(t, x)


def _takeoff_events(params: Parameters, columns: Columns, angle_index: int) -> list[_Falling]:
    """solve_ivp's terminal events of take-off: the toe reaction and the plantar-flexion
    margin (`takeoff_margins`) falling through zero."""

    def toe_event(t: float, x: np.ndarray) -> float:
        c = columns(t, x)
        return float(takeoff_margins(params, c["toe_reaction_force_N"], c["foot_angle_rad"])[0])

    def limit_event(t: float, x: np.ndarray) -> float:
        return float(takeoff_margins(params, 0.0, x[angle_index])[1])

    return [_Falling(toe_event), _Falling(limit_event)]
