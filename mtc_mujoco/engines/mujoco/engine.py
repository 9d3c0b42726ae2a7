"""Run the MuJoCo model under Eq. 1 and measure it with MuJoCo's own sensors.

Every output comes from MuJoCo: tendon length and velocity sensors (the force through the
compiled model's own polynomial spring law), the force plate's force/torque sensors, joint
sensors for body height and foot angle, and site positions for the loop closure.
"""

from __future__ import annotations

import functools
import math
import threading
import weakref
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from mtc_mujoco.core import takeoff as takeoff_rules
from mtc_mujoco.core.geometry import jump_summary
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.run_options import check_resolved_run, time_grid
from mtc_mujoco.core.takeoff import Takeoff  # defined once there, for both engines
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.core.validation import ArgumentError, RunFailure
from mtc_mujoco.engines.mujoco.controller import control_sequence
from mtc_mujoco.engines.mujoco.model import (
    default_timestep_s,
    junction_mass_kg,
    variant_model,
)

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CHUNK_S = 0.01  # the free scenario is rolled out in chunks of this length to stop at take-off
# The loop closure is a soft constraint; above this the "rigid" tibia-plate joint has come apart.
MAX_CONSTRAINT_VIOLATION_M = 1e-4


class SimulationDiverged(RunFailure):
    """The run went unstable; the message says what to change."""


def stability_limit_s(params: Parameters, model: mujoco.MjModel) -> float:
    """Largest step refused above: 1.8 / omega_max, 10 % inside the explicit limit 2 / omega.

    MuJoCo's integrators treat spring stiffness explicitly, so the stiffest mode, the junction
    bead (mass m_j) between the tendon (stiffness g'(x) at the largest force) and the muscle
    spring, bounds the step: omega_max = sqrt((g'(x_max) + k_m) / m_j). For the free scenario's
    0.05 kg bead 2 / omega_max = 0.996 ms (a 1 ms step does diverge); for the paper scenario's
    0.5 kg bead 3.15 ms.
    """
    junction_mass = float(model.body_mass[model.body("junction").id])
    return _stability_limit(params, junction_mass)


def stability_limit_for(params: Parameters, scenario: str = "paper") -> float:
    """`stability_limit_s` without a model: the scenario's junction bead from `params`."""
    return _stability_limit(params, junction_mass_kg(params, scenario))


def _stability_limit(params: Parameters, junction_mass_kg: float) -> float:
    law = tendon_law(params)
    force_max = params.force_offset_N + params.force_amplitude_N
    stiffness = float(law.stiffness(law.elongation(force_max))) + params.muscle_stiffness_N_per_m
    return 1.8 / math.sqrt(stiffness / junction_mass_kg)


def diverged_text(when_s: float, timestep_s: float) -> str:
    """The one-line message of a diverged run."""
    return (
        f"MuJoCo diverged near t = {when_s:.3f} s at a {timestep_s:g} s step; use a "
        "smaller <timestep_s>, or a shorter <duration_s> (past 3 pi/(2 omega) Eq. 1 takes the "
        "muscle force to zero, the tendon goes slack and the light junction rings)"
    )


def loop_closure_text(violation_mm: float) -> str:
    """The one-line message of a run whose loop closure came apart."""
    return (
        f"the tibia-plate loop closure opened by {violation_mm:.3f} mm (limit "
        f"{MAX_CONSTRAINT_VIOLATION_M * 1e3:g} mm); use a smaller <timestep_s>"
    )


def integrator_name(model: mujoco.MjModel) -> str:
    """The model's integrator without the mjINT_ prefix (e.g. "IMPLICITFAST")."""
    return _integrator_name(int(model.opt.integrator))


@functools.cache
def _integrator_name(code: int) -> str:
    return mujoco.mjtIntegrator(code).name.removeprefix("mjINT_")


