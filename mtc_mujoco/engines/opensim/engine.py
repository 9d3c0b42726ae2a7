"""Run the OpenSim model (`engines.opensim.model`) under its drive (Eq. 1 or a table) and
measure it through OpenSim.

Runs step OpenSim's error-controlled Runge-Kutta-Merson integrator (`opensim.Manager`) from sample
to sample of the shared time grid (`core.run_options.time_grid`); each sample is realised to
Acceleration and measured with OpenSim's own calls (station positions and velocities, the
Achilles force, the actuation, the toe hinge's reaction, coordinates, kinetic energy). OpenSim's
Python API has no event handler, so a free run stops at the first sample at or past take-off
(`core.takeoff.find_takeoff`) and the event is interpolated between the last two samples, as for
MuJoCo. The paper scenario's toe moment is I_fp * theta'', the moment the held plate absorbs. The
Hill muscle is read through OpenSim's muscle and turned back into the package's rigidly pennate
fibre (l_f = L l_opt, v_f = V v_max l_opt, F_CE = active force / cos(alpha)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.energy import cumulative_trapezoid
from mtc_mujoco.core.errors import SimulationDiverged, either
from mtc_mujoco.core.geometry import jump_summary
from mtc_mujoco.core.invariants import MAX_LOOP_GAP_M, loop_closure_text
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import TIMESERIES_COLUMNS
from mtc_mujoco.core.takeoff import Takeoff, find_takeoff
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.engines.opensim import INTEGRATOR_ACCURACY
from mtc_mujoco.engines.opensim.model import (
    COORDINATES,
    build_model,
    knee_in_tibia,
    vec3,
)
from mtc_mujoco.engines.opensim.muscle import MUSCLE_NAME
from mtc_mujoco.engines.opensim.quiet import osim

# What to change when the integration fails and the caller has no window to shorten
NEARER = "bring the parameters you set nearer the defaults"

INTEGRATOR = "RungeKuttaMerson"
CONSTRAINT_TOLERANCE = 1e-10  # loop-closure projection tolerance (m)
# Columns of the free scenario beyond the schema (the energy bookkeeping, as the other engines).
FREE_COLUMNS = (
    "muscle_shortening_speed_m_per_s",
    "muscle_tension_N",
    "kinetic_energy_J",
    "gravity_energy_J",
    "tendon_energy_J",
    "muscle_spring_energy_J",
)


@dataclass
class Handles:
    """The components of an initialised model that a measurement reads, found by name (so a model
    loaded from an .osim file works the same as a freshly built one)."""

    params: Parameters
    model: osim.Model
    foot: osim.Body
    junction: osim.Body
    tibia: osim.Body
    ankle_pin: osim.Body
    toe: osim.Joint
    coordinates: dict[str, osim.Coordinate]
    achilles: osim.ExpressionBasedPointToPointForce
    actuator: osim.PointToPointActuator | None  # Eq. 1's force source
    muscle: osim.DeGrooteFregly2016Muscle | None  # the Hill muscle
    held_inertia_kg_m2: float
    muscle_rest_length_m: float  # the parallel spring's rest length (the drive's start)

    @classmethod
    def of(cls, model: osim.Model, params: Parameters, scenario: str,
           drive: Drive = EQUATION_ONE) -> Handles:
        """Look the components up in `model` (built for, or loaded from, `scenario`)."""
        bodies, forces = model.getBodySet(), model.getForceSet()
        coordinates = model.getCoordinateSet()
        return cls(
            params=params,
            model=model,
            foot=bodies.get("foot"),
            junction=bodies.get("junction"),
            tibia=bodies.get("tibia"),
            ankle_pin=bodies.get("ankle_pin"),
            toe=model.getJointSet().get("toe_hinge"),
            coordinates={name: coordinates.get(name) for name in COORDINATES},
            achilles=osim.ExpressionBasedPointToPointForce.safeDownCast(forces.get("achilles")),
            actuator=_find(forces, "contractile_element", osim.PointToPointActuator),
            muscle=_find(forces, MUSCLE_NAME, osim.DeGrooteFregly2016Muscle),
            held_inertia_kg_m2=params.force_plate_inertia_kg_m2 if scenario == "paper" else 0.0,
            muscle_rest_length_m=float(drive.muscle_rest_length_m(params)),
        )


def _find(forces: osim.ForceSet, name: str, kind: Any) -> Any:
    """The force ``name`` of the model's ForceSet as ``kind``, or None if the model has none."""
    return kind.safeDownCast(forces.get(name)) if forces.contains(name) else None


