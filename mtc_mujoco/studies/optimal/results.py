"""The optimal jump's typed results: a start guess (`Guess`), IPOPT's statistics of one solve
(`SolverStats`), a converged jump (`OptimalJump`), each start's outcome (`StartOutcome`), the
mesh check (`MeshCheck`), a replay (`Replay`), the certificate (`Certificate`) and the whole
result `optimize` writes (`OptimalResult`). Every key `to_json` writes is in the schema
(`core.schema`, group "optimal")."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def _json(value: Any) -> Any:
    """A dataclass, mapping or sequence as JSON values (floats that are not finite: null)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _json(getattr(value, f.name)) for f in dataclasses.fields(value)
                if f.metadata.get("json", True)}
    if isinstance(value, Mapping):
        return {str(key): _json(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_json(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def to_json(value: Any) -> Any:
    """The JSON form of a result (the keys are its fields' names)."""
    return _json(value)


def body_top_m(height_m: np.ndarray, flight_m: float) -> float:
    """The body's highest point above its start [m], the rise every result reports: the
    flight's top (the take-off height, the last sample, plus the flight v^2 / 2g), or a contact
    sample where the body was higher (a pumping path can rise above its take-off height)."""
    rise = np.asarray(height_m, dtype=float) - float(height_m[0])
    return max(float(np.max(rise)), float(rise[-1]) + flight_m)


def series_field() -> Any:
    """A result's time series: compared by nothing, written to the CSV rather than JSON."""
    return field(default_factory=dict, compare=False, repr=False, metadata={"json": False})


@dataclass(frozen=True, kw_only=True)
class Guess:
    """A start for IPOPT: its label, the durations [s] and interval counts of its phases (two
    for a counter-movement: down, then up), the nodes' values (theta, omega, fibre, a, v_f, u
    in SI units, one per node), the forward run's goal value and take-off reason."""

    label: str
    phase_durations_s: tuple[float, ...]
    phase_meshes: tuple[int, ...]
    nodes: Mapping[str, np.ndarray] = field(compare=False, repr=False)
    search_value: float | None = None
    takeoff_reason: str | None = None


@dataclass(frozen=True, kw_only=True)
class SolverStats:
    """One IPOPT solve: the transcription, its mesh, the start, how it ends (take-off at the
    plantar-flexion limit or where the toe's reaction reaches zero), IPOPT's status,
    iterations, wall time [s] and last primal infeasibility."""

    nlp_solver: str = "ipopt"
    transcription: str = "trapezoidal"
    mesh_intervals: int
    start: str
    takeoff_condition: str
    status: str
    iterations: int
    wall_time_s: float
    constraint_violation: float


@dataclass(frozen=True, kw_only=True)
class OptimalJump:
    """A converged optimal jump (SI units in the names): the goal's value, the take-off, the
    flight v^2 / (2 g) (``jump_height_m``) and the rise (``body_rise_peak_m``), the path's
    extremes, the energies, and the nodes' time series (not written to JSON: the CSV)."""

    goal: str
    problem: str
    goal_value: float
    takeoff_time_s: float
    takeoff_reason: str
    takeoff_foot_angle_rad: float
    takeoff_velocity_m_per_s: float
    jump_height_m: float
    body_rise_peak_m: float
    takeoff_body_height_m: float
    lowest_body_height_m: float
    lowest_foot_angle_rad: float
    least_toe_reaction_N: float
    peak_tendon_force_N: float
    tendon_energy_stored_J: float
    tendon_energy_returned_J: float
    fibre_work_J: float
    effort_u2_s: float
    hill_curves: str
    tendon_law: str
    activation_switch_width: float
    solver_stats: SolverStats
    timeseries: Mapping[str, np.ndarray] = series_field()


@dataclass(frozen=True, kw_only=True)
class StartOutcome:
    """One start's outcome: its label, its forward run's goal value, whether IPOPT converged
    (from either take-off condition), the goal reached, iterations and wall time [s]."""

    start: str
    search_value: float | None
    converged: bool
    goal_value: float | None = None
    iterations: int | None = None
    wall_time_s: float = 0.0


@dataclass(frozen=True, kw_only=True)
class MeshCheck:
    """The goal on half the mesh, started from the optimum: both values and the relative
    change |coarse - fine| / |fine|."""

    mesh_intervals: int
    coarse_mesh_intervals: int
    goal_value: float
    coarse_goal_value: float
    relative_change: float
    coarse_takeoff_time_s: float


@dataclass(frozen=True, kw_only=True)
class Replay:
    """The optimal activation run forward by an engine: its take-off, flight, rise and speed,
    each relative to the prediction ((replay - predicted) / predicted), its goal value, and
    whether its path keeps the problem's rule; or why the engine could not run it
    (``failure``, the other values None)."""

    replay_engine: str
    takeoff_reason: str | None
    takeoff_time_s: float | None
    jump_height_m: float | None
    body_rise_peak_m: float | None
    takeoff_velocity_m_per_s: float | None
    takeoff_time_s_relative: float | None
    jump_height_m_relative: float | None
    body_rise_peak_m_relative: float | None
    takeoff_velocity_m_per_s_relative: float | None
    goal_value: float | None
    path_rule_holds: bool
    failure: str | None = None


@dataclass(frozen=True, kw_only=True)
class Certificate:
    """What shows the optimum found, not only converged: the search (its engine, runs, how
    many keep the problem's rule, the best one's value and schedule, the best of the single
    counter-movement family and of the constant excitations), the starts tried and how many
    reached the best within `options.SAME_OPTIMUM`, the mesh check, the replays, and the
    optimum's replay on the search's engine against the search's best (relative)."""

    search_engine: str
    search_runs: int
    search_feasible_runs: int
    best_search_value: float
    best_search_start: str
    best_counter_movement_family_value: float | None
    best_constant_excitation_value: float | None
    starts_tried: int
    starts_converged: int
    starts_at_best: int
    start_outcomes: tuple[StartOutcome, ...]
    mesh_check: MeshCheck | None
    replays: tuple[Replay, ...]
    replay_against_search_relative: float | None
    search_wall_time_s: float
    solve_wall_time_s: float


@dataclass(frozen=True, kw_only=True)
class OptimalResult:
    """What `optimize` writes to optimal.json: the problem stated (``statement``), the jump,
    the certificate, the options and the parameters the jump ran with (every field)."""

    statement: Mapping[str, Any]
    jump: OptimalJump
    certificate: Certificate | None
    options: Mapping[str, Any]
    parameters: Mapping[str, Any]
    moco: Any = None