# Each model's sensors by name, (address, dimension): a model's structure never changes, so
# the table is made once per model (a sweep's pooled copies live for the whole process).
_SENSOR_TABLES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _sensor(model: mujoco.MjModel, sensordata: np.ndarray, name: str) -> np.ndarray:
    table = _SENSOR_TABLES.get(model)
    if table is None:
        table = _SENSOR_TABLES[model] = {
            model.sensor(i).name: (int(model.sensor_adr[i]), int(model.sensor_dim[i]))
            for i in range(model.nsensor)
        }
    if name not in table:
        model.sensor(name)  # MuJoCo's own KeyError, naming the valid sensors
    adr, dim = table[name]
    return sensordata[:, adr : adr + dim]


def _achilles_pieces(model: mujoco.MjModel):
    """(dead band, a, b, c) of each piece of the Achilles tendon: the MJCF's "achilles" and,
    for the Thelen law, its spline pieces "achilles_spline_<k>" (same sites, same length)."""
    ids = _ACHILLES_IDS.get(model)
    if ids is None:  # which tendons they are is structure (made once per model); their numbers
        ids = _ACHILLES_IDS[model] = [  # are read each time
            tid
            for tid in range(model.ntendon)
            if (name := model.tendon(tid).name) == "achilles"
            or name.startswith("achilles_spline_")
        ]
    pieces = []
    for tid in ids:
        b, c = model.tendon_stiffnesspoly[tid]
        pieces.append((model.tendon_lengthspring[tid, 1], model.tendon_stiffness[tid], b, c))
    return pieces


_ACHILLES_IDS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _tendon_force(model: mujoco.MjModel, length: np.ndarray) -> np.ndarray:
    """The achilles tendon's passive force from MuJoCo's own polynomial law and dead band."""
    force = np.zeros_like(np.asarray(length, dtype=float))
    for dead, a, b, c in _achilles_pieces(model):
        x = np.maximum(length - dead, 0.0)
        force = force + a * x + b * x**2 + c * x**3
    return force


def _tendon_energy(model: mujoco.MjModel, length: np.ndarray) -> np.ndarray:
    """Its elastic energy, the integral of that force over the stretch."""
    energy = np.zeros_like(np.asarray(length, dtype=float))
    for dead, a, b, c in _achilles_pieces(model):
        x = np.maximum(length - dead, 0.0)
        energy = energy + a * x**2 / 2.0 + b * x**3 / 3.0 + c * x**4 / 4.0
    return energy


def _check_run(model, data, times, sensordata):
    clock = _sensor(model, sensordata, "clock")[:, 0]
    bad = data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
    off = ~np.isclose(clock, times, rtol=0, atol=1e-9) | ~np.all(np.isfinite(sensordata), axis=1)
    if bad or np.any(off):
        # MuJoCo resets the state when it diverges, so the clock jumps back there.
        when = float(times[np.argmax(off)]) if np.any(off) else float(times[-1])
        raise SimulationDiverged(diverged_text(when, model.opt.timestep))


def _rollout(params, model, data, state, times):
    controls = control_sequence(params, times)
    states, sensordata = rollout.rollout(model, data, state[None], controls[None])
    return states[0], sensordata[0]


def takeoff_index(params, model, sensordata) -> tuple[int | None, str]:
    """First sample at or past take-off, by the shared rule in `mtc_mujoco.core.takeoff`."""
    reaction = _sensor(model, sensordata, "toe_force")[:, 2]
    angle = _sensor(model, sensordata, "foot_angle")[:, 0]
    clock = _sensor(model, sensordata, "clock")[:, 0]
    found = takeoff_rules.find_takeoff(params, clock, reaction, angle)
    return found.index, found.reason


@dataclass
class RunSetup:
    """Everything a rollout needs: the compiled model, its start state, the sample times."""

    params: Parameters
    scenario: str
    model: mujoco.MjModel
    data: mujoco.MjData
    state: np.ndarray  # FULLPHYSICS state at t = 0 (the keyframe `start`)
    times: np.ndarray  # t_k at which the sensors are read (before step k)
    stability_limit_s: float

    @property
    def controls(self) -> np.ndarray:
        """Controls (n, 1) at the sample times: Eq. 1's tension [N], or the Hill activation."""
        return control_sequence(self.params, self.times)


