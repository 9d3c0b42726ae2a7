"""What a MuJoCo run measures, from MuJoCo's own sensors: the one measurement of the engine.

`columns` turns the sensor data of B variants of one model structure, (B, n, ns), into the
schema's time-series columns, each (B, n), vectorised over the batch; `finish` makes one
variant's full time series and summary entries from its rows of them (plus the free scenario's
energy bookkeeping and the Hill muscle's columns, per variant). Tendon length and velocity come
from tendon sensors (the force through the compiled model's own polynomial spring law), the
force plate's force/torque sensors give the toe's reaction, joint sensors body height and foot
angle, and site positions the loop closure.
"""

from __future__ import annotations

import functools
import math
import weakref

import numpy as np

from mtc_mujoco.core import takeoff as takeoff_rules
from mtc_mujoco.core.errors import SimulationDiverged, either
from mtc_mujoco.core.geometry import jump_summary
from mtc_mujoco.core.invariants import MAX_LOOP_GAP_M
from mtc_mujoco.core.invariants import loop_closure_text as invariant_loop_text
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.takeoff import Takeoff
from mtc_mujoco.engines.mujoco.quiet import mujoco

# The loop closure is a soft constraint; above this the "rigid" tibia-plate joint has come apart.
MAX_CONSTRAINT_VIOLATION_M = MAX_LOOP_GAP_M["mujoco"]


def stability_limit_s(params: Parameters, model: mujoco.MjModel) -> float:
    """`steps.stability_limit_s` for a compiled model: its own junction bead's mass."""
    from mtc_mujoco.engines.mujoco.steps import (
        BOUND_FRACTION,
        bead_stiffness_N_per_m,
        bound_force_N,
    )

    junction_mass = float(model.body_mass[model.body("junction").id])
    stiffness = float(bead_stiffness_N_per_m(params, bound_force_N(params)))
    return 2.0 * BOUND_FRACTION / math.sqrt(stiffness / junction_mass)


def diverged_text(when_s: float, timestep_s: float) -> str:
    """The one-line message of a diverged run."""
    return (
        f"MuJoCo diverged near t = {when_s:.3f} s at a {timestep_s:g} s step"
        + either("; use ", "a smaller <timestep_s>", "a shorter <duration_s>")
        + " (past 3 pi/(2 omega) Eq. 1 takes the muscle force to zero, the tendon goes slack "
        "and the light junction rings)"
    )


def loop_closure_text(violation_mm: float) -> str:
    """The one-line message of a MuJoCo run whose loop closure came apart."""
    return invariant_loop_text("mujoco", violation_mm, "use a smaller <timestep_s>")


def integrator_name(model: mujoco.MjModel) -> str:
    """The model's integrator without the mjINT_ prefix (e.g. "IMPLICITFAST")."""
    return _integrator_name(int(model.opt.integrator))


@functools.cache
def _integrator_name(code: int) -> str:
    return mujoco.mjtIntegrator(code).name.removeprefix("mjINT_")


# Each model's sensors by name, (address, dimension): a model's structure never changes, so
# the table is made once per model (a sweep's pooled copies live for the whole process).
_SENSOR_TABLES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _sensor_table(model: mujoco.MjModel) -> dict[str, tuple[int, int]]:
    table = _SENSOR_TABLES.get(model)
    if table is None:
        table = _SENSOR_TABLES[model] = {
            model.sensor(i).name: (int(model.sensor_adr[i]), int(model.sensor_dim[i]))
            for i in range(model.nsensor)
        }
    return table


def _address(model: mujoco.MjModel, name: str) -> tuple[int, int]:
    table = _sensor_table(model)
    if name not in table:
        model.sensor(name)  # MuJoCo's own KeyError, naming the valid sensors
    return table[name]


def _sensor(model: mujoco.MjModel, sensordata: np.ndarray, name: str) -> np.ndarray:
    adr, dim = _address(model, name)
    return sensordata[:, adr : adr + dim]


def _achilles_ids(model: mujoco.MjModel) -> tuple[slice | list[int], int]:
    """The tendons of the Achilles: the MJCF's "achilles" and, for the Thelen law, its spline
    pieces "achilles_spline_<k>" (same sites, same length): which tendons they are is structure
    (found once per model), as a slice where they are consecutive (they are in the MJCF), and
    how many there are."""
    ids = _ACHILLES_IDS.get(model)
    if ids is None:
        found = [tid for tid in range(model.ntendon)
                 if (name := model.tendon(tid).name) == "achilles"
                 or name.startswith("achilles_spline_")]
        consecutive = found == list(range(found[0], found[0] + len(found)))
        ids = _ACHILLES_IDS[model] = (
            slice(found[0], found[0] + len(found)) if consecutive else found, len(found))
    return ids


