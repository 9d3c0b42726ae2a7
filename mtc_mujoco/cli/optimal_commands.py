"""The ``optimize`` subcommand: the optimal free jump with the Hill muscle from quiet standing
(a global search, then CasADi + IPOPT; or OpenSim Moco; or the excitation that tracks a
recording). Its options are built from `OptimalOptions`' fields (help: the field's text,
default: the field's)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.run_args import add_flag, add_grammar, add_preset, refuse_param
from mtc_mujoco.core.choices import TENDON_LAWS


class _Replaced(argparse.Action):
    """An option that is not ``optimize``'s: refused in one line naming the one meant."""

    def __init__(self, option_strings: list[str], dest: str, meant: str,
                 **kwargs: Any) -> None:
        self.meant = meant
        # a value is taken and ignored (nargs "?"): the option is refused, not a flag
        super().__init__(option_strings, dest, nargs="?", help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        parser.exit(2, f"mtc-mujoco: error: {option_string} is not an option; use "
                    f"{self.meant}\n")


def _add_option_fields(parser: argparse.ArgumentParser) -> None:
    """One option per `OptimalOptions` field: its flag (``--field-name`` unless the field
    names one), type and default from the field; a field's choices are its metavar, checked
    by `OptimalOptions` (a refusal in one line)."""
    from mtc_mujoco.studies.optimal.options import OptimalOptions

    for f in dataclasses.fields(OptimalOptions):
        meta = f.metadata
        if not meta.get("cli", True):
            continue
        flag = meta.get("flag") or "--" + f.name.replace("_", "-")
        kind = str(f.type)
        if kind.startswith("bool"):
            add_flag(parser, flag, meta["doc"], default=f.default)  # type: ignore[arg-type]
            continue
        convert = (Path if "Path" in kind else int if kind.startswith("int")
                   else float if "float" in kind else str)
        choices = meta.get("choices")
        metavar = "{" + ",".join(choices) + "}" if choices else meta.get("metavar")
        parser.add_argument(flag, dest=f.name, default=f.default, type=convert,
                            metavar=metavar, help=meta["doc"])


def add_optimize_parser(subparsers: Any) -> None:
    """Add the ``optimize`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "optimize",
        help="the excitation that maximises the free jump with the Hill muscle from quiet "
        "standing (a global search of forward runs, then direct collocation with CasADi + "
        "IPOPT), certified against its search and replayed through the engines",
    )
    _add_option_fields(p)
    p.add_argument("--allow-counter-movement", action=_Replaced,
                   meant="--problem counter-movement (or squat, any-path): the path from "
                   "quiet standing", dest="refused_allow_counter_movement")
    p.add_argument("--tendon", choices=TENDON_LAWS, default=None,
                   help="tendon law (default quadratic, k2 calibrated on 2600 N at 25.8 mm)")
    add_preset(p)
    add_grammar(p, "--set", "fixed")
    refuse_param(p, "--set")
    p.add_argument("--out", type=Path, required=True,
                   help="folder for optimal.json, optimal_timeseries.csv, optimal.png, "
                   "optimal.mp4")
    add_flag(p, "--force", "overwrite an earlier optimize's files")
    p.set_defaults(handler=cmd_optimize, option_names={"tendon_law": "--tendon", "fixed": "--set",
                                                       "target_jump_height_m":
                                                       "--target-jump-height"})


def options_from_args(args: argparse.Namespace) -> Any:
    """The `OptimalOptions` the command's options give (--track makes the goal "track")."""
    from mtc_mujoco.core.errors import ArgumentError
    from mtc_mujoco.studies.optimal.options import OptimalOptions

    values = {name: getattr(args, name) for name in OptimalOptions.field_names()
              if hasattr(args, name)}
    if values.get("track") is not None:
        if values["goal"] != OptimalOptions.default("goal"):
            raise ArgumentError("--track fits the excitation to the recording; drop --goal")
        values["goal"] = "track"
    return OptimalOptions(**values)


def cmd_optimize(args: argparse.Namespace) -> int:
    """``optimize``: search, solve, check, write; print the optimum and its certificate."""
    from mtc_mujoco.cli.run_args import preset_choice, run_overrides
    from mtc_mujoco.outputs.study_clips import optimize

    options = options_from_args(args)
    fixed = run_overrides(args)
    result = optimize(args.out, options, params=preset_choice(args, fixed).get("params"),
                      fixed=fixed, force=args.force)
    _print_result(result)
    print(f"wrote {args.out}")
    return 0


def _print_result(result: Any) -> None:
    """The optimum, the solver's statistics, the certificate, the replays."""
    j, s = result.jump, result.jump.solver_stats
    print(f"{j.problem}, goal {j.goal} = {j.goal_value:.6g}: take-off "
          f"{j.takeoff_time_s * 1e3:.2f} ms ({j.takeoff_reason}), rise "
          f"{j.body_rise_peak_m * 1e3:.2f} mm, flight {j.jump_height_m * 1e3:.3f} mm, least "
          f"toe reaction {j.least_toe_reaction_N:.1f} N")
    print(f"{s.nlp_solver} {s.status}: {s.iterations} iterations, {s.wall_time_s:.2f} s, "
          f"constraint violation {s.constraint_violation:.2g}")
    c = result.certificate
    if c is None:
        return
    print(f"search ({c.search_engine}): {c.search_feasible_runs} of {c.search_runs} runs keep "
          f"the rule, best {c.best_search_value:.6g} ({c.best_search_start})")
    print(f"starts: {c.starts_converged} of {c.starts_tried} converged, {c.starts_at_best} at "
          "the best within 0.1 %")
    if c.mesh_check is not None:
        m = c.mesh_check
        print(f"mesh check: {m.coarse_mesh_intervals} intervals give {m.coarse_goal_value:.6g}, "
              f"a change of {m.relative_change * 100:.3f} %")
    for r in c.replays:
        if r.failure is not None:
            print(f"replay {r.replay_engine}: refused: {r.failure}")
            continue
        rule = "kept" if r.path_rule_holds else "broken"
        print(f"replay {r.replay_engine}: rise {_percent(r.body_rise_peak_m_relative)}, flight "
              f"{_percent(r.jump_height_m_relative)}, rule {rule}")


def _percent(relative: float | None) -> str:
    return "-" if relative is None else f"{relative * 100:+.3f} %"
