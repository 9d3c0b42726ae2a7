"""The `mtc-mujoco` command line.

Exit codes: 0 success, 1 failure at run time (a diverged run, a failed comparison, no usable
GL for a renderer), 2 usage errors (bad option or parameter). Errors are one line; --debug shows
the traceback. Results go to stdout; progress bars (tqdm) and log lines to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import signal
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

from mtc_mujoco.cli import (
    fit_commands,
    jump_commands,
    kawakami_commands,
    optimal_commands,
    outputs_commands,
    steps_commands,
    studies_commands,
)
from mtc_mujoco.cli.failures import error_report, route_warnings
from mtc_mujoco.cli.run_args import (
    Parser,
    add_flag,
    add_jobs,
    add_run_options,
    long_running,
    plan_from_args,
    spec_from_args,
)
from mtc_mujoco.core import progress
from mtc_mujoco.core.choices import MUSCLE_MODELS, PIVOTS, SCENARIOS, TENDON_LAWS
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import check_output_file
from mtc_mujoco.core.reference import PAPER_VALUES
from mtc_mujoco.core.schema import table_keys
from mtc_mujoco.core.transactions import OutputSet, Terminated
from mtc_mujoco.core.validation import failures_at_run_time

Subparsers = Any  # argparse's _SubParsersAction (private)
Handler = Callable[[argparse.Namespace], int]  # a subcommand's handler: its exit status

# Subcommands of the studies and outputs layers, registered in this order after main's own;
# each parser names its handler (``set_defaults(handler=...)``), the one dispatch of `main`.
# None of their modules may import mujoco at import time (MUJOCO_GL is read at that import).
EXTENSIONS: tuple[Callable[[Subparsers], object], ...] = (
    outputs_commands.add_render_parsers,
    outputs_commands.add_view_parser,
    outputs_commands.add_figures_parser,
    outputs_commands.add_report_parser,
    studies_commands.add_sweep_parser,
    studies_commands.add_bench_parser,
    steps_commands.add_integrator_study_parser,
    studies_commands.add_sensitivity_parser,
    steps_commands.add_bead_study_parser,
    fit_commands.add_fit_parser,
    fit_commands.add_estimate_parser,
    jump_commands.add_jump_metrics_parser,
    steps_commands.add_hill_step_study_parser,
    optimal_commands.add_optimize_parser,
    kawakami_commands.add_kawakami_parser,
)


class UsageError(ArgumentError):
    """Bad input from the user (exit 2)."""


class VersionAction(argparse.Action):
    """``--version``: print the installed version and exit, the version read only then
    (importlib.metadata costs more to import than the rest of the parser)."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS,
                 default: Any = argparse.SUPPRESS,
                 help: str = "show the program's version number and exit") -> None:
        super().__init__(option_strings, dest, nargs=0, default=default, help=help)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        """Print ``mtc-mujoco <version>`` to stdout and exit 0."""
        from mtc_mujoco.core.provenance import package_version

        print(f"{parser.prog} {package_version()}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The ``mtc-mujoco`` argument parser with every subcommand (does not import mujoco)."""
    parser = Parser(
        prog="mtc-mujoco",
        description="Bond-graph and MuJoCo reproduction of the toe-pivot muscle-tendon jump model.",
    )
    add_flag(parser, "--debug", "show tracebacks")
    parser.add_argument("--version", action=VersionAction)
    add_flag(parser, "--quiet", "no progress and no log lines, only results")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    _add_run_parsers(sub)
    _add_study_parsers(sub)
    for add_parser in EXTENSIONS:
        add_parser(sub)
    return parser


def _add_run_parsers(sub: Subparsers) -> None:
    """The subcommands that run one scenario: simulate, export-osim, compare."""
    p = sub.add_parser("simulate", help="run one engine, print its peaks, write its results")
    add_run_options(p, engine="bondgraph", pivot=True)
    p.add_argument("--out", type=Path, default=None, help="folder for summary.json, timeseries.csv")
    p.add_argument(
        "--format",
        choices=("csv", "sto", "both"),
        default=None,
        help="time-series files in --out: timeseries.csv; OpenSim's timeseries.sto, "
        "coordinates.mot (degrees) and the force plate as grf.mot with external_loads.xml; or "
        "both (default)",
    )
    add_flag(p, "--force", "overwrite existing results in --out")
    p.set_defaults(handler=cmd_simulate)

    p = sub.add_parser(
        "export-osim", help="write the OpenSim model (.osim) of a scenario, ready to run"
    )
    add_run_options(p, window=False)
    p.add_argument("--out", type=Path, required=True, help="the .osim file to write")
    add_flag(p, "--force", "overwrite an existing --out")
    p.set_defaults(handler=cmd_export_osim)

    p = sub.add_parser("compare", help="run the engines side by side; exit 1 on a deviation")
    add_run_options(p, window=False)
    p.add_argument("--timestep", type=float, default=None,
                   help="MuJoCo's step in seconds (default its own); the others sample on it")
    long_running(p)
    p.set_defaults(handler=cmd_compare)


def _add_study_parsers(sub: Subparsers) -> None:
    """graph, timestep-study and reproduce."""
    p = sub.add_parser(
        "graph", help="print a bond graph's bonds, causality and state equations"
    )
    p.add_argument("--scenario", choices=SCENARIOS, default="paper",
                   help="paper: the paper's graphs (Fig. 12, 6-7); free: the free graph")
    p.add_argument("--pivot", choices=PIVOTS, default="toe", help="paper graphs: the pivot")
    p.add_argument("--tendon", choices=TENDON_LAWS, default=None,
                   help="tendon law (default quadratic)")
    p.add_argument("--muscle", choices=MUSCLE_MODELS, default="eq1", help="muscle model")
    add_flag(p, "--latex", "also print the symbolic state equations in LaTeX")
    p.set_defaults(handler=cmd_graph)

    steps_commands.add_timestep_study_parser(sub)

    p = sub.add_parser("reproduce", help="the main job: every engine and reading, with a table")
    p.add_argument("--out", type=Path, default=Path("renders"))
    add_flag(p, "--force", "overwrite existing results in --out")
    add_jobs(p)
    long_running(p)
    p.set_defaults(handler=cmd_reproduce)


def cmd_simulate(args: argparse.Namespace) -> int:
    """``simulate``: run one engine and scenario, write its files, print the summary; returns 0."""
    from mtc_mujoco.core.results import FORMATS, result_files
    from mtc_mujoco.core.run_options import NOTE_RUN_ESTIMATE_S, format_seconds
    from mtc_mujoco.engines.registry import estimate_plans_s
    from mtc_mujoco.engines.simulate import run_plan

    formats = FORMATS[args.format or "both"]
    if args.out is not None:  # checked before the run; replaces an earlier run's files only
        files = result_files(formats, table=args.drive is not None)
        outputs = OutputSet(args.out, files, args.force, owner="simulate")
    elif args.force or args.format:
        option = "--force" if args.force else "--format"
        raise UsageError(f"{option} applies with --out (it names the files written there)")
    plan = plan_from_args(args)
    estimate = estimate_plans_s([plan])
    if estimate > NOTE_RUN_ESTIMATE_S:  # a long run says so before it starts
        print(f"estimated {format_seconds(estimate)} for this run", file=sys.stderr)
    result = run_plan(plan)
    print(format_summary(result.summary))
    if args.out is not None:
        with failures_at_run_time(), outputs as staging:  # a failure here: exit 1
            for name, text in result.files(formats).items():
                (staging / name).write_text(text, encoding="utf-8")
        out = Path(args.out)
        print("wrote " + ", ".join(str(out / name) for name in files))
    return 0


def cmd_export_osim(args: argparse.Namespace) -> int:
    """``export-osim``: write the model as an OpenSim .osim file; returns 0."""
    path = check_output_file(args.out, (".osim",), args.force)
    outputs = OutputSet(path.parent, [path.name], args.force)
    plan = plan_from_args(args, engine="opensim")
    from mtc_mujoco.engines.opensim.export import export_osim

    if plan.scenario == "free":
        print("finding take-off with the OpenSim engine ...", file=sys.stderr)
    with outputs as staging:
        _, takeoff_s = export_osim(plan, staging / path.name)
    controller = ("Hill muscle's activation" if plan.params.muscle_model == "hill"
                  else "drive table's" if plan.drive.is_table else "Eq. 1")
    valid = "" if takeoff_s is None else f"; it is valid up to take-off at t = {takeoff_s:.4f} s"
    print(
        f"wrote {path} ({plan.scenario} scenario{valid}): open it in the OpenSim GUI with File > "
        f"Open Model and run Tools > Forward Dynamics (the {controller} controller and the "
        "start are inside)"
    )
    return 0


def format_summary(summary: dict[str, Any]) -> str:
    """A run's summary dict as printable text: a title line, then one line per quantity."""
    title = (
        f"{summary['engine']} engine, {summary['scenario']} scenario, {summary['pivot']} "
        f"pivot, {summary['tendon_law']} tendon, dt = {summary['timestep_s']:g} s"
    )
    if summary.get("parameters", {}).get("muscle_model") == "hill":
        title += ", Hill muscle"
    lines = [title, f"{'quantity':32} {'value':>12} {'paper':>8} {'experiment':>12}"]
    for key in table_keys():
        if summary.get(key.name) is None:
            continue
        paper, experiment = PAPER_VALUES.get(key.name, ("", ""))
        value = key.fmt.format(summary[key.name])
        lines.append(f"{key.label:32} {value:>12} {paper!s:>8} {experiment:>12}")
    return "\n".join(lines)


def cmd_compare(args: argparse.Namespace) -> int:
    """``compare``: run every engine on a scenario and print the deviation table; returns 0 or 1."""
    from mtc_mujoco.studies.compare.engines import compare, format_rows

    comparison = compare(spec_from_args(args, engine="mujoco"))
    rows = comparison.rows
    print(format_rows(rows))
    if comparison.skipped:
        print(comparison.skipped)
    failed = [r for r in rows if not r.passed]
    if failed:
        print(f"{len(failed)} output(s) outside tolerance", file=sys.stderr)
        return 1
    reported = sum(r.tolerance == float("inf") for r in rows)
    note = f" ({reported} more reported, not held)" if reported else ""
    print(f"all {len(rows) - reported} held outputs within tolerance{note}")
    return 0


def cmd_graph(args: argparse.Namespace) -> int:
    """``graph``: print a bond graph's bonds, causality and symbolic equations; returns 0."""
    from mtc_mujoco.engines.graphs.describe import describe_graphs

    if args.scenario == "free" and args.pivot != "toe":
        raise UsageError("the free graph turns the plate about the toe; use --pivot toe")
    print(describe_graphs(args.scenario, args.pivot, args.tendon or "quadratic", args.muscle,
                          args.latex))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    """``reproduce``: the main job (every run, figure, clip, report) into ``--out``; exit status."""
    from mtc_mujoco.outputs.reproduce import reproduce

    return reproduce(args.out, force=args.force, jobs=args.jobs)


def draws(args: argparse.Namespace) -> str | None:
    """What the command draws with: "offscreen" (render, report with a clip, reproduce),
    "window" (view), or None."""
    if args.command == "view":
        return "window"
    if args.command in ("render", "reproduce") or (
        args.command == "report" and getattr(args, "clip", True)
    ):
        return "offscreen"
    return None  # render-bench sets MUJOCO_GL itself in each benchmark's own process


def settle_gl(args: argparse.Namespace) -> None:
    """Decide MUJOCO_GL before anything imports mujoco (it is read, and checked, at that import).

    A command that draws nothing unsets an unusable value, since nothing will draw; a renderer
    refuses it in one line naming MUJOCO_GL and the package to install (exit 1) and picks a
    headless backend; the viewer needs GLFW and a display.
    """
    from mtc_mujoco.outputs import gl

    kind = draws(args)
    if kind is None:
        gl.settle_for_non_drawing()
    elif kind == "offscreen":
        gl.choose_gl_backend()
    else:  # the display is checked once the run's options are (`viewer.view_plan`)
        from mtc_mujoco.outputs.viewer import prepare_view_gl

        prepare_view_gl()


def _quiet_mujoco_warnings() -> None:
    """MuJoCo's warnings go to the package's logger, not MUJOCO_LOG.TXT (`quiet`; every module
    that uses mujoco imports it from there). Called after `settle_gl`, so this first import of
    mujoco sees the settled MUJOCO_GL."""
    from mtc_mujoco.engines.mujoco import quiet  # noqa: F401 - installs the handler


class _StderrHandler(logging.StreamHandler):
    """Writes to whatever sys.stderr is at the time (a notebook or a test may replace it)."""

    @property
    def stream(self) -> TextIO:
        return sys.stderr

    @stream.setter
    def stream(self, value: TextIO) -> None:
        pass


def _setup_logging(quiet: bool, debug: bool = False) -> logging.Logger:
    """Log lines (what is not a result) of the package to stderr, as plain messages; with
    `debug` also its debug lines (the libraries' warnings among them)."""
    logger = logging.getLogger("mtc_mujoco")
    if not any(isinstance(h, _StderrHandler) for h in logger.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("%(message)s"))
        logger.addHandler(handler)
    logger.setLevel(logging.DEBUG if debug else logging.WARNING if quiet else logging.INFO)
    return logger


def option_string(action: argparse.Action) -> str:
    """The option that names ``action`` in a message: a flag's positive ``--name``, else the
    longest spelling (``--timestep``, not ``-t``)."""
    if isinstance(action, argparse.BooleanOptionalAction):
        return action.option_strings[0]
    return max(action.option_strings, key=len)


def option_names(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, str]:
    """Argument names of the Python API -> this command's options (duration_s -> --duration),
    so that a refusal names only the options the command has."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    names: dict[str, str] = {}
    for action in sub.choices[args.command]._actions:
        if action.option_strings:
            names[action.dest] = names[f"{action.dest}_s"] = option_string(action)
    if "fixed" in names:  # the fields --counter-movement sets are given as --set NAME=VALUE
        from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START

        names |= {name: f"--set {name}" for name in COUNTER_MOVEMENT_START}
    return names | getattr(args, "option_names", {})


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``mtc-mujoco``: parse ``argv`` and run its handler.

    Returns the exit status: 0, 2 for bad usage, 1 for a run-time failure."""
    parser = build_parser()
    args = parser.parse_args(argv)  # --help and --version end here, before any heavy import
    handler: Handler = args.handler
    logger = _setup_logging(args.quiet, args.debug)
    progress.set_quiet(args.quiet)
    try:
        # log lines above the bars; a long command is a stage from its start (on a terminal:
        # a status line, erased when it ends, so a refusal stays one line)
        with warnings.catch_warnings(), progress.redirect_logging(logger), (
                progress.stage(args.command, line=False)
                if getattr(args, "long_running", False) else contextlib.nullcontext()):
            route_warnings()  # a library's warnings: one debug line each (`failures`)
            settle_gl(args)
            _quiet_mujoco_warnings()
            return handler(args)
    except BrokenPipeError:
        # The reader of stdout left (`mtc-mujoco graph | head`): end quietly, and keep Python
        # from reporting the failed flush of stdout at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except Terminated:
        print(
            "mtc-mujoco: terminated (SIGTERM); no file was half-written: each output set is the "
            "earlier one or the new one",
            file=sys.stderr,
        )
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        # Every command's outputs are one set, staged and swapped in whole (`OutputSet`); a
        # sweep keeps whole rows. So say exactly that.
        print(
            "mtc-mujoco: interrupted; no file was half-written: each output set is the earlier "
            "one or the new one (a sweep keeps its whole rows)",
            file=sys.stderr,
        )
        return 130
    except Exception as error:  # one line, not a traceback, unless --debug
        if args.debug:
            raise
        # Bad input exits 2, a failure at run time 1 (writing included: OSError, a refused
        # result); an exception no one wrote for the user is wrapped (`failures.error_report`).
        code, line = error_report(error, option_names(parser, args), args.command)
        print(f"mtc-mujoco: error: {line}", file=sys.stderr)
        return code


if __name__ == "__main__":
    sys.exit(main())
