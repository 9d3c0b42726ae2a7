"""The run-defining options every running command shares, defined once, and the plan they make.

`add_run_options` adds --scenario, --engine and --pivot (where the command offers a choice),
--muscle, --hill-activation, --tendon, --counter-movement, a named parameter set (--preset
NAME), the fixed field assignments applied after it (--set NAME=VALUE), the muscle's drive
(--drive FILE, with --drive-column and --drive-kind where the file's names do not say),
--duration and --timestep. The grammar is one for every
command (`GRAMMAR`): --set fixes a field, --grid gives a sweep's values, --range a fit's or a
sensitivity analysis's bounds; --param is refused, naming the option meant.
`run_choices(args)` turns them into `make_plan`'s arguments; `plan_from_args` makes the plan.
"""

from __future__ import annotations

import argparse
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mtc_mujoco.core.choices import (
    DRIVE_KINDS,
    ENGINES,
    HILL_ACTIVATIONS,
    MUSCLE_MODELS,
    PIVOTS,
    SCENARIOS,
    TENDON_LAWS,
)
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.spec import RunSpec

if TYPE_CHECKING:  # the parser is built from `core.choices` alone; the rest loads on use
    from mtc_mujoco.core.plan import RunPlan


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """--help with every option's default, unless its help already states it."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        flag = isinstance(action, argparse._StoreTrueAction | argparse._StoreFalseAction)
        if flag or "default" in text or action.default in (None, [], argparse.SUPPRESS):
            return text
        if isinstance(action.default, list | tuple):  # several values: as they are typed
            shown = " ".join(str(v) for v in action.default).replace("%", "%%")
            return f"{text} (default: {shown})"
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """An argument parser whose --help shows the defaults (`HelpFormatter`)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)


# The command-line grammar: each way of naming fields and their values, and the example it
# shows. A command offers those its study takes; --param is refused, naming the one meant.
GRAMMAR = {
    "--set": ("NAME=VALUE", "fix a Parameters field, e.g. body_mass_kg=60 (repeatable)"),
    "--grid": ("NAME=START:STOP:N|v1,v2", "a swept Parameters field: N values from START to "
               "STOP, or a list (repeatable)"),
    "--range": ("NAME=LOW:HIGH", "a Parameters field's range, e.g. force_amplitude_N=900:1500 "
                "(repeatable)"),
}


class _Refused(argparse.Action):
    """An option that is not the package's grammar: refused in one line naming the one meant."""

    def __init__(self, option_strings: Sequence[str], dest: str, meant: str,
                 **kwargs: Any) -> None:
        self.meant = meant
        super().__init__(option_strings, dest, nargs=1, help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        metavar, text = GRAMMAR[self.meant]
        parser.exit(2, f"mtc-mujoco: error: {option_string} is not an option; use {self.meant} "
                    f"{metavar}: {text}\n")


def add_grammar(parser: argparse.ArgumentParser, flag: str, dest: str,
                required: bool = False) -> None:
    """Add one of the grammar's options (`GRAMMAR`: --set, --grid or --range) as ``dest``."""
    metavar, text = GRAMMAR[flag]
    parser.add_argument(flag, action="append", default=[], metavar=metavar, dest=dest,
                        required=required, help=text)


def add_flag(parser: argparse.ArgumentParser, flag: str, help: str,
             default: bool | None = False, dest: str | None = None) -> None:
    """Add a boolean option, the one pattern of every flag: ``--name`` and ``--no-name``
    (default False, True, or None where the command decides; ``dest`` default the name)."""
    if dest is None:
        parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=default,
                            help=help)
    else:
        parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=default,
                            help=help, dest=dest)


def add_preset(parser: argparse.ArgumentParser, repeatable: bool = False,
               default: object = None, help: str | None = None) -> None:
    """Add ``--preset NAME``: a named parameter set (`core.presets`), which --set and the
    muscle and tendon options change after it (``repeatable``: several, as a list)."""
    from mtc_mujoco.core.choices import PRESET_NAMES

    text = help or (f"a named parameter set: {', '.join(PRESET_NAMES)} (default the paper's "
                    "Table 1 and Eq. 1); --set applies after it")
    parser.add_argument("--preset", action="append" if repeatable else "store", default=default,
                        metavar="NAME", help=text)



