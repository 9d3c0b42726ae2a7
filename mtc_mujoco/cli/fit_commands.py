"""Subcommands that start from a measurement: fit (parameters to a trace) and estimate (the
tendon force a force-plate trace implies under the ankle pivot and the toe pivot).

The studies and their writers are imported inside the handlers (building the parser imports
nothing heavy).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.run_args import add_flag, add_grammar, add_run_options, run_choices
from mtc_mujoco.core.errors import ArgumentError


def _add_data_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", type=Path, required=True,
                   help="the recording: .csv (time_s and columns named with units), OpenSim "
                   ".mot/.sto, or .c3d (a force platform's Fz)")
    p.add_argument("--column", default=None,
                   help="the column to read (CSV, .mot/.sto; default the only value column, or "
                   "the one *_vy force of a .mot)")
    p.add_argument("--platform", type=int, default=1, help="C3D: the force platform, from 1")
    p.add_argument("--lowpass-hz", type=float, default=None,
                   help="zero-lag low-pass cut-off in Hz (4th-order Butterworth, forwards and "
                   "backwards; default none)")
    add_flag(p, "--flip-sign",
             "multiply the force by -1 (a plate that reports the force on itself)")
    p.add_argument("--time-zero", type=float, default=None,
                   help="the file's time in s that is the model's t = 0 (earlier samples dropped)")


def _add_fit_options(p: argparse.ArgumentParser, required: bool) -> None:
    add_grammar(p, "--range", "ranges", required=required)
    p.add_argument("--start", action="append", default=[], metavar="NAME=VALUE",
                   help="a fitted field's start, inside its range (default the base value "
                   "where inside, else the middle)")
    p.add_argument("--window", default=None, metavar="START:END",
                   help="the data's span fitted, in s (default all of it)")
    p.add_argument("--starts", type=int, default=16,
                   help="Latin-hypercube points of the global pass (0: the start alone)")
    p.add_argument("--seed", type=int, default=0, help="the global pass's seed")
    p.add_argument("--max-evaluations", type=int, default=100,
                   help="residual evaluations per local fit before it counts as not converged")
    p.add_argument("--timestep", type=float, default=None,
                   help="seconds (default the engine's step)")


def _names(p: argparse.ArgumentParser, extra: dict[str, str]) -> None:
    p.set_defaults(option_names={**p.get_default("option_names"), **extra})


def add_fit_parser(subparsers: Any) -> None:
    """Add the ``fit`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "fit",
        help="fit Parameters fields to a measured trace (least squares, with 95 %% intervals)",
        description="Fit the --range fields so that the engine's --output column matches the "
        "recording at its own times, over --window; write DIR/fit.json (values, standard "
        "errors, 95 % intervals, correlation), DIR/fit.png and DIR/fit_timeseries.csv.",
    )
    _add_data_options(p)
    p.add_argument("--output", required=True,
                   help="the model's time-series column fitted, e.g. toe_reaction_force_N, "
                   "tendon_force_N, body_height_m")
    p.add_argument("--weights", default=None, metavar="COLUMN",
                   help="a column of the data file with each sample's weight (>= 0; 1/sigma)")
    _add_fit_options(p, required=True)
    add_run_options(p, engine="mujoco", pivot=True, window=False, param_means="--range")
    p.add_argument("--out", type=Path, required=True, help="folder for the fit's files")
    add_flag(p, "--force", "replace an earlier fit in --out")
    _names(p, {"ranges": "--range", "data": "--data", "output": "--output"})
    p.set_defaults(handler=cmd_fit)


def add_estimate_parser(subparsers: Any) -> None:
    """Add the ``estimate`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "estimate",
        help="the tendon force a force-plate trace implies: ankle pivot against toe pivot",
        description="Read the toe force R(t) of a recording and give the Achilles tendon force "
        "under the ankle-pivot reading (R l1/(l2 - l1), and R (l2 - l1)/l1 with the lever "
        "inverted) and under the toe-pivot model (the tendon force of the model fitted to R: "
        "--fit, or fitted here over Eq. 1's three constants); write DIR/estimate.csv, "
        "DIR/estimate.json and DIR/estimate.png.",
    )
    _add_data_options(p)
    p.add_argument("--fit", type=Path, default=None, dest="fit_dir", metavar="FIT_DIR",
                   help="a folder written by fit: its model gives the toe-pivot tendon force")
    _add_fit_options(p, required=False)
    add_run_options(p, engine="mujoco", window=False, scenario="free", param_means="--range")
    p.add_argument("--out", type=Path, required=True, help="folder for the estimate's files")
    add_flag(p, "--force", "replace an earlier estimate in --out")
    _names(p, {"ranges": "--range", "data": "--data", "fit_dir": "--fit"})
    p.set_defaults(handler=cmd_estimate)


