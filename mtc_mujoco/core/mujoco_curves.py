"""MuJoCo's muscle curves, normalised (MuJoCo 4.0.1's mju_muscleGain and mju_muscleBias,
piecewise quadratics), written here once: active force-length, force-velocity and its inverse,
passive force-length and its energy. The first of the package's two curve sets; De Groote's is
`core.degroote_curves`."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core.arrays import Real

# Millard 2012's eccentric force-velocity multiplier, the default of Rajagopal 2016's muscles
MILLARD_2012_ECCENTRIC_MULTIPLIER = 1.4
# MuJoCo's <muscle> defaults for the active force-length range (normalised lengths).
MUJOCO_LMIN, MUJOCO_LMAX = 0.5, 1.6


def force_length(L: npt.ArrayLike, lmin: float = MUJOCO_LMIN, lmax: float = MUJOCO_LMAX) -> Real:
    """Active force-length FL(L), 1 at L = 1, zero outside [lmin, lmax] (dimensionless)."""
    L = np.asarray(L, dtype=float)
    a, b = 0.5 * (lmin + 1.0), 0.5 * (1.0 + lmax)
    x1 = (L - lmin) / (a - lmin)
    x2 = (1.0 - L) / (1.0 - a)
    x3 = (L - 1.0) / (b - 1.0)
    x4 = (lmax - L) / (lmax - b)
    out = np.select(
        [L < lmin, L <= a, L <= 1.0, L <= b, L <= lmax],
        [0.0, 0.5 * x1 * x1, 1.0 - 0.5 * x2 * x2, 1.0 - 0.5 * x3 * x3, 0.5 * x4 * x4],
        0.0,
    )
    return out[()] if out.ndim == 0 else out


def force_velocity(V: npt.ArrayLike, fvmax: float = MILLARD_2012_ECCENTRIC_MULTIPLIER) -> Real:
    """Force-velocity FV(V): 0 at V <= -1, 1 at V = 0, fvmax for lengthening V >= fvmax - 1."""
    V = np.asarray(V, dtype=float)
    y = fvmax - 1.0
    out = np.select(
        [V <= -1.0, V <= 0.0, V <= y],
        [0.0, (V + 1.0) ** 2, fvmax - (y - V) ** 2 / y],
        fvmax,
    )
    return out[()] if out.ndim == 0 else out


def inverse_force_velocity(f: float, fvmax: float = MILLARD_2012_ECCENTRIC_MULTIPLIER) -> float:
    """V with FV(V) = f, for 0 <= f < fvmax (closed form of the two quadratic branches).

    Outside that range there is no finite velocity: f < 0 maps to -1 (the fastest shortening)
    and f >= fvmax is refused, as the muscle cannot hold more than fvmax times its isometric
    force in this model.
    """
    f = float(f)
    y = fvmax - 1.0
    if f >= fvmax:
        raise FloatingPointError(
            f"the muscle is asked for {f:.4g} times its isometric force, above fvmax = {fvmax:g}"
        )
    if f <= 1.0:
        return math.sqrt(max(f, 0.0)) - 1.0
    return y - math.sqrt((fvmax - f) * y)


def passive_force(L: npt.ArrayLike, lmax: float = MUJOCO_LMAX, fpmax: float = 1.0) -> Real:
    """Passive force-length FP(L), 0 for L <= 1, quadratic to L = b = (1 + lmax)/2, then linear."""
    L = np.asarray(L, dtype=float)
    b = 0.5 * (1.0 + lmax)
    x = (L - 1.0) / (b - 1.0)
    out = np.select([L <= 1.0, L <= b], [0.0, fpmax * 0.5 * x * x], fpmax * (0.5 + x - 1.0))
    return out[()] if out.ndim == 0 else out


def fpmax_for_passive_strain(strain: float, lmax: float = MUJOCO_LMAX) -> float:
    """MuJoCo's fpmax that gives one normalised passive force at L = 1 + strain."""
    return 1.0 / float(passive_force(1.0 + strain, lmax=lmax, fpmax=1.0))


def passive_energy(L: npt.ArrayLike, lmax: float = MUJOCO_LMAX, fpmax: float = 1.0) -> Real:
    """The integral of FP from L = 1 to L (in units of F_max l_opt)."""
    L = np.asarray(L, dtype=float)
    b = 0.5 * (1.0 + lmax)
    x = np.clip((L - 1.0) / (b - 1.0), 0.0, 1.0)
    quadratic = 0.5 * (b - 1.0) * x**3 / 3.0
    over = np.maximum(L - b, 0.0)
    out = fpmax * (quadratic + 0.5 * over + over**2 / (2.0 * (b - 1.0)))
    return out[()] if out.ndim == 0 else out