def refuse_param(parser: argparse.ArgumentParser, meant: str = "--set") -> None:
    """Refuse --param in one line naming ``meant``, this command's option for what it meant."""
    parser.add_argument("--param", action=_Refused, meant=meant, dest="refused_param")


def _spec_help(name: str) -> str:
    return RunSpec.doc(name)


def add_run_options(
    parser: argparse.ArgumentParser,
    *,
    engine: str | None = None,
    engines: tuple[str, ...] = ENGINES,
    pivot: bool = False,
    window: bool = True,
    scenario: str | None = "paper",
    param_means: str = "--set",
) -> None:
    """Add the run specification's options (`core.spec.RunSpec`, whose fields document them)
    to ``parser``.

    engine: the default of --engine (None: the command has no --engine); engines: its choices;
    pivot: whether --pivot is offered; window: whether --duration and --timestep are;
    scenario: the default of --scenario; param_means: the option a --param was meant as
    (--set, or the command's --grid or --range).
    """
    parser.add_argument("--scenario", choices=SCENARIOS, default=scenario,
                        help=_spec_help("scenario"))
    if engine is not None:
        parser.add_argument("--engine", choices=engines, default=engine,
                            help=_spec_help("engine"))
    if pivot:
        parser.add_argument("--pivot", choices=PIVOTS, default="toe", help=_spec_help("pivot"))
    parser.add_argument(
        "--muscle", choices=MUSCLE_MODELS, default=None,
        help="muscle model (default eq1, the paper's force source; hill: Rajagopal 2016 curves)",
    )
    parser.add_argument(
        "--hill-activation", choices=HILL_ACTIVATIONS, default=None,
        help="the Hill muscle's activation (default derived, from Eq. 1; dynamics: that as an "
        "excitation; excitation: a step u(t), the hill_excitation* fields; maximal: u = 1 "
        "from the start)",
    )
    parser.add_argument(
        "--tendon", choices=TENDON_LAWS, default=None,
        help="tendon law (default quadratic, k2 calibrated on 2600 N at 25.8 mm)",
    )
    add_flag(parser, "--counter-movement", _spec_help("counter_movement"))
    add_preset(parser)
    add_grammar(parser, "--set", "fixed")
    refuse_param(parser, param_means)
    _add_drive_options(parser)
    # the API's names in refusals -> this command's options (`cli.main.option_names`)
    parser.set_defaults(option_names={
        "muscle_model": "--muscle", "tendon_law": "--tendon", "fixed": "--set",
        "hill_activation": "--hill-activation",
        "counter_movement": "--counter-movement",
    })
    if window:
        parser.add_argument("--duration", type=float, default=None,
                            help=_spec_help("duration_s"))
        parser.add_argument("--timestep", type=float, default=None,
                            help=_spec_help("timestep_s"))


def _add_drive_options(parser: argparse.ArgumentParser) -> None:
    """--drive FILE, with --drive-column and --drive-kind where the file's names do not say."""
    parser.add_argument(
        "--drive", type=Path, default=None, metavar="FILE",
        help="drive the muscle by a table instead of Eq. 1: a .csv (time_s,muscle_force_N for "
        "the eq1 muscle, time_s,activation_1 or time_s,excitation_1 for hill), .sto or .mot; "
        "natural cubic spline for a force, PCHIP (never outside [0, 1]) for an activation or "
        "excitation; never extrapolated (default window: the table's end)",
    )
    parser.add_argument("--drive-column", default=None, metavar="NAME",
                        help="the --drive file's value column, where it has several (any CSV, "
                        "e.g. optimize's optimal_timeseries.csv with --drive-kind)")
    parser.add_argument("--drive-kind", choices=DRIVE_KINDS, default=None,
                        help="the value column's kind, where its name does not say")


