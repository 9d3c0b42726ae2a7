"""The optimal jump's problem: the start from quiet standing, the path rule of each problem
(`studies.optimal.options.PROBLEMS`), and the `Parameters` fields a problem reads.

Quiet standing: the plate flat and at rest, the toe's reaction the body's weight W, so the
muscle-tendon unit holds the moment W l1 with its lever l2 - l1 about the ankle: the start
force F(0) = W l1 / (l2 - l1) (1200 N for the default 400 N body), held by the activation a0
that gives it at the start fibre length (`HillMuscle.holding_activation`). The paper's runs
keep their own start (F(0) = Eq. 1's C = 1300 N, which puts 433 N on the toe under a 400 N body:
the body rises from the first instant).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from mtc_mujoco.core import reads
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters
from mtc_mujoco.studies.optimal.options import (
    COUNTER_MOVEMENT_DIP_M,
    LIMIT_MARGIN_RAD,
    TAKEOFF_APPROACH_S,
    TOE_LOADED_FRACTION,
    OptimalOptions,
)

# What each problem asks of the path, in words (optimal.json, the report)
RULES = {
    "squat": "the body never moves down (its vertical speed >= 0 throughout)",
    "counter-movement": "the body's vertical speed changes sign once: down, then up (at least "
                        f"{COUNTER_MOVEMENT_DIP_M * 1e3:g} mm down)",
    "any-path": "no rule on the body's path (pre-hops allowed)",
}
# Held by every problem, in words
COMMON_RULE = (f"the toe loaded throughout contact and the plate short of its limit (at least "
               f"{TOE_LOADED_FRACTION:.0%} of the weight, {LIMIT_MARGIN_RAD:g} rad, until "
               f"{TAKEOFF_APPROACH_S * 1e3:g} ms before take-off), the plate above -pi/4, the "
               "contact within max_contact_s")
# The fields the problems set themselves, and why a --set of them is refused
SET_BY_PROBLEM = {
    "force_offset_N": "the start force is quiet standing's, W l1 / (l2 - l1)",
    "force_amplitude_N": "an Eq. 1 constant; the optimiser gives the excitation",
    "force_frequency_rad_per_s": "an Eq. 1 constant; the optimiser gives the excitation",
    "initial_foot_angle_rad": "every problem starts from quiet standing, the plate flat",
    "initial_body_velocity_m_per_s": "every problem starts from quiet standing, at rest",
    "muscle_model": "the optimal jump is the Hill muscle's",
    "hill_activation": "the optimiser gives the excitation",
    "hill_excitation": "the optimiser gives the excitation",
    "hill_excitation_initial": "the optimiser gives the excitation",
    "hill_excitation_onset_s": "the optimiser gives the excitation",
    "hill_curves": "the curves are set by <hill_curves>",
    "muscle_compliance_m_per_N": "the Hill muscle has no series spring (its passive element "
                                 "is its FP curve)",
    "junction_mass_kg": "the collocation's muscle-tendon junction is massless",
}


def standing_force_N(params: Parameters) -> float:
    """F(0) = W l1 / (l2 - l1) [N]: the tendon force that balances the body at rest."""
    return params.body_weight_N * params.toe_to_ankle_m / params.heel_arm_about_ankle_m


def standing_params(params: Parameters) -> Parameters:
    """``params`` with the Hill muscle at quiet standing: the plate flat and at rest, the start
    force `standing_force_N` (Eq. 1's C, the start force of every excitation, with no
    amplitude: held, it stands still)."""
    return params.replace(muscle_model="hill", force_offset_N=standing_force_N(params),
                          force_amplitude_N=0.0, initial_foot_angle_rad=0.0,
                          initial_body_velocity_m_per_s=0.0)


def fields_read(params: Parameters) -> frozenset[str]:
    """The `Parameters` fields the optimal jump of ``params`` reads (the collocation, its
    search and its replays): the free bond graph's under an excitation, less what the problem
    sets itself (`SET_BY_PROBLEM`)."""
    from mtc_mujoco.core.drive import TableDrive
    from mtc_mujoco.engines.registry import REGISTRY

    excitation = TableDrive(np.arange(4.0), np.ones(4), kind="excitation_1")
    run = params.replace(muscle_model="hill", hill_activation="excitation")
    read = reads.fields_read(REGISTRY["bondgraph"].capabilities.reads, "free", run, excitation)
    return read - set(SET_BY_PROBLEM)


def check_fixed(names: Iterable[str], params: Parameters) -> None:
    """Refuse, in one line, a field set (``--set``) that the optimal jump does not read."""
    read = fields_read(params)
    for name in sorted(set(names) - read):
        why = SET_BY_PROBLEM.get(name) or reads.why_unread(
            name, "free", "optimal jump", params.replace(hill_activation="excitation"))
        raise ArgumentError(f"{name} is set but not read by the optimal jump ({why}); drop it")


def contact_held(reaction_N: np.ndarray, foot_angle_rad: np.ndarray, time_s: np.ndarray,
                 takeoff_time_s: np.ndarray, params: Parameters) -> np.ndarray:
    """Whether each path (rows of (B, n) samples at ``time_s``, NaN past its end) keeps the
    toe's reaction at `TOE_LOADED_FRACTION` of the weight and the plate `LIMIT_MARGIN_RAD`
    short of its limit until `TAKEOFF_APPROACH_S` before its take-off."""
    early = np.asarray(time_s)[None, :] <= np.atleast_1d(takeoff_time_s)[:, None] \
        - TAKEOFF_APPROACH_S
    R = np.nanmin(np.where(early, np.atleast_2d(reaction_N), np.inf), axis=1)
    theta = np.nanmax(np.where(early, np.atleast_2d(foot_angle_rad), -np.inf), axis=1)
    return ((R >= TOE_LOADED_FRACTION * params.body_weight_N)
            & (theta <= params.plantarflexion_limit_rad - LIMIT_MARGIN_RAD))


def path_holds(problem: str, height_m: np.ndarray, velocity_m_per_s: np.ndarray,
               foot_angle_rad: np.ndarray, tolerance_m_per_s: float) -> np.ndarray:
    """Whether each path (rows of (B, n) samples in contact, NaN past its end) keeps the
    problem's rule (`RULES`) and the plate above -pi/4, to ``tolerance_m_per_s``."""
    v, h = np.atleast_2d(velocity_m_per_s), np.atleast_2d(height_m)
    # fmin ignores NaN; a path of no sample (a run that never started) keeps no rule
    ok = np.fmin.reduce(np.atleast_2d(foot_angle_rad), axis=1) >= -MAX_INITIAL_DORSIFLEXION_RAD
    if problem == "squat":
        return ok & (np.fmin.reduce(v, axis=1) >= -tolerance_m_per_s)
    if problem == "counter-movement":
        # the lowest sample's own speed has either sign (the turn lies within its step)
        lowest = np.nanargmin(np.where(np.isnan(h), np.inf, h), axis=1)
        columns = np.arange(h.shape[1])[None, :]
        before = np.where(columns < lowest[:, None], v, np.nan)
        after = np.where(columns > lowest[:, None], v, np.nan)
        dip = h[np.arange(len(h)), lowest] - h[:, 0]
        return (ok & (np.nanmax(before, axis=1, initial=-np.inf) <= tolerance_m_per_s)
                & (np.nanmin(after, axis=1, initial=np.inf) >= -tolerance_m_per_s)
                & (dip <= -COUNTER_MOVEMENT_DIP_M))
    return ok


def describe(options: OptimalOptions) -> dict[str, str | float]:
    """The problem as optimal.json states it: its name, rule, the common rule, the start, the
    contact bound [s]."""
    return {"problem": options.problem, "rule": RULES[options.problem],
            "common_rule": COMMON_RULE,
            "initial_state": "quiet standing: at rest, the toe's reaction the body's weight, the "
                     "muscle holding W l1 / (l2 - l1)",
            "max_contact_s": options.max_contact_s}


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


def check_target(params: Parameters, options: OptimalOptions) -> None:
    """Refuse an effort goal's flight that no excitation reaches (`flight_bound_m`)."""
    target, bound = options.target_jump_height_m, flight_bound_m(params)
    if target is not None and target > bound:
        raise ArgumentError(
            f"<target_jump_height_m> {target:g} m is out of reach: the muscle and tendon can "
            f"give the body at most {bound:.3g} m of flight (all of the muscle's strongest "
            "force over its whole fibre, and the tendon's start energy); give a lower height")
