"""Subcommands of the outputs layer: figures, report, render, render-bench, view (and
reproduce, in `main`). The output modules that import mujoco are imported inside the handlers."""

from __future__ import annotations

import argparse
import logging
import os
import time
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.grammar import add_options, options_from_args
from mtc_mujoco.cli.run_args import (
    add_allow_long,
    add_flag,
    add_jobs,
    add_run_options,
    long_running,
    plan_from_args,
)
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import check_count
from mtc_mujoco.outputs.clip_options import ClipOptions, ViewOptions
from mtc_mujoco.outputs.defaults import BACKENDS

Subparsers = Any  # argparse's _SubParsersAction (private)


def add_figures_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    """Add the ``figures`` subcommand to ``subparsers``; returns its parser."""
    p = subparsers.add_parser(
        "figures", help="the paper's Fig. 8 and 15 rebuilt, and the free and Hill figures"
    )
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder (default renders/)")
    p.add_argument("--dpi", type=float, default=110.0,
                   help="resolution of the PNGs in dots per inch (default 110; 300 for print)")
    p.add_argument("--format", default="png,svg",
                   help="comma-separated formats from png, svg, pdf (default png,svg)")
    add_flag(p, "--force", "overwrite existing figures in --out")
    add_jobs(p)
    long_running(p)
    p.set_defaults(handler=cmd_figures)
    return p


def cmd_figures(args: argparse.Namespace) -> int:
    """``figures``: write the figures into ``--out`` in each ``--format``; returns 0."""
    from mtc_mujoco.outputs.figures import check_figure_options
    from mtc_mujoco.outputs.main_job import write_figures

    formats = [f.strip() for f in args.format.split(",") if f.strip()]
    check_figure_options(args.dpi, formats)  # before any run
    for path in write_figures(args.out, args.dpi, formats, args.force, args.jobs):
        print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")
    return 0


def add_report_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    """Add the ``report`` subcommand to ``subparsers``; returns its parser."""
    p = subparsers.add_parser("report", help="every run, figures, a clip and report.md")
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder (default renders/)")
    p.add_argument("--clip-size", default=None, help="WIDTHxHEIGHT of the clip (default 480x270)")
    p.add_argument("--clip-format", choices=("gif", "mp4"), default=None, help="default gif")
    add_flag(p, "--clip", "the short clip of the free jump", default=True)
    add_flag(p, "--force", "overwrite an existing report")
    add_jobs(p)
    long_running(p)
    p.set_defaults(handler=cmd_report, option_names={"size": "--clip-size"})
    return p


def cmd_report(args: argparse.Namespace) -> int:
    """``report``: every run, the figures, a clip and report.md into ``--out``; returns 0."""
    from mtc_mujoco.outputs.report import DEFAULT_CLIP, write_report

    if not args.clip and (args.clip_size or args.clip_format):
        raise ArgumentError(
            "--clip-size and --clip-format describe the clip; drop them or --no-clip")
    clip = {
        "size": args.clip_size or DEFAULT_CLIP["size"],
        "extension": f".{args.clip_format or 'gif'}",
    }
    report = write_report(args.out, clip=clip, make_clip=args.clip, force=args.force,
                          jobs=args.jobs)
    print(f"report: {os.fspath(report)}")
    return 0


def add_render_parsers(subparsers: Subparsers) -> argparse.ArgumentParser:
    """Add the ``render`` and ``render-bench`` subcommands; returns the ``render`` parser."""
    p = subparsers.add_parser("render", help="render a MuJoCo clip (tendon coloured by force)")
    add_run_options(p)
    add_options(p, ClipOptions, parse={"size": str})
    add_flag(p, "--force", "overwrite an existing clip")
    long_running(p)
    p.set_defaults(handler=cmd_render)

    b = subparsers.add_parser(
        "render-bench",
        help="offscreen frames/s per GL backend, bare and for the whole clip pipeline",
        description="Time the scene's anti-aliased renderer and the whole clip pipeline (tendon "
        "colour, render, overlay, h264 encode) on the same frames of the paper run, per GL "
        "backend in its own process, and print each of the targets (bare >= 15 frames/s "
        "at 640x480; pipeline >= 0.9 x bare) as met or missed, with the load average.",
    )
    b.add_argument(
        "--frames", type=int, default=60, help="frames per measurement, at least 2 (default 60)"
    )
    b.add_argument(
        "--repeats",
        type=int,
        default=3,
        help="alternating bare and pipeline runs; each rate is the best of them (default 3)",
    )
    b.add_argument(
        "--size",
        default="640x480",
        help="WIDTHxHEIGHT of the frames (default 640x480, the size the target is set at)",
    )
    b.add_argument(
        "--backends",
        default=",".join(BACKENDS),
        help=f"comma-separated GL backends (default {','.join(BACKENDS)})",
    )
    add_allow_long(b, "a benchmark")
    long_running(b)
    b.set_defaults(handler=cmd_render_bench)
    return p


