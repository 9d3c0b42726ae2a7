"""The optimal jump's choices in one options object, `OptimalOptions`, the only place their
defaults are written, and the study's design constants. The command line builds `optimize`'s
options from its fields (`cli.optimal_commands`); this module imports nothing heavy.

Problems (`PROBLEMS`), each from quiet standing (at rest, the toe's reaction the body's weight):
  squat             the body never moves down;
  counter-movement  the body's vertical speed changes sign once: down, then up;
  any-path          no rule on the path (pre-hops allowed); the toe loaded throughout.
Every problem keeps the toe loaded in contact, the plate above -pi/4 and the contact within
``max_contact_s``; take-off is where the toe's reaction reaches zero or the plate its
plantar-flexion limit.

Goals (`GOALS`): ``rise``, the body's highest point (its rise in contact plus the flight);
``flight``, v^2 / (2 g) at take-off (what force-plate tools call jump height, the summary's
``jump_height_m``); ``takeoff_speed``, the body's speed when the plate reaches its limit, the
toe's reaction not held (the problem OpenSim Moco states too); ``effort``, the least integral
of u^2 for a flight of ``target_jump_height_m``; ``track``, the excitation whose toe reaction
follows a recorded trace (``--track``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal, get_args

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.options import Options, option

Goal = Literal["rise", "flight", "takeoff_speed", "effort", "track"]
GOALS: tuple[str, ...] = get_args(Goal)
Problem = Literal["squat", "counter-movement", "any-path"]
PROBLEMS: tuple[str, ...] = get_args(Problem)
Solver = Literal["own", "moco"]
SOLVERS: tuple[str, ...] = get_args(Solver)
# The search's engines: the collocation's equations run forward as one batch (numpy), or
# MuJoCo's batch (MuJoCo's curves only)
SearchEngine = Literal["model", "mujoco"]
SEARCH_ENGINES: tuple[str, ...] = get_args(SearchEngine)
CURVES = ("mujoco", "degroote2016")  # `core.muscle_law.HILL_CURVES`, without its import

# The coarsest mesh accepted: below it the trapezoidal defects misstate the 10 ms activation
# rise and the take-off speed by more than a per cent (the mesh check halves meshes).
MIN_MESH = 20
# The finest: ten times the default, so that a mistyped mesh is refused rather than built
MAX_MESH = 2000
IPOPT_TOLERANCE = 1e-8
# IPOPT's return statuses that mean a solution (its own words)
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# MuJoCo's tausmooth (dynprm[2]) for the collocation's activation dynamics: the switch between
# the activation and deactivation time constants spread over |u - a| < 0.005. With the step
# (width 0) IPOPT stalls wherever the activation settles on a constant excitation (u = a, the
# kink); the replays through the forward engines, which switch by the step, measure what the
# smoothing changes.
ACTIVATION_SWITCH_WIDTH = 0.01
# How far an optimum's replay on the search's engine may fall below the search's best forward
# run (relative): the optimum must reach what a forward run reached
SEARCH_MARGIN = 1e-3
# Two starts reached the same optimum when their goals agree to this (relative)
SAME_OPTIMUM = 1e-3
# The path rules' tolerances: the search's filter counts a speed this small as no motion
# [m/s], by the search's engine. The collocation's equations, run forward, start in exact
# equilibrium and hold a body at rest to rounding (u = 1 from quiet standing never moves down:
# its least speed is 0.0), so any lower speed is a movement down; a squat's dip of 1.2e-4 m/s
# (u = a_min for 5 ms, then 1) already gains 0.5 % of flight. MuJoCo's maximal push dips to
# 1.4e-4 m/s in its first millisecond, its bead and soft loop closure settling, so its bound is
# above that (a dip within it gains its runs < 0.02 % of rise). A counter-movement goes at
# least `COUNTER_MOVEMENT_DIP_M` down [m].
SPEED_TOLERANCE_M_PER_S: dict[str, float] = {"model": 1e-9, "mujoco": 2e-4}  # SEARCH_ENGINES
COUNTER_MOVEMENT_DIP_M = 1e-3
# The replays' check of the rule allows their own speed error [m/s]: the optimum's activation
# joined linearly between nodes moves a body the collocation holds still by up to 2.4e-4 m/s
# (a counter-movement's pause before its descent)
REPLAY_SPEED_TOLERANCE_M_PER_S = 1e-3
# Contact held: the toe's reaction at least this share of the weight and the plate at least
# `LIMIT_MARGIN_RAD` short of its plantar-flexion limit, but over the last
# `TAKEOFF_APPROACH_S` before take-off, where one of them reaches its end. A path that only
# grazes either end (an any-path optimum pumping the body on the tendon touched the limit and
# fell back) takes off there in a forward engine.
TOE_LOADED_FRACTION = 0.02
LIMIT_MARGIN_RAD = 0.01
TAKEOFF_APPROACH_S = 5e-3
# The report's study: Moco's cross-check on 20 Hermite-Simpson intervals against the package's
# optimum on its own 200 (from quiet standing Moco converges on 20 in 74 iterations, 17 s; on
# 25 and on 50 IPOPT stops at its 1000 iterations, after 5 and 23 min: measured; the package's
# trapezoidal collocation on 20 takes off 1.1 % faster than on 200, its mesh's error), the
# tendon sweep on the optimisations' own 200 intervals (each optimum is held against its
# search: on 50, the counter-movement optima's replays fell 0.14-0.21 % below their search's
# best run, past the 0.1 % margin: measured)
MOCO_MESH = 20
SWEEP_MESH = 200
# The sweep's budget: each start solved with the take-off condition of its own forward run only
# (the main problems solve their best start with both). With both, the 21 optima were the same
# to 0.01 mm and took four times as long (497 s of a core against 115 s): the second condition
# from a stiff tendon's squat start (u = 1, its run taking off at the limit) ran IPOPT to its
# 120 s wall limit without converging (measured; a slow test holds the two budgets together)
SWEEP_BOTH_CONDITIONS = False
# The sweep's quadratic tendons: the calibrated k2 times these factors (stiffness at a given
# force grows as sqrt(k2): up to 5.7 times the calibrated law's), then OpenSim's Thelen tendon
K2_FACTORS = (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
# The sweep's curves: De Groote's, whose force-length curve reaches 0.2 l_opt. Under MuJoCo's
# the fibres of the tendons from 8 times k2 reach the end of its active range (0.5 l_opt)
# before the plate its limit, where the massless junction's Hill law leaves v_f undetermined:
# none of their forward runs is valid (u = 1 leaves it at 0.51 l_opt after 0.13-0.15 s)
SWEEP_CURVES = "degroote2016"
# The tracking goal's effort weight: the integral of u^2 dt [s] weighed against the mean
# squared toe-reaction residual in body weights; small, so that it only picks among
# excitations the trace cannot tell apart (a residual of 0.1 % of the weight costs as much as
# u^2 = 1 held for 0.1 s): the last 20 ms before take-off, which the toe's reaction no longer
# shows through the activation's lag (at 1e-3 the effort pulled the excitation of the last
# 60 ms down, at 1e-5 that of the last 20 ms)
TRACK_EFFORT_WEIGHT = 1e-5


@dataclass(frozen=True, kw_only=True)
class OptimalOptions(Options):
    """The optimal jump's choices (module docstring); each field's text is its --help."""

    what = "optimal jump's options"

    problem: str = option(
        "counter-movement", "the path from quiet standing: squat (the body never moves "
        "down), counter-movement (down, then up, once), any-path (pre-hops allowed); the toe "
        "loaded throughout", choices=PROBLEMS)
    goal: str = option(
        "rise", "rise: the body's highest point (rise in contact plus flight); flight: "
        "v^2/(2 g) at take-off, what force-plate tools call jump height; takeoff_speed: the "
        "body's speed at the plantar-flexion limit, the toe's load not held (the problem Moco "
        "states too); effort: the least integral of u^2 for --target-jump-height",
        choices=tuple(g for g in GOALS if g != "track"))
    hill_curves: str = option("mujoco", "the Hill muscle's curves", flag="--curves",
                              choices=CURVES)
    # 200: the counter-movement optimum's replay falls 0.14 % below its prediction on 100
    # intervals, 0.05 % on 200 (the optimum must reach its search's best within 0.1 %)
    mesh_intervals: int = option(200, f"mesh intervals, {MIN_MESH} to {MAX_MESH} (the mesh "
                                 "check solves half as many too)", flag="--mesh")
    moco_mesh_intervals: int = option(
        MOCO_MESH, f"solver moco: Moco's Hermite-Simpson intervals, {MIN_MESH} to {MAX_MESH} "
        "(from quiet standing it converges on 20; on 25 and 50 its IPOPT runs out of "
        "iterations); the package's own solve beside it is on --mesh", flag="--moco-mesh")
    max_contact_s: float = option(0.6, "the longest contact [s], from quiet standing to "
                                  "take-off", flag="--max-contact-s", metavar="S")
    target_jump_height_m: float | None = option(
        None, "goal effort: the flight v^2/(2 g) to reach [m] (default half the "
        "maximal-effort run's)", flag="--target-jump-height", metavar="M")
    max_iterations: int = option(500, "IPOPT's iteration limit per solve")
    search_runs: int = option(2048, "the global search's forward runs (piecewise-constant "
                              "excitations of up to three switches)")
    starts: int = option(4, "the best distinct forward runs of the search that start IPOPT")
    search_engine: str = option(
        "model", "the search's forward engine: model (the collocation's equations run forward "
        "as one batch, both curve sets) or mujoco (MuJoCo's batch, MuJoCo's curves)",
        choices=SEARCH_ENGINES)
    solver: str = option("own", "own: trapezoidal collocation, CasADi + IPOPT; moco: OpenSim "
                         "Moco on the exported model (goal takeoff_speed, curves "
                         "degroote2016)", choices=SOLVERS)
    replay: bool = option(True, "the replays of the optimal activation in the search's engine, "
                          "the bond graph and MuJoCo")
    clip: bool | None = option(None, "optimal.mp4, MuJoCo's replay as a clip (default: written "
                               "for MuJoCo's curves and the own solver)")
    track: Path | None = option(None, "a force-plate recording (time and vertical force) to "
                                "track: the excitation whose toe reaction follows it",
                                metavar="DATA")

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Refuse a bad choice before any work (ArgumentError naming the option and the fix)."""
        if self.goal == "jump_height":
            raise ArgumentError(
                "<goal> jump_height names two goals: rise (the body's highest point, contact "
                "and flight) or flight (v^2/(2 g) at take-off, the summary's jump_height_m); "
                "choose one")
        if (self.goal == "track") != (self.track is not None):
            raise ArgumentError("goal track follows a recording: give <track> DATA, which sets "
                                "it, and no other goal")
        goals = GOALS if self.track is not None else tuple(g for g in GOALS if g != "track")
        for name, choices in (("problem", PROBLEMS), ("goal", goals), ("hill_curves", CURVES),
                              ("solver", SOLVERS), ("search_engine", SEARCH_ENGINES)):
            value = getattr(self, name)
            if value not in choices:
                raise ArgumentError(f"<{name}> must be one of {', '.join(choices)}, got "
                                    f"{value!r}")
        _integer("mesh_intervals", self.mesh_intervals, MIN_MESH, MAX_MESH)
        _integer("moco_mesh_intervals", self.moco_mesh_intervals, MIN_MESH, MAX_MESH)
        _integer("max_iterations", self.max_iterations, 1, 10**6)
        _integer("search_runs", self.search_runs, 1, 10**6)
        _integer("starts", self.starts, 1, 64)
        if not 0.05 <= self.max_contact_s <= 10.0:
            raise ArgumentError(
                f"<max_contact_s> must be from 0.05 to 10 s, got {self.max_contact_s!r}")
        target = self.target_jump_height_m
        if target is not None and self.goal != "effort":
            raise ArgumentError(
                f"<target_jump_height_m> is the effort goal's flight, and the goal is "
                f"{self.goal}; give <goal> effort with it, or drop it")
        if target is not None and not target > 0.0:
            raise ArgumentError(f"<target_jump_height_m> must be a flight > 0 m, got {target!r}")
        if self.search_engine == "mujoco" and self.hill_curves != "mujoco":
            raise ArgumentError("<search_engine> mujoco runs MuJoCo's curves only; use "
                                "<hill_curves> mujoco or <search_engine> model")


def _integer(name: str, value: object, low: int, high: int) -> None:
    """Refuse a value that is not an integer in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int | float) or int(value) != value \
            or not low <= value <= high:
        raise ArgumentError(f"<{name}> must be an integer from {low} to {high}, got {value!r}")