def _np(v: osim.Vec3) -> np.ndarray:
    return np.array([v.get(0), v.get(1), v.get(2)])


def _line(body_a: osim.Body, point_a: osim.Vec3, body_b: osim.Body, point_b: osim.Vec3,
          state: osim.State) -> tuple[float, float]:
    """Length (m) and lengthening rate (m/s) of the line from a point on a to a point on b."""
    pa = body_a.findStationLocationInGround(state, point_a)
    pb = body_b.findStationLocationInGround(state, point_b)
    va = body_a.findStationVelocityInGround(state, point_a)
    vb = body_b.findStationVelocityInGround(state, point_b)
    line = _np(pb) - _np(pa)
    length = float(np.linalg.norm(line))
    return length, float(line @ (_np(vb) - _np(va))) / length


def measure(h: Handles, state: osim.State) -> dict[str, float]:
    """One row of the schema's columns and the energy columns (SI units) from a state realised
    to Acceleration."""
    p = h.params
    tendon_length, tendon_rate = _line(h.foot, vec3(-p.toe_to_heel_m), h.junction, vec3(), state)
    muscle_length, muscle_rate = _line(h.junction, vec3(), h.tibia, knee_in_tibia(p), state)
    tension = float(h.achilles.getForceMagnitude(state))
    theta = h.coordinates["toe_plantarflexion"]
    reaction = h.toe.calcReactionOnChildExpressedInGround(state).get(1)  # (moment, force)
    height = float(h.coordinates["tibia_ty"].getValue(state))
    elongation = tendon_length - p.tendon_slack_length_m
    ankle = _np(h.foot.findStationLocationInGround(state, vec3(-p.toe_to_ankle_m)))
    row = {
        "time_s": float(state.getTime()),
        "tendon_force_N": tension,
        "tendon_elongation_m": elongation,
        "tendon_velocity_m_per_s": tendon_rate,
        "tendon_power_W": tension * tendon_rate,
        "toe_reaction_force_N": float(reaction.get(1)),  # along Y, up
        "toe_moment_Nm": h.held_inertia_kg_m2 * float(theta.getAccelerationValue(state)),
        "body_height_m": height,
        "foot_angle_rad": float(theta.getValue(state)),
        "body_velocity_m_per_s": float(h.coordinates["tibia_ty"].getSpeedValue(state)),
        "ankle_slot_x_m": float(h.coordinates["ankle_slot_tx"].getValue(state)),
        "junction_x_m": float(h.coordinates["junction_tx"].getValue(state)),
        "junction_z_m": float(h.coordinates["junction_ty"].getValue(state)),
        "constraint_violation_m": float(
            np.linalg.norm(ankle - _np(h.ankle_pin.getPositionInGround(state)))
        ),
        "muscle_shortening_speed_m_per_s": -muscle_rate,
        "kinetic_energy_J": float(h.model.getMatterSubsystem().calcKineticEnergy(state)),
        "gravity_energy_J": p.body_weight_N * height,
        "tendon_energy_J": float(tendon_law(p).energy(elongation)),
    }
    if h.muscle is not None:
        return row | _hill_row(h, h.muscle, state, elongation)
    assert h.actuator is not None, "the model has neither the Hill muscle nor Eq. 1's source"
    force = -float(h.actuator.getActuation(state))  # a tension pulls: a negative actuation
    stretch = muscle_length - h.muscle_rest_length_m
    return row | {
        "muscle_force_N": force,
        "muscle_tension_N": force + p.muscle_stiffness_N_per_m * stretch,
        "muscle_spring_energy_J": 0.5 * p.muscle_stiffness_N_per_m * stretch**2,
    }