@functools.lru_cache(maxsize=32)
def _compiled(params: Parameters, scenario: str, timestep_s: float) -> mujoco.MjModel:
    # A copy of the structure's compiled template with the numbers written in (bit-identical to
    # a spec compile, a third of its cost); a model is never mutated here.
    return variant_model(params, scenario, timestep_s)


_thread_data = threading.local()


def _data_for(model: mujoco.MjModel) -> mujoco.MjData:
    """One MjData per cached model and thread, reset before each run (a new one costs ~0.4 ms,
    a tenth of a paper run). mj_resetDataKeyframe clears every field, warm start and warning
    counters included, so a reused MjData gives bit-identical runs."""
    cache = getattr(_thread_data, "by_model", None)
    if cache is None:
        cache = _thread_data.by_model = {}
    entry = cache.get(id(model))
    if entry is None or entry[0] is not model:
        if len(cache) >= 32:
            cache.clear()
        entry = cache[id(model)] = (model, mujoco.MjData(model))
    return entry[1]


def prepare_run(
    params: Parameters,
    scenario: str = "paper",
    duration_s: float | None = None,
    timestep_s: float | None = None,
) -> RunSetup:
    """Compile (or reuse) the model, check the step against the stability bound, set the start."""
    duration_s = duration_s or params.half_period_s
    limit = stability_limit_for(params, scenario)
    if timestep_s is None:  # the default, unless these parameters need a finer one
        timestep_s = min(default_timestep_s(scenario, params), limit)
    if timestep_s > limit:
        raise ArgumentError(
            f"<timestep_s> {timestep_s:g} s is above the stability bound {limit:.3g} s for "
            "this tendon stiffness and junction mass; use a smaller <timestep_s>"
        )
    check_resolved_run("mujoco", scenario, duration_s, timestep_s)
    model = _compiled(params, scenario, timestep_s)
    data = _data_for(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, state, STATE_SPEC)
    times = time_grid(duration_s, timestep_s)
    return RunSetup(params, scenario, model, data, state, times, limit)


def simulate_compiled(
    params: Parameters,
    scenario: str = "paper",
    duration_s: float | None = None,
    timestep_s: float | None = None,
) -> tuple[dict[str, np.ndarray], dict, dict]:
    """One run on its own model (a copy of its structure's template): time series,
    engine-specific summary entries, and arrays for rendering (qpos at t_k). For what the batch
    path's default template cannot express by numbers alone (`mujoco_model.needs_own_model`: the
    Hill actuator, the Thelen tendon's spline pieces)."""
    setup = prepare_run(params, scenario, duration_s, timestep_s)
    model, data, state, times = setup.model, setup.data, setup.state, setup.times
    if scenario == "paper":
        states, sensordata = _rollout(params, model, data, state, times)
        _check_run(model, data, times, sensordata)
        qpos = _qpos_at_sensor_times(model, state, states)
        takeoff = Takeoff(float("nan"), "none")
    else:
        sensordata, qpos, takeoff = _rollout_to_takeoff(params, model, data, state, times)
    return finish_run(setup, sensordata, qpos, takeoff)


def finish_run(setup: RunSetup, sensordata, qpos, takeoff: Takeoff, data=None):
    """Measurements, summary entries and the loop-closure check for a finished rollout."""
    params, model = setup.params, setup.model
    ts = measurements(model, sensordata)
    extras = {
        "integrator": integrator_name(model),
        "constraint_violation_max_mm": float(np.max(ts["constraint_violation_m"]) * 1e3),
        "stability_limit_timestep_s": setup.stability_limit_s,
    }
    if setup.scenario == "free":
        # (the tendon force from the same lengths as `measurements`' column: passed, not redone)
        ts.update(free_measurements(model, sensordata, params, data, ts["tendon_force_N"]))
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.mujoco.hill import hill_measurements

        ts.update(
            hill_measurements(
                params,
                ts,
                _sensor(model, sensordata, "muscle_length")[:, 0],
                _sensor(model, sensordata, "muscle_velocity")[:, 0],
                _sensor(model, sensordata, "contractile_force")[:, 0],
                setup.scenario == "free",
            )
        )
    if setup.scenario == "free":
        extras.update(jump_summary(params, ts, takeoff))
    if extras["constraint_violation_max_mm"] > MAX_CONSTRAINT_VIOLATION_M * 1e3:
        raise SimulationDiverged(loop_closure_text(extras["constraint_violation_max_mm"]))
    return ts, extras, {"qpos": qpos}


