"""The optimal jump's model run forward: a batch of piecewise-constant excitations integrated at
once (numpy, fixed-step RK4), the global search's engine for De Groote's curves.

The equations are the collocation's (`studies.optimal.model.JumpModel`): the plate's Lagrange
equation, the tendon from the line, the fibre velocity from the implicit Hill law (solved here in
closed form through the inverse force-velocity curve, as the bond graph's conductance form does)
and the activation dynamics with the engines' step switch (`core.activation`). The states of
every run advance together on one grid; a run stops at its take-off (the toe's reaction at
zero, or the plate at its plantar-flexion limit), found between two steps by linear
interpolation of the margin that crossed. The bond graph integrates the same equations with an
error-controlled solver, one run at a time, in seconds; a batch here takes milliseconds a run
(`tests/studies/optimal/test_forward.py` holds the two together).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mtc_mujoco.core.activation import activation_rate_of
from mtc_mujoco.core.degroote_curves import (
    DEGROOTE_FV_D1,
    DEGROOTE_FV_D2,
    DEGROOTE_FV_D3,
    DEGROOTE_FV_D4,
)
from mtc_mujoco.core.geometry import free_start
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel
from mtc_mujoco.studies.optimal.schedules import Schedules

# The fixed step [s]: the rise of a counter-movement moves by < 1e-5 relative from 0.25 ms to
# 0.125 ms (`tests/studies/optimal/test_forward.py`), far below the search's 0.1 % margin
STEP_S = 5e-4
ADVANCE_EVERY = 20  # steps between two calls of a batch's ``advance``


@dataclass(frozen=True, kw_only=True)
class ForwardRuns:
    """A batch's outcome, one entry per run: take-off time [s] (nan: none in the window), why
    (`REASONS` index: 0 the toe's reaction at zero, 1 the plantar-flexion limit, -1 none), the
    body's speed [m/s] and height [m] then, the rise (highest point, contact and flight) [m],
    and the samples on the grid (time (n,), height, speed, plate angle, toe reaction (B, n),
    NaN after take-off; with ``states`` also the fibre length [m] and the activation)."""

    takeoff_time_s: np.ndarray
    reason: np.ndarray
    takeoff_velocity_m_per_s: np.ndarray
    takeoff_height_m: np.ndarray
    rise_m: np.ndarray
    time_s: np.ndarray
    height_m: np.ndarray
    velocity_m_per_s: np.ndarray
    foot_angle_rad: np.ndarray
    toe_reaction_N: np.ndarray
    foot_rate_rad_per_s: np.ndarray | None = None
    fibre_length_m: np.ndarray | None = None
    activation: np.ndarray | None = None


def force_velocity_factor(model: JumpModel, activation: np.ndarray, fibre: np.ndarray,
                          tendon_N: np.ndarray) -> np.ndarray:
    """The FV the implicit Hill law asks for: (T / (cos(alpha) F_max) - FP) / (a FL)."""
    m = model.muscle
    L = fibre / m.l_opt_m
    isometric = np.maximum(activation * model.fl(NUMPY, L), 1e-12)
    return (tendon_N / (m.cos_alpha * m.F_max_N) - model.fp(NUMPY, L)) / isometric


def within_hill_law(model: JumpModel, state: np.ndarray) -> np.ndarray:
    """Whether each run's state (4, B) lies where the implicit Hill law fixes v_f, as the
    collocation bounds it: the fibre in `transcription.fibre_range`, the FV asked for inside
    the curve's range over |V| <= 1 (MuJoCo's FV is flat beyond V = fvmax - 1, where a
    massless junction leaves v_f undetermined: the bond graph refuses a run there)."""
    from mtc_mujoco.studies.optimal.transcription import fibre_range

    m = model.muscle
    theta, _, fibre, a = state
    tendon = model.tendon_force_N(NUMPY, model.tendon_elongation_m(NUMPY, theta, fibre))
    f = force_velocity_factor(model, a, fibre, tendon)
    low, high = fibre_range(m)
    L = fibre / m.l_opt_m
    top = float(model.fv(NUMPY, np.array(1.0))) if m.degroote else m.fvmax
    return (L >= low) & (L <= high) & (f < top)


def fibre_velocity_m_per_s(model: JumpModel, activation: np.ndarray, fibre: np.ndarray,
                           tendon_N: np.ndarray) -> np.ndarray:
    """v_f from the implicit Hill law cos(alpha) F_max (a FL FV(v_f) + FP) = T, by the inverse
    force-velocity curve (clamped to its range: MuJoCo's FV is flat beyond -1 and fvmax - 1;
    `within_hill_law` says where a run leaves it)."""
    m = model.muscle
    f = force_velocity_factor(model, activation, fibre, tendon_N)
    if m.degroote:
        V = (np.sinh((f - DEGROOTE_FV_D4) / DEGROOTE_FV_D1) - DEGROOTE_FV_D3) / DEGROOTE_FV_D2
        return m.v_max_m_per_s * np.clip(V, -1.0, 1.0)
    y = m.fvmax - 1.0
    f = np.clip(f, 0.0, m.fvmax)
    V = np.where(f <= 1.0, np.sqrt(f) - 1.0, y - np.sqrt(np.maximum(m.fvmax - f, 0.0) * y))
    return m.v_max_m_per_s * V


Control = Callable[[float], np.ndarray]


def rates(model: JumpModel, state: np.ndarray, u: np.ndarray,
          prescribed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """d/dt of the (4, B) state (theta, omega, fibre, a) under excitations ``u`` (B,), and the
    toe's reaction [N]; ``prescribed``: ``u`` is the activation itself (its rate not used)."""
    p = model.params
    theta, omega, fibre, a = state
    if prescribed:
        a = u
    tendon = model.tendon_force_N(NUMPY, model.tendon_elongation_m(NUMPY, theta, fibre))
    alpha = model.plate_acceleration(NUMPY, theta, omega, tendon)
    da = activation_rate_of(NUMPY, u, a, p.hill_activation_time_constant_s,
                            p.hill_deactivation_time_constant_s)
    dl = fibre_velocity_m_per_s(model, a, fibre, tendon)
    return np.stack([omega, alpha, dl, da]), model.toe_reaction_N(NUMPY, theta, omega, alpha)


