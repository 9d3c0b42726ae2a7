"""The engines by name, and the one place a run's choices are resolved into a `RunPlan`.

`make_plan` is called once at each entry (the API, the command line, a sweep): it checks every
choice (scenario, engine, pivot, backend, the muscle and tendon in the parameters, the muscle's
drive) against the engine's declared `Capabilities`, resolves the window and the step
(`plan_variant`: the step rule, one for every engine) and checks the limits and the model's
invariants that are known before a run. A sweep makes one plan and then one per variant with
`plan_variant`, which resolves a variant's own window and step under the same rule without
re-checking the choices.

Importing this module imports no engine's heavy dependency (mujoco, opensim): each engine loads
it when it runs.
"""

from __future__ import annotations

import math
import threading
import weakref
from typing import Any, cast

from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.drive_checks import check_drive
from mtc_mujoco.core.drive_files import read_drive
from mtc_mujoco.core.engine import Engine
from mtc_mujoco.core.errors import ArgumentError, MissingDependency, UnsupportedRun, either
from mtc_mujoco.core.invariants import (
    check_activation_window,
    check_muscle_force_window,
    check_plan,
)
from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters, check_scenario_fields
from mtc_mujoco.core.plan import Backend, EngineName, Pivot, RunPlan, Scenario
from mtc_mujoco.core.reads import check_fields_read
from mtc_mujoco.core.run_options import (
    BACKENDS,
    ENGINES,
    LARGER_STEP,
    MAX_DURATION_S,
    MAX_RUN_ESTIMATE_S,
    PIVOTS,
    SCENARIOS,
    SHORTER_WINDOW,
    check_choice,
    check_duration,
    check_steps,
    cost_key,
    estimate_run_s,
    module_available,
    require_opensim,
)
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.validation import positive_seconds
from mtc_mujoco.engines import closed_form, graphs, mujoco, opensim

REGISTRY: dict[str, Engine] = {
    engine.name: engine
    for engine in (closed_form.ENGINE, graphs.ENGINE, mujoco.ENGINE, opensim.ENGINE)
}


def get_engine(name: str) -> Engine:
    """The engine registered as ``name`` (ArgumentError listing the names otherwise)."""
    check_choice("engine", name, ENGINES)
    return REGISTRY[name]


def _checked_choices(scenario: str, engine: str, pivot: str, backend: str,
                     duration_s: float | None,
                     timestep_s: float | None) -> tuple[float | None, float | None]:
    """`make_plan`'s choices checked, and its window and step [s] (None: the default) as
    positive floats within the limits."""
    check_choice("scenario", scenario, SCENARIOS)
    check_choice("engine", engine, ENGINES)
    check_choice("pivot", pivot, PIVOTS)
    check_choice("backend", backend, BACKENDS)
    duration_s = positive_seconds("duration_s", duration_s)
    timestep_s = positive_seconds("timestep_s", timestep_s)
    if duration_s is not None:
        check_duration(duration_s, True, 0.0)
    if duration_s and timestep_s:
        check_steps(duration_s, timestep_s)
    return duration_s, timestep_s


def make_plan(spec: RunSpec | str | None = None, engine: str | None = None, /, *,
              check_reads: bool = True, **fields: Any) -> RunPlan:
    """The checked, resolved plan of one run.

    ``spec`` is a `RunSpec`, or the scenario's name with the engine and the spec's fields as
    keywords (`RunSpec.of`; `Parameters` fields among them are the overrides the call sets):
    scenario "paper" (plate held) or "free" (plate turns, may jump); engine "analytic",
    "bondgraph", "mujoco" or "opensim"; pivot "toe" or "ankle" (graph engines); duration_s,
    timestep_s [s] (default pi/omega, and the engine's step lowered to its stability bound);
    counter_movement; backend "cpu" or "warp"; drive None for Eq. 1 or a table of the muscle
    model's kind (`core.drive_files.read_drive`), with drive_column and drive_kind where the
    file's names do not say. check_reads: refuse a field the call sets that this engine's run
    does not read (False: the same parameters on another engine, as `compare` holds them).

    Returns the RunPlan. Raises ArgumentError (UnsupportedRun for a choice the engine lacks)
    naming what is wrong and what to do; MissingDependency when the engine's optional package
    is not installed.
    """
    s = RunSpec.of(spec, engine, **fields)
    scenario, engine, pivot, backend = s.scenario, s.engine, s.pivot, s.backend
    duration_s, timestep_s, params, overrides = s.duration_s, s.timestep_s, s.params, s.overrides
    duration_s, timestep_s = _checked_choices(scenario, engine, pivot, backend, duration_s,
                                              timestep_s)
    # The fields this call sets (keywords, or the command line's --set): a Parameters object
    # may carry values for other engines and scenarios (one set shared between runs, as the
    # studies and compare do), so what it holds is not held against this run.
    given = set(overrides)
    table = read_drive(s.drive, s.drive_column, s.drive_kind)
    params = preset_base(s.preset, params)
    params = run_parameters(scenario, params, dict(overrides), s.counter_movement)
    capabilities = REGISTRY[engine].capabilities
    params = engine_curves(capabilities.hill_curves, params, given)
    check_engine(engine, scenario, pivot, params, backend, table)
    if check_reads:
        check_fields_read(capabilities.reads, capabilities.label, scenario, params, given, table)
    check_plan(engine, scenario, params, table)
    plan = _resolved(scenario, engine, pivot, backend, table, duration_s, timestep_s, params,
                     s.preset)
    _remember(plan)
    return plan