def _qpos_at_sensor_times(model, initial_state, states):
    """Positions at t_k (sensors are computed before step k; states are stored after it)."""
    full = np.concatenate([initial_state[None], states[:-1]])
    return full[:, 1 : 1 + model.nq].copy()  # FULLPHYSICS state = [time, qpos, qvel, ...]


def _rollout_to_takeoff(params, model, data, state, times):
    chunk = max(1, int(round(CHUNK_S / model.opt.timestep)))
    pieces, positions = [], []
    for start in range(0, len(times), chunk):
        span = times[start : start + chunk]
        states, sensordata = _rollout(params, model, data, state, span)
        _check_run(model, data, span, sensordata)
        qpos = _qpos_at_sensor_times(model, state, states)
        index, reason = takeoff_index(params, model, sensordata)
        if index is not None:
            pieces.append(sensordata[: index + 1])
            positions.append(qpos[: index + 1])
            takeoff = Takeoff(float(span[index]), reason, start + index)
            return np.concatenate(pieces), np.concatenate(positions), takeoff
        pieces.append(sensordata)
        positions.append(qpos)
        state = states[-1]
    return np.concatenate(pieces), np.concatenate(positions), Takeoff(float("nan"), "none")


def measurements(model, sensordata) -> dict[str, np.ndarray]:
    """The schema's columns (plus extras) from a rollout's sensor data, one row per t_k."""
    length = _sensor(model, sensordata, "achilles_length")[:, 0]
    velocity = _sensor(model, sensordata, "achilles_velocity")[:, 0]
    force = _tendon_force(model, length)
    slack = model.tendon_lengthspring[model.tendon("achilles").id, 1]
    gap = _sensor(model, sensordata, "ankle_tibia_pos") - _sensor(
        model, sensordata, "ankle_foot_pos"
    )
    return {
        "time_s": _sensor(model, sensordata, "clock")[:, 0].copy(),
        "muscle_force_N": _sensor(model, sensordata, "contractile_force")[:, 0].copy(),
        "tendon_force_N": force,
        "tendon_elongation_m": length - slack,
        "tendon_velocity_m_per_s": velocity.copy(),
        "tendon_power_W": force * velocity,
        # The force plate is the sensor's body: positive z is the ground pushing the toe up.
        "toe_reaction_force_N": _sensor(model, sensordata, "toe_force")[:, 2].copy(),
        # The torque sensor reports what the ground must supply; the moment the forces on the
        # plate exert about the toe (plantar-flexing positive, +y) is its negative.
        "toe_moment_Nm": -_sensor(model, sensordata, "toe_torque")[:, 1],
        "body_height_m": _sensor(model, sensordata, "body_height")[:, 0].copy(),
        "foot_angle_rad": _sensor(model, sensordata, "foot_angle")[:, 0].copy(),
        "body_velocity_m_per_s": _sensor(model, sensordata, "body_velocity")[:, 0].copy(),
        # np.linalg.norm's own sum of squares (in the same order), without its checks
        "constraint_violation_m": np.sqrt(np.add.reduce(gap * gap, axis=1)),
    }


def _mass_matrix(model: mujoco.MjModel, data: mujoco.MjData | None = None) -> np.ndarray:
    """The joint-space mass matrix; constant for these joints (a hinge about a fixed axis and
    sliders), so kinetic energy is 1/2 qvel M qvel with qvel from the sensors. `data` (reset
    here to qpos0) saves making one (~0.5 ms)."""
    if data is None:
        data = mujoco.MjData(model)
    else:
        mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return full


