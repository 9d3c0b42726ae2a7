"""Subcommands that start from a measurement: fit (parameters to a trace, one or many) and
estimate (the tendon force a force-plate trace implies under the ankle pivot and the toe pivot).

Their options are built from `FitOptions` and `EstimateOptions` (`cli.grammar`), so a default
and its help are written once. The studies and their writers are imported inside the handlers
(building the parser imports nothing heavy).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.grammar import add_options, comma_separated, options_from_args
from mtc_mujoco.cli.run_args import add_flag, add_grammar, add_run_options, run_choices
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, EstimateOptions, FitOptions


def parse_window(text: str) -> tuple[float, float]:
    """``START:END`` in seconds."""
    parts = text.split(":")
    try:
        start, end = (float(v) for v in parts)
    except ValueError:
        raise ArgumentError(f"--window {text!r} must be START:END in seconds, e.g. 0:0.3") from None
    return start, end


def parse_starts(texts: list[str]) -> dict[str, float]:
    """``NAME=VALUE`` starts."""
    out: dict[str, float] = {}
    for text in texts:
        name, sep, raw = text.partition("=")
        try:
            value: float | None = float(raw)
        except ValueError:
            value = None
        if not sep or not name.strip() or value is None:
            raise ArgumentError(f"--start {text!r} must be NAME=VALUE, e.g. force_amplitude_N=1000")
        if name.strip() in out:
            raise ArgumentError(f"--start {name.strip()} is given twice")
        out[name.strip()] = value
    return out


PARSE: dict[str, Callable[[str], Any]] = {"window_s": parse_window, "weights": str,
                                          "engines": comma_separated}


def _add_fit_options(p: argparse.ArgumentParser, options: type[FitOptions]) -> None:
    add_grammar(p, "--range", "ranges")
    p.add_argument("--start", action="append", default=[], metavar="NAME=VALUE",
                   help=FitOptions.doc("start"))
    parse = dict(PARSE, fit_dir=Path) if options is EstimateOptions else PARSE
    add_options(p, options, parse=parse)
    p.add_argument("--timestep", type=float, default=None, help=RunSpec.doc("timestep_s"))


def _names(p: argparse.ArgumentParser, extra: dict[str, str]) -> None:
    p.set_defaults(option_names={**p.get_default("option_names"), **extra})


def add_fit_parser(subparsers: Any) -> None:
    """Add the ``fit`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "fit",
        help="fit Parameters fields to measured traces (least squares, three kinds of 95 %% "
        "interval, a verdict on the model)",
        description="Fit the --range fields (default for a force plate: from the data) so that "
        "the engine's --output column matches each recording at its own times, over --window; "
        "the scenario follows the output (free for the toe reaction) unless given. One file: "
        "DIR/fit.json, DIR/fit.png, DIR/fit_timeseries.csv; several: DIR/trials.csv, "
        "DIR/trials.png and each trial's files under DIR/<trial>/.",
    )
    p.add_argument("--data", nargs="+", required=True, metavar="FILE",
                   help="the recordings (globs taken): .csv (a time column and columns named "
                   "with units), OpenSim .mot/.sto, or .c3d (a force platform's Fz)")
    p.add_argument("--output", default=PLATE_OUTPUT,
                   help="the model's time-series column fitted, e.g. toe_reaction_force_N, "
                   "tendon_force_N, body_height_m")
    _add_fit_options(p, FitOptions)
    add_run_options(p, engine="mujoco", pivot=True, window=False, scenario=None,
                    param_means="--range")
    p.add_argument("--out", type=Path, required=True, help="folder for the fit's files")
    add_flag(p, "--force", "replace an earlier fit in --out")
    _names(p, {"ranges": "--range", "data": "--data", "output": "--output",
               "time_zero_s": "--time-zero", "start": "--start"})
    p.set_defaults(handler=cmd_fit)


def add_estimate_parser(subparsers: Any) -> None:
    """Add the ``estimate`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "estimate",
        help="the tendon force a force-plate trace implies: ankle pivot against toe pivot",
        description="Read the toe force R(t) of a recording and give the Achilles tendon force "
        "under the ankle-pivot reading (R l1/(l2 - l1), and R (l2 - l1)/l1 with the lever "
        "inverted) over the data's contact and under the toe-pivot model (the tendon force of "
        "the model fitted to R: --fit, or fitted here as fit would), with 95 %% intervals "
        "propagated from the fit; write DIR/estimate.csv, DIR/estimate.json and "
        "DIR/estimate.png.",
    )
    p.add_argument("--data", type=Path, required=True, metavar="FILE", help="the recording")
    _add_fit_options(p, EstimateOptions)
    add_run_options(p, engine="mujoco", window=False, scenario="free", param_means="--range")
    p.add_argument("--out", type=Path, required=True, help="folder for the estimate's files")
    add_flag(p, "--force", "replace an earlier estimate in --out")
    _names(p, {"ranges": "--range", "data": "--data", "fit_dir": "--fit",
               "time_zero_s": "--time-zero", "start": "--start"})
    p.set_defaults(handler=cmd_estimate)