def start_state(model: JumpModel, count: int) -> np.ndarray:
    """The (4, count) start of every run: the package's free start (theta, omega), the fibres
    at their start length, the activation that holds the start force."""
    start, m = free_start(model.params), model.muscle
    one = [start.foot_angle_rad, start.foot_rate_rad_per_s, m.start_fibre_length_m,
           m.holding_activation()]
    return np.repeat(np.array(one, dtype=float)[:, None], count, axis=1)


def run_batch(model: JumpModel, schedules: Schedules, duration_s: float,
              step_s: float = STEP_S, states: bool = False,
              advance: Callable[[float], None] | None = None) -> ForwardRuns:
    """Every excitation of ``schedules`` from the start to its take-off or ``duration_s``
    (module docstring); switch times lie on the grid. ``states``: keep every state. A run
    that leaves the Hill law's range (`within_hill_law`) has no take-off (NaN). ``advance``:
    told the simulated time [s] at intervals (a progress bar)."""
    return run_controls(model, schedules.at, len(schedules), duration_s, step_s, states,
                        advance=advance)


def run_activation(model: JumpModel, time_s: np.ndarray, activation: np.ndarray,
                   duration_s: float, step_s: float = STEP_S) -> ForwardRuns:
    """One run under a prescribed activation a(t), joined linearly between its samples and
    held after the last (a replay of an optimum), with every state kept."""
    def control(t: float) -> np.ndarray:
        return np.array([np.interp(t, time_s, activation)])

    return run_controls(model, control, 1, duration_s, step_s, True, prescribed=True)


def run_controls(model: JumpModel, control: Control, count: int, duration_s: float,
                 step_s: float = STEP_S, states: bool = False, prescribed: bool = False,
                 advance: Callable[[float], None] | None = None) -> ForwardRuns:
    """``count`` runs under ``control(t)`` (B,): excitations, or with ``prescribed`` the
    activations themselves (`run_batch`, `run_activation`)."""
    p = model.params
    n = int(round(duration_s / step_s)) + 1
    times = np.arange(n) * step_s
    state = start_state(model, count)
    names = ("h", "v", "theta", "R") + (("omega", "fibre", "a") if states else ())
    valid = np.ones(count, dtype=bool)
    keep = {name: np.full((count, n), np.nan) for name in names}
    out = {"t": np.full(count, np.nan), "reason": np.full(count, -1),
           "v": np.full(count, np.nan), "h": np.full(count, np.nan)}
    live = np.arange(count)
    if prescribed:
        state[3] = control(0.0)
    _, reaction = rates(model, state, control(0.0), prescribed)
    _record(model, keep, 0, live, state, reaction)
    for k in range(1, n):
        new = _rk4(model, state, [control(times[k - 1] + c * step_s)[live] for c in (0.0, 0.5, 1.0)]
                   if prescribed else control(times[k - 1] + 0.5 * step_s)[live], step_s,
                   prescribed)
        if prescribed:
            new[3] = control(times[k])[live]
        _, reaction = rates(model, new, control(times[k])[live], prescribed)
        margins = (reaction, p.plantarflexion_limit_rad - new[0])
        _record(model, keep, k, live, new, reaction)
        if not prescribed:
            valid[live] &= within_hill_law(model, new)
        off = (margins[0] <= 0.0) | (margins[1] <= 0.0)
        if np.any(off):
            _takeoffs(model, out, live[off], state[:, off], new[:, off],
                      [m[off] for m in margins], keep, k, times[k - 1], step_s)
        state, live = new[:, ~off], live[~off]
        if advance is not None and k % ADVANCE_EVERY == 0:
            advance(ADVANCE_EVERY * step_s)
        if not live.size:
            break
    out["t"] = np.where(valid, out["t"], np.nan)  # a search run that left the Hill law
    return _runs(model, out, keep, times)