def tendon_rate_from_length(times_s: np.ndarray, length_m: np.ndarray) -> np.ndarray:
    """d(length)/dt by central differences (second order; one-sided at the two ends) [m/s].

    In the free scenario the junction bead's mode sits at omega dt ~ 1.6 of the default step,
    near the symplectic Euler's limit 2. There the integrator's velocity state is not the rate
    at which the positions move: MuJoCo's tendon length stays within 1.2 um of the bond graph's
    while its tendon velocity sensor reads up to 24 % of the peak speed off (Table 1, from
    rest). The rate of the measured length is within 3.4 % of the graph's.
    """
    if len(length_m) < 2:
        return np.zeros_like(length_m)
    return _gradient(np.asarray(times_s, dtype=float), np.asarray(length_m, dtype=float))


def _gradient(x: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``np.gradient(f, x)`` for 1-D float arrays of >= 2 samples (edge_order 1), with numpy's
    own operations in its order, so the same bits, without its general-case bookkeeping
    (most of its cost on a run's few hundred samples; a free sweep calls it per variant)."""
    dx = x[1:] - x[:-1]
    out = np.empty_like(f)
    if (dx == dx[0]).all():  # numpy's test for uniform spacing
        h = dx[0]
        out[1:-1] = (f[2:] - f[:-2]) / (2.0 * h)
        first = last = h
    else:
        dx1, dx2 = dx[:-1], dx[1:]
        a = -(dx2) / (dx1 * (dx1 + dx2))
        b = (dx2 - dx1) / (dx1 * dx2)
        c = dx1 / (dx2 * (dx1 + dx2))
        out[1:-1] = a * f[:-2] + b * f[1:-1] + c * f[2:]
        first, last = dx[0], dx[-1]
    out[0] = (f[1] - f[0]) / first
    out[-1] = (f[-1] - f[-2]) / last
    return out


def free_measurements(
    model, sensordata, params: Parameters, data=None, tendon_force_N=None
) -> dict[str, np.ndarray]:
    """Energy-bookkeeping columns of the free scenario, from MuJoCo's sensors and model.

    muscle_work_J is cumulative: sum F_k (L_m(t_k) - L_m(t_k+1)), exact for the force held over
    each step (the controls are a zero-order hold); from lengths, so the junction bead's ringing
    in the speed sensor does not alias into it. `tendon_force_N`: the tendon force at these
    samples if already measured (`measurements`), else computed here from the same lengths.
    """
    names = ("foot_rate", "body_velocity", "slot_rate", "junction_x_rate", "junction_z_rate")
    qvel = np.column_stack([_sensor(model, sensordata, n)[:, 0] for n in names])
    kinetic = 0.5 * np.einsum("ki,ij,kj->k", qvel, _mass_matrix(model, data), qvel)
    force = _sensor(model, sensordata, "contractile_force")[:, 0]
    shortening = -_sensor(model, sensordata, "muscle_velocity")[:, 0]
    length = _sensor(model, sensordata, "achilles_length")[:, 0]
    mid = model.tendon("muscle").id
    muscle = _sensor(model, sensordata, "muscle_length")[:, 0]
    stretch = muscle - model.tendon_lengthspring[mid, 0]
    height = _sensor(model, sensordata, "body_height")[:, 0]
    speed = tendon_rate_from_length(_sensor(model, sensordata, "clock")[:, 0], length)
    return {
        # The tendon's speed as the rate of its length (central differences, one-sided at the
        # ends), the sensor's reading kept beside it; see `tendon_rate_from_length`.
        "tendon_velocity_m_per_s": speed,
        "tendon_power_W": (
            _tendon_force(model, length) if tendon_force_N is None else tendon_force_N
        ) * speed,
        "tendon_velocity_sensor_m_per_s": _sensor(model, sensordata, "achilles_velocity")[
            :, 0
        ].copy(),
        "body_velocity_m_per_s": qvel[:, 1].copy(),
        "muscle_shortening_speed_m_per_s": shortening,
        "muscle_tension_N": force + model.tendon_stiffness[mid] * stretch,
        "kinetic_energy_J": kinetic,
        "gravity_energy_J": params.body_weight_N * height,
        "tendon_energy_J": _tendon_energy(model, length),
        "muscle_spring_energy_J": 0.5 * model.tendon_stiffness[mid] * stretch**2,
        "muscle_work_J": np.concatenate([[0.0], np.cumsum(-force[:-1] * np.diff(muscle))]),
    }
