"""Subcommands of the studies layer that run on the sweep machinery (sweep, sensitivity) and the
speed figures (bench); the step studies are in `steps_commands`.

Each command's study options are built from its options class (`cli.grammar.add_options`), so
a default lives in the class alone. The study modules that run anything are imported inside the
handlers: they import mujoco, which reads MUJOCO_GL at that import, and building the parser
must not; the options modules import nothing heavy.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.grammar import add_options, comma_separated, options_from_args
from mtc_mujoco.cli.run_args import (
    add_allow_long,
    add_flag,
    add_grammar,
    add_run_options,
    long_running,
    spec_from_args,
)
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.bench.options import BenchOptions
from mtc_mujoco.studies.sensitivity.options import SensitivityOptions
from mtc_mujoco.studies.sweep.options import SweepOptions

Subparsers = Any  # argparse's _SubParsersAction (private)


def _names(p: argparse.ArgumentParser, extra: dict[str, str]) -> None:
    """More API names -> this command's options, for its messages (`main.option_names`)."""
    p.set_defaults(option_names={**(p.get_default("option_names") or {}), **extra})


def _stderr(command: str) -> Any:
    """A callback printing a study's estimate line to stderr, prefixed by the command."""
    return lambda line: print(f"{command}: {line}", file=sys.stderr)


def add_sweep_parser(subparsers: Subparsers) -> None:
    """Add the ``sweep`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "sweep",
        help="run the grid of some Parameters fields; one CSV row per variant, resumable",
        description="Run every combination of the --grid values (Cartesian product) and write "
        "DIR/sweep.csv (one row per variant) and DIR/sweep_<output>.png. Rows already in the "
        "CSV are not rerun.",
    )
    add_run_options(p, engine="mujoco", param_means="--grid")
    add_grammar(p, "--grid", "grid")
    add_options(p, SweepOptions)
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        help="folder for the sweep (sweep.sqlite, its export sweep.csv, sweep.json, plots)",
    )
    add_allow_long(p, "a sweep")
    add_options(p, RunSpec, fields=("backend",))
    p.set_defaults(handler=cmd_sweep)
    _names(p, {"specs": "--grid"})


def cmd_sweep(args: argparse.Namespace) -> int:
    """``sweep``: run the ``--grid`` into a resumable CSV and plots.

    Returns 0, or 1 when some variant failed."""
    from mtc_mujoco.studies.sweep import run as sweep

    specs = [sweep.parse_param_spec(text) for text in args.grid]
    report = sweep.run_sweep(spec_from_args(args), specs=specs, out=args.out,
                             options=options_from_args(args, SweepOptions),
                             allow_long=args.allow_long, on_estimate=_stderr("sweep"))
    print(
        f"{report.total} variants: {report.ran} run, {report.skipped} already in "
        f"{report.csv_path}, {report.failed} failed"
    )
    for note in report.notes:
        logging.getLogger(__name__).warning(note)
    for path in report.plots:
        print(f"wrote {path}")
    return 1 if report.failed else 0


def add_sensitivity_parser(subparsers: Subparsers) -> None:
    """Add the ``sensitivity`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "sensitivity",
        help="global sensitivity analysis (SALib Sobol' or Morris) over Parameters ranges",
        description="Draw SALib's sample of the --range ranges, run every point through the sweep "
        "machinery (DIR/sweep.csv, resumable, all cores) and write DIR/sensitivity.csv and "
        "DIR/sensitivity.png.",
    )
    add_run_options(p, engine="mujoco", window=False, param_means="--range")
    p.add_argument("--timestep", type=float, default=None,
                   help="seconds (default the engine's step; each point runs its own pi/omega)")
    add_grammar(p, "--range", "ranges")
    add_options(p, SensitivityOptions, parse={"outputs": comma_separated})
    p.add_argument("--out", type=Path, required=True, help="folder for the tables and chart")
    add_allow_long(p, "a study")
    add_flag(p, "--force", "overwrite an existing sensitivity.csv and sensitivity.png (the "
             "sweep CSV is resumed)")
    p.set_defaults(handler=cmd_sensitivity)
    _names(p, {"ranges": "--range"})


def cmd_sensitivity(args: argparse.Namespace) -> int:
    """``sensitivity``: SALib Sobol' or Morris indices over the ``--range`` ranges; returns 0."""
    from mtc_mujoco.studies.sensitivity import analysis as sensitivity

    ranges = [sensitivity.parse_range(text) for text in args.ranges]
    report = sensitivity.run_sensitivity(
        spec_from_args(args), ranges=ranges, out=args.out,
        options=options_from_args(args, SensitivityOptions), allow_long=args.allow_long,
        on_estimate=_stderr("sensitivity"), force=args.force,
    )
    print(sensitivity.format_rows(report.rows))
    print(
        f"{report.runs} sample points, {report.distinct} distinct: {report.ran} run now, "
        f"{report.distinct - report.ran} already in the sweep CSV"
    )
    print(f"wrote {report.csv_path} and {report.plot_path}")
    return 0


def add_bench_parser(subparsers: Subparsers) -> None:
    """Add the ``bench`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "bench",
        help="speed: a MuJoCo run and sweeps against bare mj_step, 10,000 variants, Sobol', the "
        "bond graph against hand-written code, the optimal jump's collocation"
    )
    add_options(p, BenchOptions)
    long_running(p)
    p.set_defaults(handler=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    """``bench``: print the speed figures (ratios within one process); returns 0."""
    from mtc_mujoco.studies.bench.backends import backend_bench_count, print_backend_bench
    from mtc_mujoco.studies.bench.suite import format_bench, run_bench

    options = options_from_args(args, BenchOptions)
    print(format_bench(run_bench(options)))
    # (f) the same paper sweep on every backend available here (C MuJoCo; MuJoCo Warp on the
    # CPU or a GPU when installed; its first call compiles kernels, ~1 min on 2 cores)
    count = backend_bench_count(options.quick)
    print(f"(f) {count} paper variants on each available backend")
    print_backend_bench(count=count)
    from mtc_mujoco.studies.optimal.study import bench_lines

    print("\n".join(bench_lines()))
    return 0