def _hill_row(h: Handles, muscle: osim.DeGrooteFregly2016Muscle, state: osim.State,
             elongation_m: float) -> dict[str, float]:
    """The Hill muscle's columns (those of the bond graph's Hill muscle) from OpenSim's muscle,
    in the package's rigidly pennate terms (see the module docstring)."""
    from mtc_mujoco.engines.graphs.hill_graphs import belly_length_m

    m = muscle_law.HillMuscle(h.params)
    fibre = float(muscle.getNormalizedFiberLength(state)) * m.l_opt_m
    fibre_velocity = float(muscle.getNormalizedFiberVelocity(state)) * m.v_max_m_per_s
    contractile = float(muscle.getActiveFiberForce(state)) / m.cos_alpha
    line_force = float(muscle.getTendonForce(state))
    return {
        "muscle_force_N": line_force,
        "muscle_tension_N": line_force,
        "muscle_spring_energy_J": float(m.passive_energy_J(fibre)),
        "fibre_length_m": fibre,
        "fibre_velocity_m_per_s": fibre_velocity,
        "contractile_force_N": contractile,
        "activation": float(muscle.getActivation(state)),
        "muscle_tendon_length_m": h.params.tendon_slack_length_m
        + elongation_m
        + float(belly_length_m(m, fibre)),
        "contractile_power_W": -contractile * fibre_velocity,
    }


def _manager(model: osim.Model, state: osim.State, accuracy: float) -> osim.Manager:
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    manager.setIntegratorConstraintTolerance(CONSTRAINT_TOLERANCE)
    manager.setRecordStatesTrajectory(False)
    manager.setWriteToStorage(False)
    manager.setPerformAnalyses(False)
    state.setTime(0.0)
    manager.initialize(state)
    return manager


def run_rows(h: Handles, scenario: str, times: np.ndarray,
             accuracy: float) -> tuple[list[dict[str, float]], Takeoff]:
    """Integrate sample by sample; (rows, take-off). The free run stops at take-off."""
    model = h.model
    state = model.initSystem()
    manager = _manager(model, state, accuracy)
    model.realizeAcceleration(state)
    rows = [measure(h, state)]
    for k in range(1, len(times)):
        state = manager.integrate(float(times[k]))
        model.realizeAcceleration(state)
        row = measure(h, state)
        if not all(np.isfinite(v) for v in row.values()):
            raise SimulationDiverged(
                f"OpenSim diverged near t = {times[k]:.4f} s"
                + either("; ", "use a shorter <duration_s>", NEARER)
            )
        rows.append(row)
        if scenario == "free":
            found = find_takeoff(
                h.params, [row["time_s"]], [row["toe_reaction_force_N"]], [row["foot_angle_rad"]]
            )
            if found.reason != "none":
                return rows, Takeoff(row["time_s"], found.reason, k)
    return rows, Takeoff(float("nan"), "none")


def simulate_opensim(
    plan: RunPlan,
    model: osim.Model | None = None,
    accuracy: float = INTEGRATOR_ACCURACY,
) -> tuple[dict[str, np.ndarray], dict[str, Any], dict[str, Any]]:
    """(time series, engine summary entries, extras) on the plan's grid 0, dt, ..., like the
    bond graph (the plan's step is the output grid; the integrator chooses its own steps).

    `model` may be one loaded from an .osim file written for the same params and scenario (its
    default state is the start). extras holds the model.
    """
    params, scenario, times = plan.params, plan.scenario, plan.times
    model = model or build_model(params, scenario, plan.drive, float(times[-1]))
    rows, takeoff = run_rows(Handles.of(model, params, scenario, plan.drive), scenario, times,
                             accuracy)
    order = list(TIMESERIES_COLUMNS) + [key for key in rows[0] if key not in TIMESERIES_COLUMNS]
    ts = {key: np.array([row[key] for row in rows]) for key in order}
    if scenario == "free":
        # the work of what pulls: Eq. 1's source, or the Hill muscle's contractile element
        power = (
            ts["contractile_power_W"]
            if params.muscle_model == "hill"
            else ts["muscle_force_N"] * ts["muscle_shortening_speed_m_per_s"]
        )
        ts["muscle_work_J"] = cumulative_trapezoid(power, ts["time_s"])
    else:
        for column in FREE_COLUMNS:
            del ts[column]
    violation_mm = float(np.max(ts["constraint_violation_m"]) * 1e3)
    if violation_mm > MAX_LOOP_GAP_M["opensim"] * 1e3:
        raise SimulationDiverged(
            loop_closure_text("opensim", violation_mm,
                              either("", "use a shorter <duration_s>", NEARER))
        )
    summary = {
        "integrator": INTEGRATOR,
        "integrator_accuracy": accuracy,
        "opensim_version": osim.GetVersion(),
        "constraint_violation_max_mm": violation_mm,
    }
    if scenario == "free":
        summary.update(jump_summary(params, ts, takeoff, plan.drive))
    return ts, summary, {"model": model}
