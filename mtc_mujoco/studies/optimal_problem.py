"""The optimal jump's problem and results (`studies.optimal`): the goals and limits, the
problem's choices (`OptimalProblem`), a converged jump (`OptimalJump`), a start guess (`Guess`)
and the bond graph's forward runs the guesses and the bound come from (`forward_run`)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal_choices import (  # the goals and limits, defined there
    GOALS,
    MAX_MESH,
    MIN_MESH,
)
from mtc_mujoco.studies.optimal_model import JumpModel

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
        if target is not None and not (self.goal == "effort" and target > 0.0):
            raise ArgumentError(
                f"<target_jump_height_m> is the effort goal's flight and must be > 0, got "
                f"{target!r} with goal {self.goal}; give a positive height with goal effort"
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
