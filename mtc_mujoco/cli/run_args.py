"""The run-defining options every running command shares, defined once, and the plan they make.

`add_run_options` adds --scenario, --engine and --pivot (where the command offers a choice),
--muscle, --hill-activation, --tendon, --counter-movement, the fixed field assignments
(--param NAME=VALUE, or --set on sweep and sensitivity, whose --param is the swept grid), the
muscle's drive (--drive FILE, with --drive-column and --drive-kind where the file's names do not
say), --duration and --timestep.
`run_choices(args)` turns them into `make_plan`'s arguments; `plan_from_args` makes the plan.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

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

if TYPE_CHECKING:  # the parser is built from `core.choices` alone; the rest loads on use
    from mtc_mujoco.core.plan import RunPlan


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """--help with every option's default, unless its help already states it."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        flag = isinstance(action, argparse._StoreTrueAction | argparse._StoreFalseAction)
        if flag or "default" in text or action.default in (None, [], argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """An argument parser whose --help shows the defaults (`HelpFormatter`)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)


def add_run_options(
    parser: argparse.ArgumentParser,
    *,
    engine: str | None = None,
    engines: tuple[str, ...] = ENGINES,
    pivot: bool = False,
    window: bool = True,
    fixed_flag: str = "--param",
    scenario: str = "paper",
) -> None:
    """Add the shared run options to ``parser``.

    engine: the default of --engine (None: the command has no --engine); engines: its choices;
    pivot: whether --pivot is offered; window: whether --duration and --timestep are;
    fixed_flag: the option of fixed field assignments NAME=VALUE ("--param", or "--set" where
    --param is the command's own); scenario: the default of --scenario.
    """
    parser.add_argument("--scenario", choices=SCENARIOS, default=scenario,
                        help="paper: plate held (the paper's reading); free: plate turns")
    if engine is not None:
        parser.add_argument("--engine", choices=engines, default=engine, help="the engine")
    if pivot:
        parser.add_argument("--pivot", choices=PIVOTS, default="toe",
                            help="toe (the paper's model) or ankle (graph engines)")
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
    parser.add_argument(
        "--counter-movement", action="store_true",
        help="free scenario: start dorsiflexed 0.17 rad, body moving down at 0.3 m/s",
    )
    parser.add_argument(
        fixed_flag, action="append", default=[], metavar="NAME=VALUE", dest="fixed",
        help="set a Parameters field, e.g. body_mass_kg=60 (repeatable)",
    )
    parser.add_argument(
        "--drive", type=Path, default=None, metavar="FILE",
        help="drive the muscle by a table instead of Eq. 1: a .csv (time_s,muscle_force_N for "
        "the eq1 muscle, time_s,activation_1 or time_s,excitation_1 for hill), .sto or .mot; "
        "natural cubic spline, never extrapolated (default window: the table's end)",
    )
    parser.add_argument("--drive-column", default=None, metavar="NAME",
                        help="the --drive file's value column, where it has several")
    parser.add_argument("--drive-kind", choices=DRIVE_KINDS, default=None,
                        help="the value column's kind, where its name does not say")
    # the API's names in refusals -> this command's options (`cli.main.option_names`)
    parser.set_defaults(fixed_option=fixed_flag, option_names={
        "muscle_model": "--muscle", "tendon_law": "--tendon", "fixed": fixed_flag,
        "hill_activation": "--hill-activation",
        "counter_movement": "--counter-movement",
    })
    if window:
        parser.add_argument("--duration", type=float, default=None,
                            help="seconds (default pi/omega, or the --drive table's end)")
        parser.add_argument("--timestep", type=float, default=None,
                            help="seconds (default the engine's step)")


def run_overrides(args) -> dict:
    """The Parameters fields the options set (the fixed assignments, --tendon, --muscle,
    --hill-activation), each given once; an option and an assignment that disagree are
    refused."""
    from mtc_mujoco.core.parameters import parse_assignment

    overrides: dict = {}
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


def run_choices(args, engine: str | None = None) -> dict:
    """`make_plan`'s keyword arguments from the options (``engine`` for a command without
    --engine): scenario, engine, pivot, duration_s, timestep_s, counter_movement and the
    Parameters overrides."""
    from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START

    overrides = run_overrides(args)
    explicit = sorted(set(COUNTER_MOVEMENT_START) & set(overrides))
    if args.counter_movement and explicit:
        raise ArgumentError(
            f"--counter-movement sets {', '.join(COUNTER_MOVEMENT_START)}; drop it or "
            f"{getattr(args, 'fixed_option', '--param')} {explicit[0]}"
        )
    choices = {
        "scenario": args.scenario,
        "engine": engine or args.engine,
        "pivot": getattr(args, "pivot", "toe"),
        "duration_s": getattr(args, "duration", None),
        "timestep_s": getattr(args, "timestep", None),
        "counter_movement": args.counter_movement,
        **overrides,
    }
    drive = drive_from_args(args)
    if drive is not None:
        choices["drive"] = drive
    return choices


def drive_from_args(args):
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


def plan_from_args(args, engine: str | None = None) -> RunPlan:
    """The run plan the options describe (`registry.make_plan`, every choice checked)."""
    from mtc_mujoco.engines.registry import make_plan

    return make_plan(**run_choices(args, engine))


def add_allow_long(parser: argparse.ArgumentParser, what: str = "a run") -> None:
    """Add ``--allow-long``: the command's whole estimate, stated before it starts, may exceed
    an hour (refused without it)."""
    parser.add_argument(
        "--allow-long",
        action="store_true",
        help=f"run {what} estimated at more than an hour in all (refused without it)",
    )
