"""The optimal jump's problem and results (`studies.optimal.solve`): the goals and limits, the
problem's choices (`OptimalProblem`), a converged jump (`OptimalJump`), a start guess (`Guess`)
and the bond graph's forward runs the guesses and the bound come from (`forward_run`)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal.choices import (  # the goals and limits, defined there
    GOALS,
    MAX_MESH,
    MIN_MESH,
)
from mtc_mujoco.studies.optimal.model import JumpModel

# The latest take-off [s] by default: ten times the maximal-effort run's contact
MAX_TAKEOFF_TIME_S = 2.0
IPOPT_TOLERANCE = 1e-8
IPOPT_MAX_ITERATIONS = 1000
# IPOPT's return statuses that mean a solution (its own words)
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# MuJoCo's tausmooth (dynprm[2]) for the collocation's activation dynamics: the switch between
# the activation and deactivation time constants spread over |u - a| < 0.005. With the step
# (width 0) IPOPT stalls wherever the activation settles on a constant excitation (u = a, the
# kink), as it does at a_min in a counter-movement; the replays through the forward engines,
# which switch by the step, measure what the smoothing changes.
ACTIVATION_SWITCH_WIDTH = 0.01
# Onsets [s] of the counter-movement starts: u = a_min until then, 1 after (0: maximal effort)
COUNTER_MOVEMENT_ONSETS_S = (0.0, 0.06, 0.12, 0.2)
# How long the guesses' forward runs last [s]: past the latest onset's take-off (0.39 s)
GUESS_RUN_S = 0.45


@dataclass(frozen=True)
class OptimalProblem:
    """One optimal-control problem's choices, resolved once: goal (`GOALS`), mesh intervals,
    the effort goal's flight [m] (None: half the maximal-effort run's), IPOPT's iteration
    limit, whether the plate may turn below its start (a counter-movement), then the onsets
    [s] of the start guesses (`forward_run`), and the latest take-off [s]."""

    goal: str = "jump_height"
    mesh: int = 100
    target_jump_height_m: float | None = None
    max_iterations: int = IPOPT_MAX_ITERATIONS
    allow_counter_movement: bool = False
    counter_movement_onsets_s: tuple[float, ...] = COUNTER_MOVEMENT_ONSETS_S
    max_takeoff_time_s: float = MAX_TAKEOFF_TIME_S

    def check(self, params: Parameters) -> None:
        """Refuse the problem before any work (ArgumentError naming the option and the fix)."""
        if self.goal not in GOALS:
            raise ArgumentError(f"<goal> must be one of {', '.join(GOALS)}, got {self.goal!r}")
        if int(self.mesh) != self.mesh or not MIN_MESH <= self.mesh <= MAX_MESH:
            raise ArgumentError(
                f"<mesh> must be an integer from {MIN_MESH} to {MAX_MESH}, got {self.mesh!r}")
        if int(self.max_iterations) != self.max_iterations or self.max_iterations < 1:
            raise ArgumentError(
                f"<max_iterations> must be a positive integer, got {self.max_iterations!r}")
        if params.muscle_model != "hill":
            raise ArgumentError("the optimal jump needs the Hill muscle: set muscle_model hill")
        target = self.target_jump_height_m
        if target is not None and self.goal != "effort":
            raise ArgumentError(
                f"<target_jump_height_m> is the effort goal's flight, and the goal is "
                f"{self.goal}; give <goal> effort with it, or drop it"
            )
        if target is not None and not target > 0.0:
            raise ArgumentError(
                f"<target_jump_height_m> must be a flight > 0 m, got {target!r}"
            )
        if target is not None and target > flight_bound_m(params):
            raise ArgumentError(
                f"<target_jump_height_m> {target:g} m is out of reach: the muscle and tendon "
                f"can give the body at most {flight_bound_m(params):.3g} m of flight (all of "
                "the muscle's strongest force over its whole fibre, and the tendon's start "
                "energy); give a lower height"
            )
        if not 0.05 <= self.max_takeoff_time_s <= 10.0:
            raise ArgumentError(
                f"<max_takeoff_time_s> must be from 0.05 to 10 s, got {self.max_takeoff_time_s!r}")
        onsets = self.counter_movement_onsets_s
        if not onsets or any(not 0.0 <= onset < GUESS_RUN_S for onset in onsets):
            raise ArgumentError(
                f"<counter_movement_onsets_s> must be onsets in [0, {GUESS_RUN_S:g}) s, got "
                f"{onsets!r}")
        JumpModel(params)  # refuses a tendon law it cannot express

    def onsets_s(self) -> tuple[float, ...]:
        """The start guesses' excitation onsets [s] (`COUNTER_MOVEMENT_ONSETS_S`)."""
        return self.counter_movement_onsets_s if self.allow_counter_movement else (0.0,)


