"""Synthetic force-plate trials made by the model, for trying a fit where the truth is known.

`synthetic_trial` samples an engine's free jump as a force plate would: a quiet stance (the
engine's plate at rest: the body's weight, and on MuJoCo the foot's too), the push (the model
started at rest under that weight, C = W l1 / (l2 - l1), the model's t = 0 at the end of the
quiet stance), zero force after the take-off event (the flight), Gaussian noise on every
sample. `write_trial_csv` writes it as force-plate software
does, in kN under ``Time (s)`` and ``Fz (kN)`` by default.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.measurement import Measurement


def rest_fields(body_weight_N: float, gravity_m_per_s2: float = 10.0,
                levers_m: tuple[float, float] = (0.15, 0.2)) -> dict[str, float]:
    """body_mass_kg and force_offset_N of a body of `body_weight_N` at rest (Table 1's g and
    levers l1, l2 by default)."""
    l1, l2 = levers_m
    return {"body_mass_kg": body_weight_N / gravity_m_per_s2,
            "force_offset_N": body_weight_N * l1 / (l2 - l1)}


def synthetic_trial(engine: str = "mujoco", *, body_weight_N: float = 400.0,
                    quiet_s: float = 0.3, flight_s: float = 0.2, rate_hz: float = 1000.0,
                    noise_N: float = 2.0, seed: int = 0, **fields: Any) -> Measurement:
    """A plate trial (module doc) of the free jump of `engine` with `fields` (Eq. 1's amplitude
    and frequency, ...), the body of `body_weight_N` at rest; its truth in ``history``."""
    from mtc_mujoco.engines.simulate import simulate

    params = {**rest_fields(body_weight_N), **fields}
    jump = simulate("free", engine, **params)
    ts = jump.timeseries
    takeoff = float(jump.summary["takeoff_event_time_s"])
    end = quiet_s + takeoff + flight_s
    t = np.arange(int(round(end * rate_hz)) + 1) / rate_hz
    tau = t - quiet_s
    force = np.zeros(t.size)
    force[tau < 0.0] = ts["toe_reaction_force_N"][0]  # the engine's plate at rest
    push = (tau >= 0.0) & (tau < takeoff)
    force[push] = np.interp(tau[push], ts["time_s"], ts["toe_reaction_force_N"])
    force += np.random.default_rng(seed).normal(0.0, noise_N, t.size)
    truth = ", ".join(f"{k}={v:g}" for k, v in params.items())
    return Measurement(t, force, "vertical_force", "N", source="synthetic",
                       history=(f"made by the {engine} engine's free jump at {truth}: quiet "
                                f"stance {quiet_s:g} s, take-off at {quiet_s + takeoff:.4f} s, "
                                f"noise {noise_N:g} N (seed {seed})",))


def write_trial_csv(path: str | os.PathLike[str], trial: Measurement,
                    headers: tuple[str, str] = ("Time (s)", "Fz (kN)"),
                    scale: float = 1e-3) -> Path:
    """`trial` as a CSV with `headers`, its force times `scale` (N to kN by default)."""
    path = Path(path)
    rows = [f"{t!r},{f * scale!r}" for t, f in zip(trial.time_s.tolist(), trial.value.tolist(),
                                                   strict=True)]
    path.write_text(",".join(headers) + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path