def achilles_pieces(models: list[mujoco.MjModel]) -> np.ndarray:
    """(B, pieces, 4): (dead band, a, b, c) of each piece of each model's Achilles tendon, read
    from the models (their numbers change from variant to variant)."""
    ids, count = _achilles_ids(models[0])  # one structure: the same tendons in every model
    out = np.empty((len(models), count, 4))
    for piece, m in zip(out, models, strict=True):
        piece[:, 0] = m.tendon_lengthspring[ids, 1]
        piece[:, 1] = m.tendon_stiffness[ids]
        piece[:, 2:] = m.tendon_stiffnesspoly[ids]
    return out


_ACHILLES_IDS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _tendon_force(model: mujoco.MjModel, length: np.ndarray) -> np.ndarray:
    """The achilles tendon's passive force from MuJoCo's own polynomial law and dead band."""
    force = np.zeros_like(np.asarray(length, dtype=float))
    for dead, a, b, c in achilles_pieces([model])[0]:
        x = np.maximum(length - dead, 0.0)
        force = force + a * x + b * x**2 + c * x**3
    return force


def _tendon_energy(model: mujoco.MjModel, length: np.ndarray) -> np.ndarray:
    """Its elastic energy, the integral of that force over the stretch."""
    energy = np.zeros_like(np.asarray(length, dtype=float))
    for dead, a, b, c in achilles_pieces([model])[0]:
        x = np.maximum(length - dead, 0.0)
        energy = energy + a * x**2 / 2.0 + b * x**3 / 3.0 + c * x**4 / 4.0
    return energy


def takeoff_index(params: Parameters, model: mujoco.MjModel,
                  sensordata: np.ndarray) -> tuple[int | None, str]:
    """First sample at or past take-off, by the shared rule in `mtc_mujoco.core.takeoff`."""
    reaction = _sensor(model, sensordata, "toe_force")[:, 2]
    angle = _sensor(model, sensordata, "foot_angle")[:, 0]
    clock = _sensor(model, sensordata, "clock")[:, 0]
    found = takeoff_rules.find_takeoff(params, clock, reaction, angle)
    return found.index, found.reason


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
    at which the positions move, while the positions follow the bond graph's closely, so the
    tendon speed is the rate of the sampled length (how far each is from the graph: the docs'
    free-jump page).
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
    model: mujoco.MjModel, sensordata: np.ndarray, params: Parameters,
    data: mujoco.MjData | None = None, tendon_force_N: np.ndarray | None = None,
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


# `columns`' (ns + 7, B, n) block: the sensor data transposed (a row per sensor component),
# then the `EXTREMA`, the columns a summary takes the maximum of (the second and third,
# velocity and power, also the minimum), so that `batch.paper_summaries` reduces them in two
# calls: two sensor rows copied, then the columns computed from the sensors.
EXTREMA = ("toe_reaction_force_N", "tendon_velocity_m_per_s", "tendon_power_W", "tendon_force_N",
           "tendon_elongation_m", "toe_moment_Nm", "constraint_violation_m")
MAXIMA, MINIMA = slice(0, 7), slice(1, 3)  # of the rows `Columns.extrema`
# The time series' columns in their order (the mapping `columns` returns), and the sensor
# (component) of those read as they are
SERIES = ("time_s", "muscle_force_N", "tendon_force_N", "tendon_elongation_m",
          "tendon_velocity_m_per_s", "tendon_power_W", "toe_reaction_force_N", "toe_moment_Nm",
          "body_height_m", "foot_angle_rad", "body_velocity_m_per_s", "constraint_violation_m")
SENSED = {"time_s": ("clock", 0), "muscle_force_N": ("contractile_force", 0),
          "body_height_m": ("body_height", 0), "foot_angle_rad": ("foot_angle", 0),
          "body_velocity_m_per_s": ("body_velocity", 0)}
# Below this stretch [m] a polynomial term with a zero coefficient adds exactly +0 (its power
# of the stretch is finite), so it is left out; above it (a run gone wild) every term is added
TERM_FREE_STRETCH_M = 1e100


class Columns(dict):
    """`columns`' mapping, name -> (B, n) column in `SERIES` order, every column a row of one
    block; ``extrema``: its rows `EXTREMA` (the block's last seven)."""

    def __init__(self, block: np.ndarray, rows: dict[str, np.ndarray]):
        super().__init__(zip(SERIES, map(rows.__getitem__, SERIES), strict=True))
        self.extrema = block[-len(EXTREMA):]


def _rows(model: mujoco.MjModel) -> dict[str, int]:
    """The block's row of each sensor (its first component), of each sensed column and of the
    `EXTREMA` (made once a model)."""
    rows = _ROWS.get(model)
    if rows is None:
        table = _sensor_table(model)
        rows = {name: adr for name, (adr, _) in table.items()}
        rows.update((name, table[sensor][0] + k) for name, (sensor, k) in SENSED.items())
        rows.update((name, model.nsensordata + k) for k, name in enumerate(EXTREMA))
        _ROWS[model] = rows
    return rows


