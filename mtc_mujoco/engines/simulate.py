"""One entry point for every engine: choices -> run plan -> engine -> checked Result."""

from __future__ import annotations

from typing import Any

from mtc_mujoco.core.errors import MtcError, SimulationDiverged, either
from mtc_mujoco.core.invariants import check_result
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.engines.registry import REGISTRY, check_made, make_plan


def simulate(spec: RunSpec | str | None = None, engine: str | None = None, /,
             **fields: Any) -> Result:
    """Run one engine on one scenario and return its checked Result.

    ``spec`` is a `RunSpec`, or the scenario's name with the engine and the spec's fields as
    keywords (`RunSpec.of`), e.g. ``simulate("free", "mujoco", counter_movement=True)``:

        scenario: "paper" (the plate held by the force plate's inertia, the paper's reading) or
            "free" (the plate turns about the toe and the body may take off; the run stops at
            take-off, `mtc_mujoco.core.takeoff`).
        engine: "analytic" (closed form, paper scenario), "bondgraph", "mujoco" or "opensim"
            (the optional extra: ``pip install 'mtc_mujoco[opensim]'``; MissingDependency
            without it).
        pivot: "toe" (the paper's model) or "ankle" (its first reading, graph engines only).
        duration_s: the window [s]; default pi/omega (Eq. 1 from F(0) over its peak back to
            F(0)), or, under a drive table, the table's end.
        timestep_s: MuJoCo's integration step [s] (default per scenario and muscle, lowered to
            the stability bound); the output grid of the other engines (default 1e-4 s).
        params: a `Parameters` (default Table 1 and Eq. 1); ``overrides`` change its fields,
            e.g. ``body_mass_kg=60`` (the weight follows: W = m g, g = 10 m/s^2),
            ``muscle_model="hill"``, ``tendon_law="thelen"``.
        counter_movement: free scenario: start with the plate dorsiflexed by 0.17 rad and the
            body moving down at 0.3 m/s.
        drive: what the muscle is given: None for Eq. 1, or a table of the muscle model's
            kind, the muscle force F(t) [N] (``muscle_force_N``) for the Eq. 1 muscle, the
            activation (``activation_1``) or the excitation (``excitation_1``, with
            hill_activation "excitation") for the Hill muscle: a .csv (``time_s,<kind>``),
            .sto or .mot file, a pandas DataFrame or Series, a mapping of columns or a
            `TableDrive`; interpolated by the natural cubic spline (a force) or PCHIP (an
            activation or excitation, never outside [0, 1]), never extrapolated
            (`mtc_mujoco.core.drive`). drive_column, drive_kind: the value column and its
            kind where the file's column names do not say.

    Returns:
        A `Result`: ``summary`` (the keys of `mtc_mujoco.core.schema.SUMMARY_SCHEMA` this run
        reports, e.g. ``tendon_force_peak_N``, ``tendon_elongation_peak_mm``,
        ``jump_height_m``, and ``parameters``), ``timeseries`` (``time_s``,
        ``tendon_force_N``, ... one array each), ``extras`` and ``plan``.

    Raises ArgumentError for a bad or unsupported choice (one line naming it), RunFailure
    subclasses when the run diverged (SimulationDiverged) or broke an invariant
    (ResultRefused).
    """
    return run_plan(make_plan(spec, engine, **fields))


def run_plan(plan: RunPlan) -> Result:
    """Run a plan on its engine; returns its Result, checked
    (`check_result`: every number finite and the scenario's invariants held) before it is
    handed out. Raises SimulationDiverged when the run went unstable, ResultRefused when it
    broke an invariant (both RunFailure). Every plan, one read back or built by hand too, is
    held to `make_plan`'s checks first (`registry.check_made`)."""
    check_made(plan)
    try:
        result = REGISTRY[plan.engine].run(plan)  # a plan's engine was checked when it was made
    except MtcError:
        raise
    except (ArithmeticError, RuntimeError, ValueError) as error:
        # The arithmetic or integrator of an engine gave up (an overflow, a step below the
        # doubles' spacing, a non-finite state): the plan's numbers are outside what it can run.
        raise SimulationDiverged(failed_run_message(plan, error)) from error
    check_result(result.summary, result.timeseries, plan.params, plan.drive)
    return result


def failed_run_message(plan: RunPlan, error: Exception) -> str:
    """One line for an engine run that raised `error`: what failed and what to change."""
    if isinstance(error, OverflowError):  # Python's "(34, 'Numerical result out of range')"
        text = "a number grew past the doubles' range, 1.8e308"
    elif isinstance(error, ZeroDivisionError):
        text = "a division by zero"
    else:
        text = " ".join(str(error).split()) or type(error).__name__
        if len(text) > 160:
            text = text[:157] + "..."
    changed = plan.params.changed_fields()
    numbers = [name for name, value in changed.items() if not isinstance(value, str)]
    choices = [f"{name} {value}" for name, value in changed.items() if isinstance(value, str)]
    if numbers:
        fix = f"bring {', '.join(numbers[:3])} nearer the default"
    elif choices:  # the defaults' numbers under other choices: another engine may run them
        fix = (f"run {', '.join(choices[:3])} on another <engine>, or rerun with --debug and "
               "report it")
    else:
        fix = "rerun with --debug and report it"
    return (
        f"the {plan.engine} run of the {plan.scenario} scenario failed ({text}); its numbers "
        f"lie outside what the engine can integrate: {fix}"
        + either("; or use ", "a smaller <timestep_s>")
    )