# What the optimal jump's model leaves out of the free bond graph's: it has no junction bead
# (the junction is massless) nor a muscle compliance, and it chooses the excitation itself.
NOT_MODELLED = {
    "junction_mass_kg": "its junction is massless",
    "muscle_compliance_m_per_N": "its muscle has no series compliance",
    "hill_activation": "it chooses the excitation u(t) itself",
}


def fields_read(params: Parameters) -> frozenset[str]:
    """The Parameters fields the optimal jump reads: those of the free scenario's bond graph of
    the Hill muscle driven by an excitation table (the optimizer's u(t), so of Eq. 1 only the
    start force), less `NOT_MODELLED`."""
    from mtc_mujoco.core.reads import fields_read as run_fields_read
    from mtc_mujoco.engines.registry import REGISTRY

    excited = replace(params, hill_activation="excitation")
    read = run_fields_read(REGISTRY["bondgraph"].capabilities.reads, "free", excited,
                           _control())
    return read - set(NOT_MODELLED)


def _control() -> Any:
    """An excitation table: what the optimizer's u(t) is to the reads' rules."""
    from mtc_mujoco.core.drive import TableDrive

    return TableDrive(np.linspace(0.0, 1.0, 4), np.ones(4), "excitation_1", "u(t)", None)


def check_fields_read(params: Parameters, names: set[str]) -> None:
    """Refuse, in one line, a field in ``names`` (those the caller set) that the optimal jump
    does not read."""
    from mtc_mujoco.core.reads import EQ1_CONSTANTS, EXCITATION, why_unread

    chosen = "the optimal jump chooses the excitation u(t) itself"
    for name in sorted(set(names) - fields_read(params)):
        why = NOT_MODELLED.get(name) or (
            f"an Eq. 1 constant; {chosen}, Eq. 1 gives only the start force force_offset_N"
            if name in EQ1_CONSTANTS else f"the step excitation's; {chosen}"
            if name in EXCITATION else why_unread(
                name, "free", "optimal jump", replace(params, hill_activation="excitation"),
                _control()))
        raise ArgumentError(f"{name} is set but not read by the optimal jump ({why}); drop it")


def flight_bound_m(params: Parameters) -> float:
    """A flight [m] no excitation can exceed: the work the muscle can do, at most its largest
    force (F_max times the force-velocity curve's largest factor, 1 or more) over the whole
    start length of its fibre, plus the tendon's start energy, at most F(0) times its start
    stretch (the force grows with the stretch), all turned into height, W / (m g)."""
    from mtc_mujoco.core.tendon_law import tendon_law

    fibre_m = params.hill_start_fibre_length_per_optimal * params.hill_optimal_fibre_length_m
    muscle_J = params.hill_max_isometric_force_N * max(1.0, params.hill_fvmax) * fibre_m
    start_N = params.force_offset_N
    tendon_J = start_N * float(tendon_law(params).elongation(start_N))
    return (muscle_J + tendon_J) / params.body_weight_N


@dataclass
class OptimalJump:
    """A converged optimal jump: the summary (`optimal.json`), the nodes' time series and the
    solver's statistics (SI units in the names)."""

    summary: dict[str, Any]
    timeseries: dict[str, np.ndarray]
    solver: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Guess:
    """A start for IPOPT: the take-off time [s] and the mesh's node values (keys theta, omega,
    fibre, a, v_f, u in SI units)."""

    takeoff_time_s: float
    nodes: dict[str, np.ndarray]
    label: str


@functools.lru_cache(maxsize=32)
def forward_run(params: Parameters, onset_s: float = 0.0
                ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The bond graph's forward run of ``params`` with the excitation at a_min until
    ``onset_s`` [s] and 1 after (0: hill_activation "maximal"): (time series, summary). The
    start guesses, and the bound the optimum must beat."""
    from mtc_mujoco.engines.simulate import simulate

    if onset_s == 0.0:
        run = simulate("free", "bondgraph", params=replace(params, hill_activation="maximal"))
    else:
        held = replace(params, hill_activation="excitation", hill_excitation=1.0,
                       hill_excitation_initial=params.hill_minimum_activation,
                       hill_excitation_onset_s=onset_s)
        run = simulate("free", "bondgraph", params=held, duration_s=GUESS_RUN_S)
    return run.timeseries, run.summary


def maximal_effort_run(params: Parameters) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """`forward_run` at onset 0: u = 1 from t = 0."""
    return forward_run(params, 0.0)
