"""The ``jump-metrics`` subcommand: a force-plate jump read as jump-analysis tools read it.

Its rules are `core.jump_options.JumpOptions`' fields (one option each, help and default from
the field); the reading and the metrics are `core.jump_metrics.jump_metrics`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.run_args import (
    add_data_options,
    add_flag,
    add_options_fields,
    options_from_args,
)
from mtc_mujoco.core.jump_options import JumpOptions

OUTPUT = "jump_metrics.json"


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
    add_data_options(p, time_zero=False)
    add_options_fields(p, JumpOptions)
    p.add_argument("--out", type=Path, default=None, help=f"folder for {OUTPUT}")
    add_flag(p, "--force", f"replace an earlier {OUTPUT} in --out")
    p.set_defaults(handler=cmd_jump_metrics, option_names={
        **p.get_default("option_names"), "data": "--data", "column": "--column"})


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
