"""The ``jump-metrics`` subcommand: a force-plate jump read as jump-analysis tools read it.

Its rules are `core.jump_options.JumpOptions`' fields (one option each, help and default from
the field); the reading and the metrics are `core.jump_metrics.jump_metrics`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.grammar import add_options, options_from_args
from mtc_mujoco.cli.run_args import add_flag
from mtc_mujoco.core.jump_options import JumpOptions

OUTPUT = "jump_metrics.json"


def _add_reading_options(p: argparse.ArgumentParser) -> None:
    """The options that read a recording (`core.measurement_readers.read_measurement`)."""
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


def add_jump_metrics_parser(subparsers: Any) -> None:
    """Add the ``jump-metrics`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "jump-metrics",
        help="a force-plate jump's events and metrics (body weight, onset, take-off, jump "
        "height, peak force, RFD, peak power)",
        description="Read a vertical force trace, find its quiet stance, movement onset, "
        "take-off and landing, and print the jump's metrics; with --out, write "
        f"DIR/{OUTPUT}.",
    )
    _add_reading_options(p)
    add_options(p, JumpOptions)
    p.add_argument("--out", type=Path, default=None, help=f"folder for {OUTPUT}")
    add_flag(p, "--force", f"replace an earlier {OUTPUT} in --out")
    p.set_defaults(handler=cmd_jump_metrics, option_names={
        **(p.get_default("option_names") or {}), "data": "--data", "column": "--column"})


def cmd_jump_metrics(args: argparse.Namespace) -> int:
    """``jump-metrics``: print the metrics of --data; write --out/jump_metrics.json; 0."""
    from mtc_mujoco.core.errors import ArgumentError
    from mtc_mujoco.core.jump_metrics import jump_metrics
    from mtc_mujoco.core.transactions import OutputSet
    from mtc_mujoco.core.validation import failures_at_run_time

    outputs = None
    if args.out is not None:  # checked before the work; nothing written on a refusal
        outputs = OutputSet(args.out, [OUTPUT], args.force, owner="jump-metrics")
    elif args.force:
        raise ArgumentError("--force applies with --out (it names the file written there)")
    options = options_from_args(args, JumpOptions)
    result = jump_metrics(args.data, args.column, options=options, platform=args.platform,
                          flip_sign=args.flip_sign, lowpass_hz=args.lowpass_hz)
    print(result.table())
    if outputs is not None:
        with failures_at_run_time(), outputs as staging:  # a failure here: exit 1
            (staging / OUTPUT).write_text(result.to_json(), encoding="utf-8")
        print(f"wrote {args.out / OUTPUT}")
    return 0