def parse_window(text: str | None) -> tuple[float, float] | None:
    """``START:END`` in seconds."""
    if text is None:
        return None
    parts = text.split(":")
    try:
        start, end = (float(v) for v in parts)
    except ValueError:
        raise ArgumentError(f"--window {text!r} must be START:END in seconds, e.g. 0:0.3") from None
    return start, end


def parse_starts(texts: list[str]) -> dict[str, float]:
    """``NAME=VALUE`` starts."""
    out = {}
    for text in texts:
        name, sep, raw = text.partition("=")
        try:
            value = float(raw)
        except ValueError:
            value = None
        if not sep or not name.strip() or value is None:
            raise ArgumentError(f"--start {text!r} must be NAME=VALUE, e.g. force_amplitude_N=1000")
        if name.strip() in out:
            raise ArgumentError(f"--start {name.strip()} is given twice")
        out[name.strip()] = value
    return out


def _data_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    return {"column": args.column, "platform": args.platform, "lowpass_hz": args.lowpass_hz,
            "flip_sign": args.flip_sign, "time_zero_s": args.time_zero}


def _fit_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    return {"start": parse_starts(args.start), "window_s": parse_window(args.window),
            "starts": args.starts, "seed": args.seed}


def cmd_fit(args: argparse.Namespace) -> int:
    """``fit``: fit the --range fields to --data; print the table, write --out; returns 0."""
    from mtc_mujoco.studies.fit.fitting import format_fit
    from mtc_mujoco.studies.fit.outputs import fit

    choices = run_choices(args)
    choices.pop("duration_s")
    result = fit(args.data, args.output, args.ranges, weights=args.weights, out=args.out,
                 force=args.force, max_evaluations=args.max_evaluations, **_data_kwargs(args),
                 **_fit_kwargs(args), **choices)
    print(format_fit(result))
    print("wrote " + ", ".join(str(args.out / n) for n in ("fit.json", "fit.png",
                                                             "fit_timeseries.csv")))
    return 0


def _options_without_fit(args: argparse.Namespace) -> list[str]:
    """The options given that only a fit made here reads."""
    pairs = (("--range", args.ranges), ("--start", args.start), ("--window", args.window),
             ("--set", args.fixed), ("--muscle", args.muscle), ("--tendon", args.tendon),
             ("--counter-movement", args.counter_movement), ("--timestep", args.timestep))
    return [flag for flag, value in pairs if value]


def cmd_estimate(args: argparse.Namespace) -> int:
    """``estimate``: the ankle-pivot and toe-pivot tendon forces of --data; returns 0."""
    from mtc_mujoco.studies.fit.estimate import format_estimate
    from mtc_mujoco.studies.fit.outputs import estimate

    choices = run_choices(args)
    for name in ("duration_s", "pivot"):
        choices.pop(name)
    if args.fit_dir is not None:
        given = _options_without_fit(args)
        if given:
            raise ArgumentError(
                f"{given[0]} applies without --fit (the fit folder holds the model)"
            )
        choices = {}
    result = estimate(args.data, fit_dir=args.fit_dir, ranges=args.ranges or None,
                      out=args.out, force=args.force, max_evaluations=args.max_evaluations,
                      **_data_kwargs(args), **(_fit_kwargs(args) if args.fit_dir is None else {}),
                      **choices)
    print(format_estimate(result))
    names = ["estimate.csv", "estimate.json", "estimate.png"]
    if args.fit_dir is None:
        names += ["fit.json", "fit.png", "fit_timeseries.csv"]
    print("wrote " + ", ".join(str(args.out / n) for n in names), file=sys.stdout)
    return 0