def _spec(args: argparse.Namespace) -> RunSpec:
    """The run the options describe, the scenario left to the fit where not given."""
    choices = run_choices(args)
    for name in ("duration_s", "timestep_s"):
        choices.pop(name, None)
    if args.timestep is not None:
        choices["timestep_s"] = args.timestep
    scenario = choices.pop("scenario")
    from mtc_mujoco.studies.fit.fitting import fit_spec

    return fit_spec(scenario, args.output, choices) if scenario is None else \
        RunSpec.of(scenario, **choices)


def cmd_fit(args: argparse.Namespace) -> int:
    """``fit``: fit the --range fields to --data; print the table, write --out; 0, or 1 for an
    inadequate fit under --strict."""
    from mtc_mujoco.studies.fit import outputs
    from mtc_mujoco.studies.fit.result import format_fit

    options = options_from_args(args, FitOptions, start=parse_starts(args.start))
    spec, ranges = _spec(args), args.ranges or None
    if len(args.data) > 1 or any(c in str(args.data[0]) for c in "*?["):
        frame = outputs.fit_trials(args.data, args.output, ranges, spec, options, out=args.out,
                                   force=args.force)
        print(frame.to_string(index=False, max_colwidth=24))
        print("wrote " + ", ".join(str(args.out / n) for n in outputs.TRIAL_FILES))
        bad = frame.loc[~frame["adequate"].astype(bool), "trial"].tolist()
        if bad:
            print(f"mtc-mujoco: warning: the model does not reproduce {', '.join(bad)} to "
                  "their noise (residual_rms_over_noise)", file=sys.stderr)
        return 0
    result = outputs.fit(args.data[0], args.output, ranges, spec, options.replace(strict=False),
                         out=args.out, force=args.force)
    print(format_fit(result))
    print("wrote " + ", ".join(str(args.out / n) for n in outputs.FIT_FILES))
    if not result.adequate and not options.strict:
        print(f"mtc-mujoco: warning: {result.verdict.line()}", file=sys.stderr)
    outputs.check_strict(options, [result])
    return 0


def _options_without_fit(args: argparse.Namespace) -> list[str]:
    """The options given that only a fit made here reads."""
    pairs = (("--range", args.ranges), ("--start", args.start), ("--window", args.window_s),
             ("--set", args.fixed), ("--muscle", args.muscle), ("--tendon", args.tendon),
             ("--counter-movement", args.counter_movement), ("--timestep", args.timestep),
             ("--bootstrap", args.bootstrap), ("--engines", args.engines))
    return [flag for flag, value in pairs if value]


def cmd_estimate(args: argparse.Namespace) -> int:
    """``estimate``: the ankle-pivot and toe-pivot tendon forces of --data; returns 0."""
    from mtc_mujoco.studies.fit.estimate import format_estimate
    from mtc_mujoco.studies.fit.outputs import estimate

    args.output = PLATE_OUTPUT
    options = options_from_args(args, EstimateOptions, start=parse_starts(args.start))
    spec = None
    if options.fit_dir is not None:
        given = _options_without_fit(args)
        if given:
            raise ArgumentError(f"{given[0]} applies without --fit (the fit folder holds the "
                                "model)")
    else:
        spec = _spec(args)
    result = estimate(args.data, spec, options, args.ranges or None, out=args.out,
                      force=args.force)
    print(format_estimate(result))
    names = ["estimate.csv", "estimate.json", "estimate.png"]
    if options.fit_dir is None:
        names += ["fit.json", "fit.png", "fit_timeseries.csv"]
    print("wrote " + ", ".join(str(args.out / n) for n in names), file=sys.stdout)
    return 0