def check_made(plan: object) -> None:
    """`make_plan`'s checks of a plan made anywhere (read back by `load`, built by hand): its
    choices, window and step, taken as given, must be a plan `make_plan` makes (the engine
    runs them, the step is within its stability bound, the limits hold). A plan `make_plan`
    itself returned in this process has passed them."""
    if not isinstance(plan, RunPlan):
        raise ArgumentError(f"<plan> must be a RunPlan, got {type(plan).__name__}")
    if _was_made(plan):
        return
    make_plan(plan.scenario, plan.engine, pivot=plan.pivot, duration_s=plan.duration_s,
              timestep_s=plan.timestep_s, params=plan.params, backend=plan.backend,
              check_reads=False, drive=plan.drive)


# The plans `make_plan` returned in this process, the latest MADE_KEPT, by identity: `simulate`
# runs the very plan it made, and `check_made` of it would repeat the checks it has just
# passed. A plan read back, copied or built by hand, equal or not, is checked in full.
MADE_KEPT = 256
_MADE: dict[int, weakref.ref[RunPlan]] = {}
_MADE_LOCK = threading.Lock()  # a sweep's threads make and run plans at once


def _remember(plan: RunPlan) -> None:
    """Keep ``plan`` among the checked ones (the oldest dropped past MADE_KEPT)."""
    with _MADE_LOCK:
        _MADE[id(plan)] = weakref.ref(plan)
        if len(_MADE) > MADE_KEPT:
            del _MADE[next(iter(_MADE))]


def _was_made(plan: RunPlan) -> bool:
    """Whether ``plan`` itself (not an equal one) came from `make_plan` in this process."""
    kept = _MADE.get(id(plan))
    return kept is not None and kept() is plan


def preset_base(preset: str | None, params: Parameters | None) -> Parameters | None:
    """The run's base parameters: the named ``preset``'s (`Parameters.preset`), else
    ``params``; both at once are refused."""
    if preset is None:
        return params
    if params is not None:
        raise ArgumentError("<preset> and <params> both give the run's parameters; give one")
    return Parameters.preset(preset)


def run_parameters(scenario: str, params: Parameters | None, overrides: dict[str, Any],
                   counter_movement: bool = False) -> Parameters:
    """The run's Parameters: ``params`` (or the defaults) with ``overrides`` and the
    counter-movement start, checked (a junction bead the scenario does not read is refused)."""
    if params is not None and not isinstance(params, Parameters):
        raise ArgumentError(f"<params> must be a Parameters, got {type(params).__name__}")
    if counter_movement:
        if scenario != "free":
            raise ArgumentError("<counter_movement> applies to the free scenario (<scenario> free)")
        explicit = sorted(set(COUNTER_MOVEMENT_START) & set(overrides))
        if explicit:
            raise ArgumentError(
                f"<counter_movement> sets {', '.join(COUNTER_MOVEMENT_START)}; drop it or "
                f"<{explicit[0]}>"
            )
        overrides = {**COUNTER_MOVEMENT_START, **overrides}
    params = params or _DEFAULT
    if overrides:
        params = params.replace(**overrides)
    check_scenario_fields(scenario, overrides, params.muscle_model)
    return params


def engine_curves(offered: tuple[str, ...], params: Parameters, given: set[str]) -> Parameters:
    """The Hill muscle's curves on this engine: those of ``params`` when the engine has them or
    the call set hill_curves (then a set it lacks is refused by `check_engine`), else the
    engine's own (its first; OpenSim's muscle is De Groote's, MuJoCo's its own quadratics)."""
    if params.muscle_model != "hill" or "hill_curves" in given or params.hill_curves in offered:
        return params
    return params.replace(hill_curves=offered[0])


def check_engine(engine: str, scenario: str, pivot: str, params: Parameters,
                 backend: str = "cpu", drive: Drive = EQUATION_ONE) -> None:
    """Refuse, in one line, what the engine's capabilities lack (UnsupportedRun), a pivot the
    scenario does not turn about, a drive that does not fit the muscle (`check_drive`), and a
    missing optional package (MissingDependency)."""
    capabilities = REGISTRY[engine].capabilities
    refusal = capabilities.refusal(scenario, pivot, params, backend)
    if refusal is None and scenario == "free" and pivot != "toe":
        refusal = "the free scenario turns the plate about the toe; use <pivot> toe"
    if refusal is not None:
        raise UnsupportedRun(refusal)
    kinds = capabilities.drive_kinds
    if drive.is_table and kinds is not None and getattr(drive, "kind", None) not in kinds:
        raise UnsupportedRun(
            f"the {capabilities.label} (<engine> {engine}) follows no {drive.kind} "
            f"table (it follows {', '.join(kinds)}); run it on <engine> bondgraph or mujoco"
        )
    check_drive(drive, params)
    if capabilities.requires == "opensim":
        require_opensim("<engine> opensim")
    if backend == "warp" and not all(map(module_available, ("warp", "mujoco_warp"))):
        raise MissingDependency(
            "<backend> warp needs MuJoCo Warp, which is not installed; "
            "pip install 'mtc_mujoco[warp]'"
        )