def cmd_render(args: argparse.Namespace) -> int:
    """``render``: write a MuJoCo clip with the tendon coloured by its force [N]; returns 0."""
    from mtc_mujoco.outputs.rendering import check_options, render_clip

    plan = plan_from_args(args, engine="mujoco")
    options = options_from_args(args, ClipOptions)
    opts = check_options(args.scenario, options)
    outputs = OutputSet(opts.out.parent, [opts.out.name], getattr(args, "force", False))
    start = time.perf_counter()
    with outputs as staging:
        render_clip(plan=plan, options=options.replace(out=staging / opts.out.name))
    path = opts.out
    print(
        f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB) in {time.perf_counter() - start:.1f} s"
    )
    return 0


def cmd_render_bench(args: argparse.Namespace) -> int:
    """``render-bench``: print frames per second of each backend, bare and for the clip
    pipeline, against the targets; returns 1 if no backend could run."""
    from mtc_mujoco.outputs.render_bench import benchmark_fps, format_bench
    from mtc_mujoco.outputs.rendering import parse_size

    size = parse_size(args.size)
    backends = [b.strip() for b in args.backends.split(",") if b.strip()]
    if not backends:
        raise ArgumentError("--backends is empty; give e.g. --backends egl,osmesa")
    for backend in backends:
        if backend not in BACKENDS:
            raise ArgumentError(
                f"unknown backend {backend!r}; choose from {', '.join(BACKENDS)}")
    check_count("frames", args.frames, 2)
    check_count("repeats", args.repeats, 1)
    from mtc_mujoco.core.run_options import check_command_time
    from mtc_mujoco.studies.steps.estimates import render_bench_s

    estimate = render_bench_s(args.frames, args.repeats, len(backends))
    what = f"{len(backends)} backends x {args.repeats} x {args.frames} frames"
    line = check_command_time(estimate, what, args.allow_long, "give fewer --frames")
    logging.getLogger("mtc_mujoco.cli").info("render-bench: %s", line)
    load_before = os.getloadavg()
    rows = [benchmark_fps(backend, args.frames, size, args.repeats) for backend in backends]
    print(format_bench(rows, load_before, os.getloadavg()))
    return 0 if any("error" not in r for r in rows) else 1


def add_view_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    """Add the ``view`` subcommand to ``subparsers``; returns its parser."""
    p = subparsers.add_parser(
        "view",
        help="watch a scenario live in MuJoCo's viewer (needs a display)",
        description="Run the scenario live in mujoco.viewer under its muscle's drive (Eq. 1's "
        "force or the Hill muscle's activation), slowed down, the Achilles tendon coloured by "
        "its force; the free scenario stops at take-off.",
    )
    add_run_options(p)
    add_options(p, ViewOptions)
    p.set_defaults(handler=cmd_view)
    return p


def cmd_view(args: argparse.Namespace) -> int:
    """``view``: run a scenario live in mujoco.viewer, slowed down; returns 1 if it diverged."""
    from mtc_mujoco.outputs.viewer import check_slowdown, view_plan

    plan = plan_from_args(args, engine="mujoco")
    options = options_from_args(args, ViewOptions)
    check_slowdown(options.slowdown)
    ended = view_plan(plan, options)
    print(
        f"{ended['scenario']} scenario: {ended['reason']} at t = {ended['end_time_s']:.4f} s "
        f"({ended['steps']} steps, {ended['slowdown']:g}x slower than real time)"
    )
    return 0 if ended["reason"] != "diverged" else 1