def run_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The Parameters fields the options set (the fixed assignments, --tendon, --muscle,
    --hill-activation), each given once; an option and an assignment that disagree are
    refused."""
    from mtc_mujoco.core.parameters import parse_assignment

    overrides: dict[str, Any] = {}
    for text in args.fixed:
        name, value = parse_assignment(text)
        if name in overrides:
            raise ArgumentError(f"{name} is given twice; give each parameter once")
        overrides[name] = value
    for option, field in (("tendon", "tendon_law"), ("muscle", "muscle_model"),
                          ("hill_activation", "hill_activation")):
        value = getattr(args, option, None)
        if value is None:
            continue
        given = overrides.get(field, value)
        if given != value:
            flag = "--" + option.replace("_", "-")
            raise ArgumentError(f"{flag} {value} and {field}={given} disagree; give one")
        overrides[field] = value
    return overrides


# the option that sets a Parameters field besides --set (for the preset's log lines)
_FIELD_FLAGS = {"tendon_law": "--tendon", "muscle_model": "--muscle",
                "hill_activation": "--hill-activation"}


def preset_choice(args: argparse.Namespace, overrides: dict[str, Any],
                  named: bool = False) -> dict[str, Any]:
    """The --preset of ``args`` as run choices: {"preset": NAME} (``named``: the plan records
    it) or {"params": its Parameters}, {} without one; a field that ``overrides`` gives and the
    preset sets too is named in a log line saying which wins (the given one)."""
    name = getattr(args, "preset", None)
    if name is None:
        return {}
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.core.presets import get_preset, overlap_lines

    params = Parameters.preset(name)  # an unknown name is refused here, listing the presets
    given_flags = {field: flag for field, flag in _FIELD_FLAGS.items()
                   if getattr(args, flag[2:].replace("-", "_"), None) is not None}
    for line in overlap_lines(get_preset(name, Parameters()), overrides, given_flags):
        logging.getLogger(__name__).info(line)
    return {"preset": name} if named else {"params": params}


def run_choices(args: argparse.Namespace, engine: str | None = None,
                named_preset: bool = False) -> dict[str, Any]:
    """`make_plan`'s keyword arguments from the options (``engine`` for a command without
    --engine): scenario, engine, pivot, duration_s, timestep_s, counter_movement, the preset
    (`preset_choice`: its name where ``named_preset``, else its parameters) and the
    Parameters overrides."""
    overrides = run_overrides(args)
    choices: dict[str, Any] = {
        "scenario": args.scenario,
        "engine": engine or args.engine,
        "pivot": getattr(args, "pivot", "toe"),
        "duration_s": getattr(args, "duration", None),
        "timestep_s": getattr(args, "timestep", None),
        "counter_movement": args.counter_movement,
        **preset_choice(args, overrides, named_preset),
        **overrides,
    }
    if getattr(args, "backend", None) is not None:
        choices["backend"] = args.backend
    drive = drive_from_args(args)
    if drive is not None:
        choices["drive"] = drive
    return choices


def drive_from_args(args: argparse.Namespace) -> Any:
    """The table --drive names (read and checked: `core.drive_files.read_drive`), or None for
    Eq. 1; --drive-column or --drive-kind without --drive is refused."""
    from mtc_mujoco.core.drive_files import read_drive

    path = getattr(args, "drive", None)
    column, kind = getattr(args, "drive_column", None), getattr(args, "drive_kind", None)
    if path is None:
        if column is not None or kind is not None:
            raise ArgumentError("--drive-column and --drive-kind choose within a --drive FILE; "
                                "give the file")
        return None
    return read_drive(path, column, kind)


def spec_from_args(args: argparse.Namespace, engine: str | None = None) -> RunSpec:
    """The run specification the options describe (`RunSpec.of`; each choice is checked when
    the run is planned)."""
    return RunSpec.of(**run_choices(args, engine))


def plan_from_args(args: argparse.Namespace, engine: str | None = None) -> RunPlan:
    """The run plan the options describe (`registry.make_plan`, every choice checked)."""
    from mtc_mujoco.engines.registry import make_plan

    return make_plan(**run_choices(args, engine, named_preset=True))


def add_jobs(parser: argparse.ArgumentParser) -> None:
    """Add ``--jobs N``: the worker processes of the command's task graph (`core.tasks`)."""
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="worker processes (default: one per core); the files written are "
                        "the same for any number")


def long_running(parser: argparse.ArgumentParser) -> None:
    """Mark a command that can run longer than a few seconds: `main` shows it as a stage from
    its start (`core.progress`: on a terminal a status line; elsewhere its stages' lines name
    it)."""
    parser.set_defaults(long_running=True)


def add_allow_long(parser: argparse.ArgumentParser, what: str = "a run") -> None:
    """Add ``--allow-long``: the command's whole estimate, stated before it starts, may exceed
    half an hour or half the machine's memory (refused without it)."""
    add_flag(parser, "--allow-long",
             f"run {what} estimated at more than half an hour, or half the machine's memory, "
             "in all (refused without it)")

