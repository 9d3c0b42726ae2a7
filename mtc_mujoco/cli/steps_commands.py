"""Subcommands of the step studies: timestep-study, integrator-study, bead-study and
hill-step-study. Each command's options are built from its study's options class
(`cli.grammar.add_options`); the study modules, which import mujoco, are imported inside the
handlers."""

from __future__ import annotations

import argparse
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mtc_mujoco.cli.grammar import add_options, comma_separated, options_from_args
from mtc_mujoco.cli.run_args import add_allow_long, long_running
from mtc_mujoco.studies.steps.options import (
    HillStepStudyOptions,
    IntegratorStudyOptions,
    TimestepStudyOptions,
    parse_timesteps,
)

if TYPE_CHECKING:
    from mtc_mujoco.core.parameters import Parameters

Subparsers = Any  # argparse's _SubParsersAction (private)
STEPS = {"timesteps": parse_timesteps}
_log = logging.getLogger("mtc_mujoco.cli")


def add_timestep_study_parser(subparsers: Subparsers) -> None:
    """Add the ``timestep-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser("timestep-study", help="MuJoCo step size against the bond graph")
    add_options(p, TimestepStudyOptions, parse=STEPS)
    add_allow_long(p, "a study")
    long_running(p)
    p.set_defaults(handler=cmd_timestep_study)


def cmd_timestep_study(args: argparse.Namespace) -> int:
    """``timestep-study``: MuJoCo's deviation from the bond graph per step [s]; 1 if none passes."""
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.studies.steps.estimates import timestep_study_s
    from mtc_mujoco.studies.steps.timestep import STUDIED_BEAD, format_study, run_study

    options = options_from_args(args, TimestepStudyOptions)
    _check_time(args, timestep_study_s(options.timesteps), Parameters().replace(**STUDIED_BEAD),
                options.timesteps, "give fewer or larger --timesteps")
    rows, chosen = run_study(options)
    print(format_study(rows, chosen))
    return 0 if chosen is not None else 1


def _check_time(args: argparse.Namespace, estimate: tuple[float, int], params: Parameters,
                timesteps: Sequence[float], fewer: str) -> None:
    """A step study's estimated time and memory (``estimate``: seconds and runs; the finest of
    ``timesteps`` on ``params``), refused above the limits unless --allow-long, else logged."""
    from mtc_mujoco.studies.steps.estimates import check_study_time, study_memory_bytes

    memory = study_memory_bytes(params, timesteps)
    line = check_study_time(*estimate, args.allow_long, fewer, memory)
    _log.info("%s: %s", args.command, line)


def add_integrator_study_parser(subparsers: Subparsers) -> None:
    """Add the ``integrator-study`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "integrator-study",
        help="MuJoCo timesteps x integrators: cost against deviation from the bond graph",
    )
    add_options(p, IntegratorStudyOptions, parse={**STEPS, "integrators": comma_separated})
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder for the plot")
    add_allow_long(p, "a study")
    long_running(p)
    p.set_defaults(handler=cmd_integrator_study)


def cmd_integrator_study(args: argparse.Namespace) -> int:
    """``integrator-study``: print cost against deviation per step [s] and integrator; returns 0."""
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.studies.steps import integrator as study
    from mtc_mujoco.studies.steps.estimates import integrator_study_s

    options = options_from_args(args, IntegratorStudyOptions)
    study.check_plot_folder(args.out)
    _check_time(args, integrator_study_s(options.timesteps, options.integrators, options.repeats),
                Parameters(paper_junction_mass_kg=study.STUDIED_BEAD_KG), options.timesteps,
                "give fewer --timesteps, --integrators or --repeats")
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
    long_running(p)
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
    long_running(p)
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
