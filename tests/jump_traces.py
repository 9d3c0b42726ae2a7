"""Force-plate jump traces for the jump-metrics tests, sampled at 1 kHz.

* `model_trace`: the package's MuJoCo engine, free scenario from rest (the muscle holding
  W l1 / (l2 - l1) = 1200 N under the 400 N body) under a muscle-force table: a squat jump (the
  force rising from 1200 N to 2600 N over 0.25 s), or a counter-movement (a drop to 750 N and
  back over 0.25 s first). Its
  toe reaction, resampled at 1 kHz, with a quiet stance at the run's first value prepended and
  a flight and a landing appended (`with_flight_and_landing`).
* `ramp_trace`: a constructed trace of known impulse, piecewise linear with its corners on
  samples (so the trapezoidal rule integrates it exactly): quiet stance at W, a ramp to the peak
  force, a ramp down to zero at take-off, a flight, a landing.
"""

from __future__ import annotations

import functools

import numpy as np

RATE_HZ = 1000.0
DT_S = 1.0 / RATE_HZ


def with_flight_and_landing(contact_N: np.ndarray, weight_N: float, quiet_s: float,
                            flight_s: float, seed: int, noise_N: float) -> np.ndarray:
    """``contact_N`` (1 kHz, from the onset's side to the last contact sample) with ``quiet_s``
    of quiet stance at its first value before it, ``flight_s`` of zero force after it (the
    first of them the take-off sample, the landing ``flight_s`` later), a landing
    (a damped impact settling at the weight), 1 s of standing and 0.4 s off the plate (a
    stepping-off, which jumpmetrics' landing phase needs), plus seeded Gaussian noise."""
    quiet = np.full(int(round(quiet_s * RATE_HZ)), contact_N[0])
    flight = np.zeros(int(round(flight_s * RATE_HZ)))
    s = np.arange(int(0.3 * RATE_HZ)) * DT_S
    landing = weight_N * (1.0 + 2.5 * np.exp(-s / 0.04) * np.sin(np.pi * s / 0.08 + 0.3) ** 2)
    standing = np.full(int(RATE_HZ), weight_N)
    off = np.zeros(int(0.4 * RATE_HZ))
    force = np.concatenate([quiet, contact_N, flight, landing, standing, off])
    rng = np.random.default_rng(seed)
    return force + rng.normal(0.0, noise_N, force.size)


@functools.cache
def model_run(kind: str) -> tuple[np.ndarray, float, float]:
    """The MuJoCo free run of ``kind`` ("squat" or "counter-movement") from rest: its toe
    reaction at 1 kHz up to the model's take-off [N], the model's take-off velocity [m/s] and
    the body's weight [N]."""
    import mtc_mujoco

    t = np.arange(0.0, 0.6 + DT_S / 2, DT_S)
    push = 1200.0 + 2000.0 * np.sin(np.pi * np.minimum(t, 0.25) / 0.5)
    if kind == "counter-movement":  # a drop below the holding force, then the same push
        dip = 1200.0 - 450.0 * np.sin(np.pi * t / 0.25) ** 2
        push = np.where(t < 0.25, dip, 1200.0 + 1400.0 * np.sin(
            np.pi * np.minimum(t - 0.25, 0.25) / 0.5))
    result = mtc_mujoco.simulate("free", "mujoco", drive={"time_s": t, "muscle_force_N": push})
    frame = result.to_dataframe()
    time_s, reaction = frame.time_s.to_numpy(), frame.toe_reaction_force_N.to_numpy()
    grid = np.arange(0.0, time_s[-1] + 1e-12, DT_S)
    return (np.interp(grid, time_s, reaction), result.summary["takeoff_velocity_m_per_s"],
            result.plan.params.body_weight_N)


def model_trace(kind: str, seed: int = 1, noise_N: float = 0.5) -> tuple[np.ndarray, float]:
    """A model jump as a force plate records it (module docstring) and the model's take-off
    velocity [m/s]. The flight lasts 2 v / g (g = 10 m/s^2, Table 1's), as the model's own
    take-off velocity gives it."""
    reaction, velocity, weight = model_run(kind)
    flight_s = round(2.0 * velocity / 10.0, 3)
    return with_flight_and_landing(reaction, weight, 1.5, flight_s, seed, noise_N), velocity



def impulse_velocity(contact_N: np.ndarray, weight_N: float, gravity_m_per_s2: float) -> float:
    """The take-off velocity [m/s] a contact phase gives from rest: the trapezoidal integral of
    (F - W) / m over it and on to the first sample of flight (zero force), m = W / g."""
    net = np.append(contact_N, 0.0) - weight_N
    return float(np.sum(0.5 * (net[1:] + net[:-1])) * DT_S * gravity_m_per_s2 / weight_N)


def ramp_contact(weight_N: float, peak_N: float, rise_s: float, fall_s: float) -> np.ndarray:
    """The contact of `ramp_trace`: from W up to the peak over ``rise_s``, down towards zero
    over ``fall_s`` (corners on samples), to the last sample before zero force."""
    rise = weight_N + (peak_N - weight_N) * np.arange(round(rise_s * RATE_HZ)) / (rise_s * RATE_HZ)
    fall = peak_N * (1.0 - np.arange(round(fall_s * RATE_HZ)) / (fall_s * RATE_HZ))
    return np.concatenate([[weight_N], rise, fall])


def ramp_trace(weight_N: float = 700.0, peak_N: float = 1800.0, rise_s: float = 0.3,
               fall_s: float = 0.1, quiet_s: float = 1.5, noise_N: float = 0.0,
               seed: int = 0, gravity_m_per_s2: float = 9.81) -> np.ndarray:
    """A squat jump of known impulse (module docstring), its flight 2 v / g long."""
    contact = ramp_contact(weight_N, peak_N, rise_s, fall_s)
    flight_s = round(2.0 * impulse_velocity(contact, weight_N, gravity_m_per_s2) /
                     gravity_m_per_s2, 3)
    return with_flight_and_landing(contact, weight_N, quiet_s, flight_s, seed, noise_N)


def counter_movement_contact(weight_N: float = 700.0) -> np.ndarray:
    """A constructed counter-movement: unweighting to 0.45 W over 0.3 s, braking and propulsion
    rising to 2.8 W over 0.3 s, then down to zero over 0.12 s."""
    s = np.arange(round(0.3 * RATE_HZ)) * DT_S
    dip = weight_N * (1.0 - 0.55 * np.sin(np.pi * s / 0.3) ** 2)
    s = np.arange(round(0.3 * RATE_HZ)) * DT_S
    push = weight_N * (1.0 + 1.8 * np.sin(0.5 * np.pi * s / 0.3) ** 2)
    fall = 2.8 * weight_N * (1.0 - np.arange(round(0.12 * RATE_HZ)) / (0.12 * RATE_HZ))
    return np.concatenate([dip, push, fall])


def counter_movement_trace(weight_N: float = 700.0, quiet_s: float = 1.5, noise_N: float = 2.0,
                           seed: int = 0, gravity_m_per_s2: float = 9.81) -> np.ndarray:
    """`counter_movement_contact` with quiet stance, a flight 2 v / g long and a landing."""
    contact = counter_movement_contact(weight_N)
    flight_s = round(2.0 * impulse_velocity(contact, weight_N, gravity_m_per_s2) /
                     gravity_m_per_s2, 3)
    return with_flight_and_landing(contact, weight_N, quiet_s, flight_s, seed, noise_N)
