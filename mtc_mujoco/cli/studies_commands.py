"""Subcommands of the studies layer: sweep, bench, integrator-study.

Each module of the studies layer is imported inside its handler: they import mujoco, which reads
MUJOCO_GL at that import, and building the parser must not.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

from mtc_mujoco.cli.run_args import (
    add_allow_long,
    add_flag,
    add_grammar,
    add_run_options,
    long_running,
    run_choices,
)
from mtc_mujoco.core.choices import BACKENDS

# The sweep's default plots (also the sweep module's default), named here so the parser needs no
# import of the sweep module.
SWEEP_DEFAULT_PLOTS = ("tendon_force_peak_N", "tendon_elongation_peak_mm")


def add_sweep_parser(subparsers) -> None:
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
    p.add_argument(
        "--threads", type=int, default=None, help="worker processes (default: cores)"
    )
    p.add_argument(
        "--batch",
        type=int,
        default=None,
        help="variants per batch (default: up to 256 for MuJoCo, 16 for the closed form, 1 for "
        "the bond graph and OpenSim, fewer when needed to give each worker about 4 batches); "
        "each finished batch is written to the sweep's database in one transaction",
    )
    p.add_argument(
        "--plot",
        nargs="+",
        action="extend",
        default=None,
        metavar="COLUMN",
        help=f"outputs to plot, repeatable (default {' '.join(SWEEP_DEFAULT_PLOTS)})",
    )
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        help="folder for the sweep (sweep.sqlite, its export sweep.csv, sweep.json, plots)",
    )
    add_allow_long(p, "a sweep")
    _add_dask_option(p)
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="cpu",
        help="cpu (C MuJoCo, default) or warp (MuJoCo Warp: the batch as one launch on a GPU, or "
        "on the CPU; float32; pip install 'mtc_mujoco[warp]')",
    )
    p.set_defaults(handler=cmd_sweep, option_names={**p.get_default("option_names"),
                                                    "specs": "--grid", "plots": "--plot"})


def _add_dask_option(p) -> None:
    p.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS|local[:N]",
        help="run the batches as tasks on a dask.distributed scheduler (tcp://host:port), or on "
        "a LocalCluster of N worker processes (pip install 'mtc_mujoco[dask]')",
    )


def cmd_sweep(args) -> int:
    """``sweep``: run the ``--grid`` into a resumable CSV and plots.

    Returns 0, or 1 when some variant failed."""
    from mtc_mujoco.studies.sweep import run as sweep

    specs = [sweep.parse_param_spec(text) for text in args.grid]
    choices = run_choices(args)
    choices.pop("pivot")  # a sweep turns the plate about the toe

    def announce(plans) -> None:  # the estimate, from the sweep's own plans, before any work
        print(_sweep_time_line(args, plans), file=sys.stderr)

    report = sweep.run_sweep(
        specs=specs,
        out=args.out,
        threads=args.threads,
        batch=args.batch,
        plots=args.plot or list(SWEEP_DEFAULT_PLOTS),
        dask=args.dask,
        backend=args.backend,
        announce=announce,
        **choices,
    )
    print(
        f"{report.total} variants: {report.ran} run, {report.skipped} already in "
        f"{report.csv_path}, {report.failed} failed"
    )
    for note in report.notes:
        logging.getLogger(__name__).warning(note)
    for path in report.plots:
        print(f"wrote {path}")
    return 1 if report.failed else 0


def _sweep_time_line(args, plans) -> str:
    """The sweep's estimated time from its variants' plans, stated before it starts; above half
    an hour --allow-long is needed (refused before any work)."""
    import os

    from mtc_mujoco.core.run_options import check_sweep_time
    from mtc_mujoco.engines.registry import estimate_plans_s

    threads = args.threads or os.cpu_count() or 1
    estimate = estimate_plans_s(plans, max(1, threads))
    return "sweep: " + check_sweep_time(estimate, len(plans), args.allow_long)


def add_bench_parser(subparsers) -> None:
    """Add the ``bench`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "bench",
        help="speed: a MuJoCo run and sweeps against bare mj_step, 10,000 variants, Sobol', the "
        "bond graph against hand-written code, the optimal jump's collocation"
    )
    p.add_argument("--repeats", type=int, default=5, help="best of this many runs (default 5)")
    p.add_argument("--threads", type=int, default=None, help="sweep threads (default: cores)")
    add_flag(p, "--quick",
             "smaller sweeps (1,000 paper and 200 free variants, Sobol' N = 64), no 10,000 grid")
    long_running(p)
    p.set_defaults(handler=cmd_bench)


def cmd_bench(args) -> int:
    """``bench``: print the speed figures (ratios within one process); returns 0."""
    from mtc_mujoco.studies.bench.suite import format_bench, run_bench

    if args.threads is not None:
        from mtc_mujoco.studies.sweep.workers import check_workers

        check_workers("threads", args.threads)
    print(format_bench(run_bench(args.repeats, args.threads, args.quick)))
    from mtc_mujoco.studies.bench.backends import print_backend_bench

    # (f) the same paper sweep on every backend available here (C MuJoCo; MuJoCo Warp on the
    # CPU or a GPU when installed; its first call compiles kernels, ~1 min on 2 cores)
    print(f"(f) {64 if args.quick else 256} paper variants on each available backend")
    print_backend_bench(count=64 if args.quick else 256)
    from mtc_mujoco.studies.optimal.study import bench_lines

    print("\n".join(bench_lines(args.quick)))
    return 0


def add_integrator_study_parser(subparsers) -> None:
    """Add the ``integrator-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "integrator-study",
        help="MuJoCo timesteps x integrators: cost against deviation from the bond graph",
    )
    p.add_argument(
        "--timesteps",
        default="0.001,0.0008,0.0005,0.0002,0.0001",
        help="comma-separated steps in seconds",
    )
    p.add_argument(
        "--integrators",
        default="euler,implicitfast,rk4",
        help="comma-separated: euler,implicitfast,rk4",
    )
    p.add_argument("--repeats", type=int, default=3, help="best of this many timed runs")
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder for the plot")
    add_allow_long(p, "a study")
    long_running(p)
    p.set_defaults(handler=cmd_integrator_study)


def cmd_integrator_study(args) -> int:
    """``integrator-study``: print cost against deviation per step [s] and integrator; returns 0."""
    from mtc_mujoco.studies.steps import integrator as study
    from mtc_mujoco.studies.steps.timestep import parse_timesteps

    steps = parse_timesteps(args.timesteps)
    integrators = [s.strip() for s in args.integrators.split(",") if s.strip()]
    study.check_plot_folder(args.out)
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.studies.steps.estimates import (
        check_study_time,
        integrator_study_s,
        study_memory_bytes,
    )

    estimate, runs = integrator_study_s(steps, integrators, args.repeats)
    fewer = "give fewer --timesteps, --integrators or --repeats"
    memory = study_memory_bytes(Parameters(paper_junction_mass_kg=study.STUDIED_BEAD_KG), steps)
    line = check_study_time(estimate, runs, args.allow_long, fewer, memory)
    logging.getLogger("mtc_mujoco.cli").info("integrator-study: %s", line)
    rows = study.run_integrator_study(steps, integrators, args.repeats)
    print(study.format_table(rows))
    print(f"wrote {study.write_plot(rows, args.out)}")
    return 0


def add_sensitivity_parser(subparsers) -> None:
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
    p.add_argument("--method", default="sobol", help="sobol (default) or morris")
    add_grammar(p, "--range", "ranges")
    p.add_argument(
        "--samples",
        type=int,
        default=64,
        help="N: Sobol' base samples, a power of two (N (2D + 2) runs), or Morris "
        "trajectories (N (D + 1) runs); default 64",
    )
    p.add_argument(
        "--outputs",
        default=None,
        metavar="KEY,...",
        help="summary keys to analyse (default: paper tendon_force_peak_N, "
        "tendon_elongation_peak_mm, tendon_energy_stored_J; free jump_height_m, "
        "tendon_force_peak_N, takeoff_velocity_m_per_s)",
    )
    p.add_argument("--seed", type=int, default=0, help="SALib's sampling and bootstrap seed")
    p.add_argument("--threads", type=int, default=None, help="workers (default: cores)")
    p.add_argument("--batch", type=int, default=None, help="variants per batch")
    p.add_argument("--out", type=Path, required=True, help="folder for the tables and chart")
    add_allow_long(p, "a study")
    add_flag(p, "--force", "overwrite an existing sensitivity.csv and sensitivity.png (the "
             "sweep CSV is resumed)")
    _add_dask_option(p)
    p.set_defaults(handler=cmd_sensitivity, option_names={**p.get_default("option_names"),
                                                          "ranges": "--range"})


def cmd_sensitivity(args) -> int:
    """``sensitivity``: SALib Sobol' or Morris indices over the ``--range`` ranges; returns 0."""
    from mtc_mujoco.studies.sensitivity import analysis as sensitivity

    ranges = [sensitivity.parse_range(text) for text in args.ranges]
    outputs = None
    if args.outputs is not None:
        outputs = [key.strip() for key in args.outputs.split(",") if key.strip()]
    choices = run_choices(args)
    for name in ("duration_s", "pivot"):  # each point runs its own pi/omega, about the toe
        choices.pop(name)
    report = sensitivity.run_sensitivity(
        method=args.method,
        ranges=ranges,
        samples=args.samples,
        outputs=outputs,
        out=args.out,
        threads=args.threads,
        batch=args.batch,
        seed=args.seed,
        dask=args.dask,
        allow_long=args.allow_long,
        on_estimate=lambda line: print(f"sensitivity: {line}", file=sys.stderr),
        force=args.force,
        **choices,
    )
    print(sensitivity.format_rows(report.rows))
    print(
        f"{report.runs} sample points, {report.distinct} distinct: {report.ran} run now, "
        f"{report.distinct - report.ran} already in the sweep CSV"
    )
    print(f"wrote {report.csv_path} and {report.plot_path}")
    return 0


def add_bead_study_parser(subparsers) -> None:
    """Add the ``bead-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "bead-study",
        help="MuJoCo junction-bead mass against step: steps per run and the held tolerances",
    )
    long_running(p)
    p.set_defaults(handler=cmd_bead_study)


def cmd_bead_study(args) -> int:
    """``bead-study``: print the junction-bead mass [kg] against step [s] table; returns 0."""
    from mtc_mujoco.studies.steps import bead as bead_study

    rows = bead_study.run_bead_study()
    print(bead_study.format_bead_study(rows))
    for scenario in ("paper", "free"):
        for label, margin in (("cheapest passing", 1.0), ("recommended", bead_study.MARGIN)):
            best = bead_study.cheapest_passing(rows, scenario, margin)
            if best is None:
                print(f"{scenario}: {label}: none")
            else:
                print(
                    f"{scenario}: {label} (every held deviation <= {margin:g} of its tolerance):"
                    f" {best.bead_kg:g} kg at {best.timestep_s * 1e3:g} ms ({best.steps} steps)"
                )
    return 0


def add_hill_step_study_parser(subparsers) -> None:
    """Add the ``hill-step-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "hill-step-study",
        help="the Hill muscle's MuJoCo step: the junction bead hung from the world or the "
        "tibia, qDeriv and the step study against the Hill bond graph",
    )
    p.add_argument("--timesteps", default="0.0008,0.0002,0.000025",
                   help="comma-separated steps in seconds")
    long_running(p)
    p.set_defaults(handler=cmd_hill_step_study)


def cmd_hill_step_study(args) -> int:
    """``hill-step-study``: print the root-cause probe and the step-study tables; returns 0."""
    from mtc_mujoco.studies.steps import hill_steps
    from mtc_mujoco.studies.steps.timestep import parse_timesteps

    steps = parse_timesteps(args.timesteps)
    hill_steps.check_step_study(steps)  # before the probe's runs
    print(hill_steps.format_root_cause(hill_steps.root_cause()))
    print()
    print(hill_steps.format_step_study(hill_steps.run_step_study(steps=steps)))
    return 0
