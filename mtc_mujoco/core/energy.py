"""Energy bookkeeping of a run: the muscle's work against where it went (both engines hand in
the same columns)."""

from __future__ import annotations

import numpy as np


def cumulative_trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Running integral of samples ``y`` over times ``t`` [s] by the trapezoid rule (0 at t[0])."""
    out = np.zeros_like(np.asarray(y, dtype=float))
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def energy_balance(ts: dict[str, np.ndarray]) -> dict[str, float | None]:
    """Muscle work against the energy it went into, from t = 0 to the run's last sample.

    Needs the columns muscle_work_J (cumulative int F v_shortening dt), kinetic_energy_J,
    gravity_energy_J (W h), tendon_energy_J and muscle_spring_energy_J. Everything the muscle did
    that is not in the body, the plate, the pin, the bead, the tendon or the muscle's spring is a
    loss (numerical, or MuJoCo's soft loop closure).
    """
    work = float(ts["muscle_work_J"][-1])
    parts = {
        "kinetic": ts["kinetic_energy_J"],
        "gravity": ts["gravity_energy_J"],
        "tendon": ts["tendon_energy_J"],
        "muscle_spring": ts["muscle_spring_energy_J"],
    }
    gains = {name: float(v[-1] - v[0]) for name, v in parts.items()}
    stored = sum(gains.values())
    loss = work - stored
    return {
        "muscle_work_J": work,
        **{f"{name}_gain_J": value for name, value in gains.items()},
        "losses_J": loss,
        # Relative to the muscle's work; with no work done it does not apply (None: absent).
        "closure_relative": abs(loss) / abs(work) if work else None,
    }
