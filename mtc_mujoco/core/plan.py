"""The run plan: every choice of one run, resolved and checked once, then handed down.

A `RunPlan` is made at each entry (the API's `simulate`, `sweep`, `compare`; the command line)
by `mtc_mujoco.engines.registry.make_plan`, which checks the choices against the engine's
declared `Capabilities`, resolves the window (pi/omega unless given) and the step (the engine's
default unless given; MuJoCo lowers it to its stability bound) and checks the limits. Engines,
sweeps, workers, reports and files receive the plan; nothing below the entry re-checks a choice.
A plan is frozen, hashable and picklable; `to_dict` is what `summary.json` holds under "plan"
(the parameters are beside it under "parameters"), and `from_dict` makes the same plan again.
The plan's `drive` is what the muscle is given (`core.drive`: Eq. 1, or a table); a table is
named in "plan" by its kind, span, samples and sha256, its samples written beside summary.json
as drive.csv.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import (
    COUNTER_MOVEMENT_START,
    HILL_ACTIVATIONS,
    HILL_CURVES,
    MUSCLE_MODELS,
    TENDON_LAWS,
    Parameters,
    field_names,
)
from mtc_mujoco.core.run_options import (  # the choices, defined once there
    BACKENDS,
    ENGINES,
    PIVOTS,
    SCENARIOS,
    Backend,
    EngineName,
    Pivot,
    Scenario,
    check_choice,
    check_duration,
    check_steps,
    time_grid,
)
from mtc_mujoco.core.validation import positive_seconds

__all__ = ["BACKENDS", "ENGINES", "PIVOTS", "SCENARIOS", "Backend", "Capabilities",
           "EngineName", "Pivot", "RunPlan", "Scenario"]


@dataclass(frozen=True)
class Capabilities:
    """What an engine can run: the choices a plan may ask of it, and the optional package it
    needs (None: none). `refusal` says in one line what a plan asks for that is missing.
    hill_curves: the Hill curve sets the engine evaluates; a run whose call does not set
    hill_curves gets the first of them when its parameters hold one the engine lacks
    (`registry.make_plan`)."""

    label: str
    scenarios: tuple[str, ...]
    pivots: tuple[str, ...] = ("toe",)
    muscle_models: tuple[str, ...] = MUSCLE_MODELS
    hill_activations: tuple[str, ...] = HILL_ACTIVATIONS
    hill_curves: tuple[str, ...] = HILL_CURVES
    tendon_laws: tuple[str, ...] = TENDON_LAWS
    backends: tuple[str, ...] = ("cpu",)
    # the drive-table kinds (`core.drive_kinds.KINDS`) the engine follows; None: every kind
    drive_kinds: tuple[str, ...] | None = None
    requires: str | None = None
    # scenario ("paper", "free", or "<scenario>/hill" where the Hill muscle's model differs) ->
    # the Parameters fields the engine's model reads besides the muscle's and the tendon law's
    # (`core.reads.fields_read` adds those); a field set that the run does not read is refused
    reads: dict[str, frozenset[str]] = field(default_factory=dict, hash=False, compare=False)
    # choice -> what to use instead, appended to a refusal ("<engine> bondgraph or analytic")
    advice: dict[str, str] = field(default_factory=dict, hash=False, compare=False)

    def refusal(self, scenario: str, pivot: str, params: Parameters, backend: str) -> str | None:
        """The one-line reason this engine cannot run the choices, or None if it can."""
        asks: tuple[tuple[str, str, tuple[str, ...]], ...] = (
            ("scenario", scenario, self.scenarios),
            ("pivot", pivot, self.pivots),
            ("muscle_model", params.muscle_model, self.muscle_models),
            ("tendon_law", params.tendon_law, self.tendon_laws),
            ("backend", backend, self.backends),
        )
        if params.muscle_model == "hill":
            asks += (
                ("hill_activation", params.hill_activation, self.hill_activations),
                ("hill_curves", params.hill_curves, self.hill_curves),
            )
        for what, value, offered in asks:
            if value not in offered:
                line = (
                    f"the {self.label} has no <{what}> {value!r} (it offers "
                    f"{', '.join(offered)})"
                )
                hint = self.advice.get(f"{what}={value}") or self.advice.get(what)
                return f"{line}; {hint}" if hint else line
        return None


@dataclass(frozen=True)
class RunPlan:
    """One run's every choice, resolved: what `simulate` runs and `summary.json` records.

    scenario: "paper" (plate held by the force plate's inertia) or "free" (plate turns);
    engine: "analytic", "bondgraph", "mujoco" or "opensim"; pivot: "toe" or "ankle" (graph
    engines); params: every physical number and model choice (`Parameters`); duration_s: the
    window [s] (pi/omega unless given); timestep_s: the step [s] (MuJoCo's integration step,
    the output grid of the others); backend: how MuJoCo steps ("cpu" or "warp");
    stability_limit_s: MuJoCo's largest accepted step [s] (None for the other engines);
    duration_given / timestep_given: whether the caller set them (else defaults); drive:
    what the muscle is given (`core.drive`: Eq. 1 from the parameters, or a table); preset:
    the named parameter set the parameters started from (`core.presets`), or None.
    """

    scenario: Scenario
    engine: EngineName
    params: Parameters
    duration_s: float
    timestep_s: float
    pivot: Pivot = "toe"
    backend: Backend = "cpu"
    stability_limit_s: float | None = None
    duration_given: bool = False
    timestep_given: bool = False
    drive: Drive = EQUATION_ONE
    preset: str | None = None

    @property
    def times(self) -> np.ndarray:
        """The sample times t = 0, dt, ..., N dt [s] (N dt the step multiple nearest the window)."""
        return time_grid(self.duration_s, self.timestep_s)

    @property
    def samples(self) -> int:
        """How many samples the window holds (len(times))."""
        return max(1, int(round(self.duration_s / self.timestep_s))) + 1

    @property
    def counter_movement(self) -> bool:
        """Whether the run starts with the counter-movement (plate dorsiflexed, body moving)."""
        p = self.params
        return all(getattr(p, name) == value for name, value in COUNTER_MOVEMENT_START.items())

    def to_dict(self) -> dict[str, Any]:
        """The plan as JSON-ready values (the parameters travel beside it, as "parameters"; a
        table drive is named under "drive", its samples written apart as drive.csv)."""
        out: dict[str, Any] = {
            "scenario": self.scenario,
            "engine": self.engine,
            "pivot": self.pivot,
            "backend": self.backend,
            "duration_s": self.duration_s,
            "timestep_s": self.timestep_s,
            "duration_given": self.duration_given,
            "timestep_given": self.timestep_given,
            "stability_limit_s": self.stability_limit_s,
            # which of the parameters' weight and gravity were given (else W = m g follows)
            "weight_given": list(self.params.given_weight()),
        }
        drive = self.drive.to_dict()
        if drive is not None:  # Eq. 1 is the default, its constants are the parameters'
            out["drive"] = drive
        if self.preset is not None:  # the named set the parameters started from
            out["preset"] = self.preset
        return out

    @classmethod
    def from_dict(cls, plan: object, parameters: object, drive: Drive | None = None,
                  source: str = "the plan") -> RunPlan:
        """The plan that `to_dict` wrote, with its parameters (a summary.json's "parameters")
        and, for a plan that names a drive table, that table (`core.drive_files.read_run_drive`
        reads a run folder's drive.csv; `results.load` does).

        Every value read back is checked as `registry.make_plan` checks a caller's (the
        choices, the window and step and their limits, every parameter), and `run_plan`
        checks the plan against its engine before it runs; ``source`` names the record in a
        refusal ("summary.json's plan")."""
        if not isinstance(plan, dict) or not isinstance(parameters, dict):
            raise ArgumentError(f"{source} is not an object of choices with its parameters")
        missing = [name for name in PLAN_FIELDS if name not in plan]
        if missing:
            raise ArgumentError(f"{source} lacks {missing[0]}; it was not written by to_dict")
        values = _checked_parameters(parameters, plan.get("weight_given", (True, True)), source)
        if "drive" in plan and (drive is None or not drive.is_table):
            where = plan["drive"].get("source") if isinstance(plan["drive"], dict) else None
            raise ArgumentError(
                f"the plan names a drive table ({where}), kept beside summary.json as "
                "drive.csv; load the folder (load) or give the table"
            )
        fields = _checked_plan_fields(plan, values, source)
        preset = plan.get("preset")
        if preset is not None:
            from mtc_mujoco.core.presets import check_preset

            try:
                check_preset(preset)
            except ArgumentError as error:
                raise ArgumentError(f"{source}: {error}") from None
        return cls(params=values, drive=drive or EQUATION_ONE, preset=preset, **fields)


PLAN_FIELDS = ("scenario", "engine", "pivot", "backend", "duration_s", "timestep_s",
               "duration_given", "timestep_given", "stability_limit_s")


def _checked_parameters(parameters: dict, weight_given: object, source: str) -> Parameters:
    """The Parameters of a plan record (unknown or bad fields refused, naming ``source``)."""
    if (not isinstance(weight_given, list | tuple) or len(weight_given) != 2
            or not all(isinstance(flag, bool) for flag in weight_given)):
        raise ArgumentError(f"{source}: weight_given must be two true/false flags")
    values = dict(parameters)
    unknown = sorted(set(values) - set(field_names()))
    if unknown:
        raise ArgumentError(f"{source}: {unknown[0]!r} is not a parameter of the model")
    if not weight_given[0]:
        values["body_weight_N"] = None
    if not weight_given[1]:
        values["gravity_m_per_s2"] = None
    try:
        return Parameters(**values)
    except ArgumentError as error:
        raise ArgumentError(f"{source}: {error}") from None


def _checked_plan_fields(plan: dict, params: Parameters, source: str) -> dict:
    """The plan record's choices and numbers, checked as `make_plan` checks a caller's."""
    try:
        for name, choices in (("scenario", SCENARIOS), ("engine", ENGINES),
                              ("pivot", PIVOTS), ("backend", BACKENDS)):
            check_choice(name, plan[name], choices)
        for name in ("duration_given", "timestep_given"):
            if not isinstance(plan[name], bool):
                raise ArgumentError(f"<{name}> must be true or false, got {plan[name]!r}")
        duration = positive_seconds("duration_s", plan["duration_s"])
        step = positive_seconds("timestep_s", plan["timestep_s"])
        limit = positive_seconds("stability_limit_s", plan["stability_limit_s"])
        assert duration is not None and step is not None  # positive_seconds(None) is None
        check_duration(duration, True, params.force_frequency_rad_per_s)
        check_steps(duration, step)
        if limit is not None and step > limit:
            raise ArgumentError(f"<timestep_s> {step:g} s is above its stability bound {limit:g} s")
    except ArgumentError as error:
        raise ArgumentError(f"{source}: {error}") from None
    return {name: plan[name] for name in PLAN_FIELDS} | {
        "duration_s": duration, "timestep_s": step, "stability_limit_s": limit}
