"""Subcommands of the step studies: timestep-study, integrator-study, bead-study and
hill-step-study. Each command's options are built from its study's options class
(`cli.grammar.add_options`); the study modules, which import mujoco, are imported inside the
handlers."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.grammar import add_options, comma_separated, options_from_args
from mtc_mujoco.cli.run_args import add_allow_long
from mtc_mujoco.studies.steps.options import (
    HillStepStudyOptions,
    IntegratorStudyOptions,
    TimestepStudyOptions,
    parse_timesteps,
)

Subparsers = Any  # argparse's _SubParsersAction (private)
STEPS = {"timesteps": parse_timesteps}


def add_timestep_study_parser(subparsers: Subparsers) -> None:
    """Add the ``timestep-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser("timestep-study", help="MuJoCo step size against the bond graph")
    add_options(p, TimestepStudyOptions, parse=STEPS)
    add_allow_long(p, "a study")
    p.set_defaults(handler=cmd_timestep_study)


def cmd_timestep_study(args: argparse.Namespace) -> int:
    """``timestep-study``: MuJoCo's deviation from the bond graph per step [s]; 1 if none passes."""
    from mtc_mujoco.studies.steps.estimates import check_study_time, timestep_study_s
    from mtc_mujoco.studies.steps.timestep import format_study, run_study

    options = options_from_args(args, TimestepStudyOptions)
    estimate, runs = timestep_study_s(options.timesteps)
    line = check_study_time(estimate, runs, args.allow_long, "give fewer or larger --timesteps")
    print(f"timestep-study: {line}", file=sys.stderr)
    rows, chosen = run_study(options)
    print(format_study(rows, chosen))
    return 0 if chosen is not None else 1


def add_integrator_study_parser(subparsers: Subparsers) -> None:
    """Add the ``integrator-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "integrator-study",
        help="MuJoCo timesteps x integrators: cost against deviation from the bond graph",
    )
    add_options(p, IntegratorStudyOptions, parse={**STEPS, "integrators": comma_separated})
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder for the plot")
    add_allow_long(p, "a study")
    p.set_defaults(handler=cmd_integrator_study)


def cmd_integrator_study(args: argparse.Namespace) -> int:
    """``integrator-study``: print cost against deviation per step [s] and integrator; returns 0."""
    from mtc_mujoco.studies.steps import integrator as study
    from mtc_mujoco.studies.steps.estimates import check_study_time, integrator_study_s

    options = options_from_args(args, IntegratorStudyOptions)
    study.check_plot_folder(args.out)
    estimate, runs = integrator_study_s(options.timesteps, options.integrators, options.repeats)
    fewer = "give fewer --timesteps, --integrators or --repeats"
    line = check_study_time(estimate, runs, args.allow_long, fewer)
    print(f"integrator-study: {line}", file=sys.stderr)
    rows = study.run_integrator_study(options)
    print(study.format_table(rows))
    print(f"wrote {study.write_plot(rows, args.out)}")
    return 0


def add_bead_study_parser(subparsers: Subparsers) -> None:
    """Add the ``bead-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "bead-study",
        help="MuJoCo junction-bead mass against step: steps per run and the held tolerances",
    )
    p.set_defaults(handler=cmd_bead_study)


def cmd_bead_study(args: argparse.Namespace) -> int:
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


def add_hill_step_study_parser(subparsers: Subparsers) -> None:
    """Add the ``hill-step-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "hill-step-study",
        help="the Hill muscle's MuJoCo step: the junction bead hung from the world or the "
        "tibia, qDeriv and the step study against the Hill bond graph",
    )
    add_options(p, HillStepStudyOptions, parse=STEPS)
    p.set_defaults(handler=cmd_hill_step_study)


def cmd_hill_step_study(args: argparse.Namespace) -> int:
    """``hill-step-study``: print the root-cause probe and the step-study tables; returns 0."""
    from mtc_mujoco.studies.steps import hill_steps

    options = options_from_args(args, HillStepStudyOptions)
    hill_steps.check_step_study(options.timesteps)  # before the probe's runs
    print(hill_steps.format_root_cause(hill_steps.root_cause()))
    print()
    print(hill_steps.format_step_study(hill_steps.run_step_study(options)))
    return 0
