"""The run-defining options every running command shares, defined once, and the plan they make.

`add_run_options` adds --scenario, --engine and --pivot (where the command offers a choice),
--muscle, --hill-activation, --tendon, --counter-movement, the fixed field assignments
(--set NAME=VALUE), the muscle's drive (--drive FILE, with --drive-column and --drive-kind
where the file's names do not say), --duration and --timestep. The grammar is one for every
command (`GRAMMAR`): --set fixes a field, --grid gives a sweep's values, --range a fit's or a
sensitivity analysis's bounds; --param is refused, naming the option meant.
`run_choices(args)` turns them into `make_plan`'s arguments; `plan_from_args` makes the plan.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mtc_mujoco.core.drive_kinds import KINDS
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import (
    COUNTER_MOVEMENT_START,
    HILL_ACTIVATIONS,
    MUSCLE_MODELS,
    TENDON_LAWS,
    parse_assignment,
)
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.run_options import ENGINES, PIVOTS, SCENARIOS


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

    def __init__(self, option_strings, dest, meant: str, **kwargs):
        self.meant = meant
        super().__init__(option_strings, dest, nargs=1, help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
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
             default: bool | None = False) -> None:
    """Add a boolean option, the one pattern of every flag: ``--name`` and ``--no-name``
    (default False, True, or None where the command decides)."""
    parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=default, help=help)


def refuse_param(parser: argparse.ArgumentParser, meant: str = "--set") -> None:
    """Refuse --param in one line naming ``meant``, this command's option for what it meant."""
    parser.add_argument("--param", action=_Refused, meant=meant, dest="refused_param")


def _spec_help(name: str) -> str:
    from mtc_mujoco.core.spec import RunSpec

    return RunSpec.doc(name)


def add_run_options(
    parser: argparse.ArgumentParser,
    *,
    engine: str | None = None,
    engines: tuple[str, ...] = ENGINES,
    pivot: bool = False,
    window: bool = True,
    scenario: str = "paper",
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
    add_grammar(parser, "--set", "fixed")
    refuse_param(parser, param_means)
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
    parser.add_argument("--drive-kind", choices=tuple(KINDS), default=None,
                        help="the value column's kind, where its name does not say")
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


def run_overrides(args) -> dict:
    """The Parameters fields the options set (the fixed assignments, --tendon, --muscle,
    --hill-activation), each given once; an option and an assignment that disagree are
    refused."""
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
    overrides = run_overrides(args)
    explicit = sorted(set(COUNTER_MOVEMENT_START) & set(overrides))
    if args.counter_movement and explicit:
        raise ArgumentError(
            f"--counter-movement sets {', '.join(COUNTER_MOVEMENT_START)}; drop it or "
            f"--set {explicit[0]}"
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
    add_flag(parser, "--allow-long",
             f"run {what} estimated at more than an hour in all (refused without it)")


def add_data_options(p: argparse.ArgumentParser, time_zero: bool = True) -> None:
    """Add the options that read a recording (`core.measurement_readers.read_measurement`):
    --data, --column, --platform, --lowpass-hz, --flip-sign and (``time_zero``) --time-zero."""
    p.add_argument("--data", type=Path, required=True,
                   help="the recording: .csv (a time column and columns named with units: "
                   "time_s,vertical_force_N or Time (s),Fz (kN)), OpenSim .mot/.sto, or .c3d (a "
                   "force platform's Fz)")
    p.add_argument("--column", default=None,
                   help="the column to read (CSV, .mot/.sto; default the only value column, the "
                   "vertical force of several, or the one *_vy force of a .mot)")
    p.add_argument("--platform", type=int, default=1, help="C3D: the force platform, from 1")
    p.add_argument("--lowpass-hz", type=float, default=None,
                   help="zero-lag low-pass cut-off in Hz (4th-order Butterworth, forwards and "
                   "backwards; default none)")
    add_flag(p, "--flip-sign",
             "multiply the force by -1 (a plate that reports the force on itself)")
    if time_zero:
        p.add_argument("--time-zero", type=float, default=None,
                       help="the file's time in s that is the model's t = 0 (earlier samples "
                       "dropped)")


# an options field's unit suffix -> the metavar of its option (`add_options_fields`)
METAVARS = {"_s": "S", "_N": "N", "_m_per_s2": "M_PER_S2", "_hz": "HZ"}


def add_options_fields(parser: argparse.ArgumentParser, options_class: type,
                       skip: tuple[str, ...] = ()) -> None:
    """Add one option per field of an options class (`core.options.Options`): its flag
    (``flag``, else ``--field-name``), its doc as the help, its default, its choices; a bool
    field is a --name/--no-name flag. Fields marked ``cli=False`` and ``skip`` are left out;
    `options_from_args` makes the object back."""
    import dataclasses

    for f in dataclasses.fields(options_class):
        meta = f.metadata
        if not meta.get("cli", True) or f.name in skip:
            continue
        flag = meta.get("flag") or "--" + f.name.replace("_", "-")
        text = str(meta.get("doc", "")).replace("%", "%%")
        annotation = str(f.type)
        if annotation == "bool":
            add_flag(parser, flag, text, default=f.default)
            parser.set_defaults(**{f.name: f.default})
            continue
        kind = float if "float" in annotation else int if "int" in annotation else str
        metavar = meta.get("metavar") or next(
            (m for suffix, m in METAVARS.items() if f.name.endswith(suffix)), None)
        parser.add_argument(flag, dest=f.name, type=kind, default=f.default,
                            choices=meta.get("choices"), metavar=metavar, help=text)
    # the API's names in refusals -> this command's options (`cli.main.option_names`)
    names = {f.name: f.metadata.get("flag") or "--" + f.name.replace("_", "-")
             for f in dataclasses.fields(options_class)
             if f.metadata.get("cli", True) and f.name not in skip}
    parser.set_defaults(option_names={**(parser.get_default("option_names") or {}), **names})


def options_from_args(args: argparse.Namespace, options_class: type) -> object:
    """The options object of `add_options_fields`' options (every field the parser has)."""
    import dataclasses

    given = {f.name: getattr(args, f.name) for f in dataclasses.fields(options_class)
             if hasattr(args, f.name)}
    return options_class(**given)