_ROWS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def columns(models: list[mujoco.MjModel], sensordata: np.ndarray) -> Columns:
    """The schema's columns and MuJoCo's extras, each (B, n), from (B, n, ns) sensor data of B
    variants of one structure (one row each, sampled at t_k before step k).

    The sensor data is transposed once, so that every column is contiguous (`Columns`); the
    tendon force is each model's own dead-band polynomial (summed over the Thelen spline's
    pieces), the loop closure the distance between the ankle's two sites."""
    at = _rows(models[0])
    count, n, sensors = sensordata.shape
    block = np.empty((sensors + len(EXTREMA), count, n))
    block[:sensors] = sensordata.transpose(2, 0, 1)
    row = dict(zip(EXTREMA, block[sensors:], strict=True))
    for name in SENSED:
        row[name] = block[at[name]]
    # The force plate is the sensor's body: positive z is the ground pushing the toe up.
    row["toe_reaction_force_N"][:] = block[at["toe_force"] + 2]
    row["tendon_velocity_m_per_s"][:] = block[at["achilles_velocity"]]
    length = block[at["achilles_length"]]
    pieces = achilles_pieces(models)
    _tendon_force_into(row["tendon_force_N"], length, pieces)
    np.multiply(row["tendon_force_N"], row["tendon_velocity_m_per_s"], out=row["tendon_power_W"])
    np.subtract(length, pieces[:, :1, 0], out=row["tendon_elongation_m"])
    # The torque sensor reports what the ground must supply; the moment the forces on the
    # plate exert about the toe (plantar-flexing positive, +y) is its negative.
    np.negative(block[at["toe_torque"] + 1], out=row["toe_moment_Nm"])
    tibia, foot = at["ankle_tibia_pos"], at["ankle_foot_pos"]
    gap = block[tibia : tibia + 3] - block[foot : foot + 3]  # (3, B, n)
    # np.linalg.norm's own sum of squares (in the same order), without its checks
    np.sqrt(np.add.reduce(gap * gap, axis=0), out=row["constraint_violation_m"])
    return Columns(block, row)


def _tendon_force_into(force: np.ndarray, length: np.ndarray, pieces: np.ndarray) -> None:
    """`_tendon_force` of (B, n) lengths into ``force``, (B, pieces, 4) `achilles_pieces`: the
    same terms added in the same order (0 + a x + b x^2 + c x^3 a piece), but for those whose
    coefficient is zero in every model, which add exactly +0 below `TERM_FREE_STRETCH_M`."""
    force.fill(0.0)
    numbers = pieces.tolist()
    for k, (dead, a, b, c) in enumerate(pieces.transpose(1, 2, 0)[:, :, :, None]):  # (B, 1) each
        none = [all(model[k][j] == 0.0 for model in numbers) for j in (1, 2, 3)]
        x = np.maximum(length - dead, 0.0)
        if any(none) and not np.maximum.reduce(x, axis=None) <= TERM_FREE_STRETCH_M:
            none = [False, False, False]  # (NaN compares false: every term then too)
        for coefficient, power, skip in ((a, 1, none[0]), (b, 2, none[1]), (c, 3, none[2])):
            if not skip:
                force += coefficient * (x if power == 1 else x**power)


def engine_entries(plan: RunPlan, model: mujoco.MjModel, violation_mm: float) -> dict:
    """The MuJoCo entries of a summary: integrator, loop-closure gap [mm], stability bound [s]."""
    return {
        "integrator": integrator_name(model),
        "constraint_violation_max_mm": violation_mm,
        "stability_limit_timestep_s": plan.stability_limit_s,
    }


def finish(plan: RunPlan, model: mujoco.MjModel, sensordata: np.ndarray, takeoff: Takeoff,
           data: mujoco.MjData | None = None, ts: dict | None = None) -> tuple[dict, dict]:
    """(time series, engine summary entries) of one finished variant: its `columns` (``ts``, or
    computed here from its (n, ns) sensor rows), the free scenario's energy bookkeeping, the
    Hill muscle's columns and the jump summary. SimulationDiverged if the loop closure opened.
    """
    params = plan.params
    if ts is None:
        ts = {name: column[0] for name, column in columns([model], sensordata[None]).items()}
    violation_mm = float(np.max(ts["constraint_violation_m"]) * 1e3)
    entries = engine_entries(plan, model, violation_mm)
    if plan.scenario == "free":
        # (the tendon force from the same lengths as the column's: passed, not redone)
        ts.update(free_measurements(model, sensordata, params, data, ts["tendon_force_N"]))
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.mujoco.hill import check_bead_mode, hill_measurements

        ts.update(hill_measurements(
            params, ts,
            _sensor(model, sensordata, "muscle_length")[:, 0],
            _sensor(model, sensordata, "muscle_velocity")[:, 0],
            _sensor(model, sensordata, "contractile_force")[:, 0],
            plan.scenario == "free",
            plan.drive,
            plan.times if plan.drive.is_table else None,
        ))
        bead = float(model.body_mass[model.body("junction").id])
        check_bead_mode(params, ts, float(model.opt.timestep), bead)
    if plan.scenario == "free":
        entries.update(jump_summary(params, ts, takeoff, plan.drive))
    if violation_mm > MAX_CONSTRAINT_VIOLATION_M * 1e3:
        raise SimulationDiverged(loop_closure_text(violation_mm))
    return ts, entries
