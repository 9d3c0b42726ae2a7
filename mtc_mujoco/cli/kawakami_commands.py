"""The ``kawakami`` subcommand: Kawakami et al. (2002)'s protocol on the named parameter sets,
beside the measured values; kawakami.json and kawakami.png. Its options are built from
`KawakamiOptions`' fields; the study is imported inside the handler (it imports mujoco)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mtc_mujoco.cli.grammar import add_options, options_from_args
from mtc_mujoco.cli.run_args import add_flag
from mtc_mujoco.studies.kawakami.options import KawakamiOptions


def add_kawakami_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``kawakami`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "kawakami",
        help="Kawakami et al. (2002)'s protocol (NoCM, CM) per preset beside the measured "
        "3081 +- 667 N and about 30 mm, with the model's band from the in-vivo sources",
        description="Run the protocol (the sledge's load at 40 % of the model's maximal force "
        "at the foot, maximal effort without and with a counter-movement) on each --preset, "
        "print the peaks beside the measured values and write DIR/kawakami.json and "
        "DIR/kawakami.png.",
    )
    add_options(p, KawakamiOptions)
    p.add_argument("--out", type=Path, default=Path("."),
                   help="folder for kawakami.json and kawakami.png (default: the current one)")
    add_flag(p, "--force", "overwrite an earlier kawakami's files in --out")
    p.set_defaults(handler=cmd_kawakami, option_names={"preset": "--preset"})


def cmd_kawakami(args: argparse.Namespace) -> int:
    """``kawakami``: run the study, print its table, write its files; returns 0."""
    from mtc_mujoco.core.validation import failures_at_run_time
    from mtc_mujoco.studies.kawakami import files
    from mtc_mujoco.studies.kawakami.study import check_options, run_study

    options = check_options(options_from_args(args, KawakamiOptions))
    outputs = files.declare(args.out, args.force)  # checked before any run
    study = run_study(options, progress=not args.quiet)
    print(files.format_table(study))
    with failures_at_run_time():
        paths = files.write_files(study, outputs)
    print("wrote " + ", ".join(str(p) for p in paths))
    print(f"kawakami: {study.wall_time_s:.1f} s", file=sys.stderr)
    return 0