def plan_variant(base: RunPlan, params: Parameters) -> RunPlan:
    """``base`` with ``params``: the window (the given one, else the drive's: pi/omega of
    these parameters for Eq. 1, the table's end for a table) and the step (the given one, else
    the engine's default, lowered to its stability bound) of this variant, and the limits on
    both. Raises ArgumentError for a step above the bound, a window or sample count over the
    limits, a window outside the drive table, or a run estimated over MAX_RUN_ESTIMATE_S."""
    return _resolved(base.scenario, base.engine, base.pivot, base.backend, base.drive,
                     base.duration_s if base.duration_given else None,
                     base.timestep_s if base.timestep_given else None, params, base.preset)


def _resolved(scenario: str, engine_name: str, pivot: str, backend: str, drive: Drive,
              duration_s: float | None, timestep_s: float | None,
              params: Parameters, preset: str | None) -> RunPlan:
    """`plan_variant` of the choices: the window and step given (None: the defaults). The
    four choices are among their Literals (`_checked_choices` refused anything else)."""
    engine = REGISTRY[engine_name]
    duration_given, timestep_given = duration_s is not None, timestep_s is not None
    duration: float | None = None
    if duration_s is not None or not drive.is_table:
        duration = duration_s if duration_s is not None else params.half_period_s
        check_duration(duration, duration_given, params.force_frequency_rad_per_s)
    if duration is not None and not drive.is_table:
        check_activation_window(params, duration)
        check_muscle_force_window(params, duration)
    limit = engine.stability_limit_s(scenario, params, drive)
    if timestep_s is not None:
        step = timestep_s
        if step > limit:
            raise ArgumentError(
                f"<timestep_s> {step:g} s is above the stability bound {limit:.3g} s for "
                "this tendon stiffness and junction mass; use a smaller <timestep_s>"
            )
    else:  # the engine's default, unless these parameters need a finer one
        step = min(engine.default_timestep_s(scenario, params), limit)
    if duration is None:  # a table's own window: its end, on this step
        duration = table_window_s(drive, params, step)
    check_steps(duration, step)
    if drive.is_table:  # the last sample of `time_grid(duration, step)`, inside the table
        drive.check_window(duration, max(1, int(round(duration / step))) * step)
    key = cost_key(engine_name, params)
    estimate = estimate_run_s(key, scenario, duration, step)
    if estimate > MAX_RUN_ESTIMATE_S:
        raise ArgumentError(
            f"{duration:g} s at a {step:g} s step on the {engine_name} engine would take "
            f"about {estimate / 60:.0f} min (limit {MAX_RUN_ESTIMATE_S / 60:.0f} min)"
            + either("; use ", LARGER_STEP, SHORTER_WINDOW)
        )
    return RunPlan(
        scenario=cast(Scenario, scenario),
        engine=cast(EngineName, engine_name),
        params=params,
        duration_s=duration,
        timestep_s=step,
        pivot=cast(Pivot, pivot),
        backend=cast(Backend, backend),
        stability_limit_s=None if math.isinf(limit) else limit,
        duration_given=duration_given,
        timestep_given=timestep_given,
        drive=drive,
        preset=preset,
    )


def table_window_s(drive: Drive, params: Parameters, step: float) -> float:
    """A drive table's default window [s]: its end, the last step multiple inside it, within
    MAX_DURATION_S."""
    duration = drive.default_duration_s(params, step)
    if duration > MAX_DURATION_S:
        raise ArgumentError(
            f"the drive table ends at {duration:g} s, beyond the limit of {MAX_DURATION_S:g} s; "
            f"give <duration_s> of at most {MAX_DURATION_S:g} s"
        )
    return duration


def estimate_plans_s(plans: list[RunPlan], threads: int = 1) -> float:
    """Estimated wall time [s] of running every plan (a sweep), before any run: each plan's
    samples times its engine's cost per sample; MuJoCo plans run `threads` at a time."""
    total = sum(
        estimate_run_s(cost_key(p.engine, p.params), p.scenario, p.duration_s, p.timestep_s)
        for p in plans
    )  # each plan at its own cost (a Hill variant's bond graph runs 100x an Eq. 1 one)
    mujoco = bool(plans) and plans[0].engine == "mujoco"
    return total / max(1, threads) if mujoco else total


_DEFAULT = Parameters()  # frozen, so one instance serves every call