def _rk4(model: JumpModel, state: np.ndarray, u: np.ndarray | list[np.ndarray], h: float,
         prescribed: bool = False) -> np.ndarray:
    """One classical Runge-Kutta step of ``h`` [s]: the excitation held over it, or the
    prescribed activation at the step's start, middle and end."""
    start, middle, end = u if isinstance(u, list) else (u, u, u)
    k1 = rates(model, state, start, prescribed)[0]
    k2 = rates(model, state + 0.5 * h * k1, middle, prescribed)[0]
    k3 = rates(model, state + 0.5 * h * k2, middle, prescribed)[0]
    k4 = rates(model, state + h * k3, end, prescribed)[0]
    return state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _record(model: JumpModel, keep: dict[str, np.ndarray], k: int, live: np.ndarray,
            state: np.ndarray, reaction: np.ndarray) -> None:
    """The samples of step ``k`` of the live runs."""
    keep["h"][live, k] = model.body_height_m(NUMPY, state[0])
    keep["v"][live, k] = model.body_velocity_m_per_s(NUMPY, state[0], state[1])
    keep["theta"][live, k] = state[0]
    keep["R"][live, k] = reaction
    if "a" in keep:
        keep["omega"][live, k] = state[1]
        keep["fibre"][live, k] = state[2]
        keep["a"][live, k] = state[3]


def _takeoffs(model: JumpModel, out: dict[str, np.ndarray], which: np.ndarray,
              before: np.ndarray, after: np.ndarray, margins: list[np.ndarray],
              keep: dict[str, np.ndarray], k: int, t0: float, h: float) -> None:
    """Record the take-off of the runs ``which`` between steps k - 1 and k: the first margin
    to cross, its zero by linear interpolation, and the state there."""
    previous = (keep["R"][which, k - 1],
                model.params.plantarflexion_limit_rad - keep["theta"][which, k - 1])
    fractions = []
    for now, then in zip(margins, previous, strict=True):
        crossed = now <= 0.0
        w = np.where(crossed, then / np.where(then - now > 0.0, then - now, 1.0), np.inf)
        fractions.append(np.clip(w, 0.0, 1.0) + np.where(crossed, 0.0, np.inf))
    reason = np.argmin(np.stack(fractions), axis=0)
    w = np.minimum(fractions[0], fractions[1])
    state = before + w * (after - before)
    out["t"][which] = t0 + w * h
    out["reason"][which] = reason
    out["v"][which] = model.body_velocity_m_per_s(NUMPY, state[0], state[1])
    out["h"][which] = model.body_height_m(NUMPY, state[0])
    for name in keep:  # the sample past take-off is not of the contact
        keep[name][which, k] = np.nan


def _runs(model: JumpModel, out: dict[str, np.ndarray], keep: dict[str, np.ndarray],
          times: np.ndarray) -> ForwardRuns:
    """The batch's `ForwardRuns` (rise: `results.body_top_m` of each run, by rows; none
    without a take-off)."""
    g = model.params.gravity_m_per_s2
    flight = np.maximum(out["v"], 0.0) ** 2 / (2.0 * g)
    highest = np.fmax(np.nanmax(keep["h"], axis=1), out["h"] + flight)
    rise = np.where(np.isfinite(out["t"]), highest - keep["h"][:, 0], np.nan)
    return ForwardRuns(takeoff_time_s=out["t"], reason=out["reason"],
                       takeoff_velocity_m_per_s=out["v"], takeoff_height_m=out["h"],
                       rise_m=rise, time_s=times, height_m=keep["h"],
                       velocity_m_per_s=keep["v"], foot_angle_rad=keep["theta"],
                       toe_reaction_N=keep["R"], foot_rate_rad_per_s=keep.get("omega"),
                       fibre_length_m=keep.get("fibre"), activation=keep.get("a"))
