"""The ``optimize`` subcommand: the optimal free jump with the Hill muscle (CasADi + IPOPT, or
OpenSim Moco)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from mtc_mujoco.cli.run_args import add_flag, add_grammar, add_preset, refuse_param
from mtc_mujoco.core.choices import HILL_CURVES, TENDON_LAWS


def add_optimize_parser(subparsers: Any) -> None:
    """Add the ``optimize`` subcommand to ``subparsers``."""
    from mtc_mujoco.studies.optimal.choices import GOALS, MAX_MESH, MIN_MESH, SOLVERS

    p = subparsers.add_parser(
        "optimize",
        help="the excitation that maximises the free jump with the Hill muscle (direct "
        "collocation, CasADi + IPOPT), replayed through the bond graph and MuJoCo",
    )
    p.add_argument("--goal", choices=GOALS, default="jump_height",
                   help="jump_height: maximal rise in contact plus flight; takeoff_speed: "
                   "maximal body speed at the plantar-flexion limit, the toe load checked "
                   "afterwards (the problem Moco states too); effort: minimal integral of u^2 "
                   "for --target-jump-height")
    p.add_argument("--target-jump-height", type=float, default=None, metavar="M",
                   help="goal effort: the flight v^2/(2 g) to reach [m] (default half the "
                   "maximal-effort run's)")
    p.add_argument("--curves", choices=HILL_CURVES, default="mujoco",
                   help="the Hill muscle's curves")
    p.add_argument("--mesh", type=int, default=100,
                   help=f"mesh intervals, {MIN_MESH} to {MAX_MESH} (the mesh check solves half as "
                   "many too)")
    add_flag(p, "--allow-counter-movement", "let the plate turn below its start angle (down to "
             "-pi/4) before it pushes (default: never below the start)")
    p.add_argument("--solver", choices=SOLVERS, default="own",
                   help="own: trapezoidal collocation, CasADi + IPOPT; moco: OpenSim Moco on "
                   "the exported model (goal takeoff_speed, curves degroote2016)")
    p.add_argument("--tendon", choices=TENDON_LAWS, default=None,
                   help="tendon law (default quadratic, k2 calibrated on 2600 N at 25.8 mm)")
    add_preset(p)
    add_grammar(p, "--set", "fixed")
    refuse_param(p, "--set")
    add_flag(p, "--replay", "the replays of the optimal activation in the bond graph and MuJoCo",
             default=True)
    add_flag(p, "--clip", "optimal.mp4, MuJoCo's replay as a clip (default: written for MuJoCo's "
             "curves and the own solver)", default=None)
    p.add_argument("--out", type=Path, required=True,
                   help="folder for optimal.json, optimal_timeseries.csv, optimal.png, "
                   "optimal.mp4")
    add_flag(p, "--force", "overwrite an earlier optimize's files")
    p.set_defaults(handler=cmd_optimize,
                   option_names={"tendon_law": "--tendon", "fixed": "--set",
                                 "target_jump_height_m": "--target-jump-height"})


def cmd_optimize(args: argparse.Namespace) -> int:
    """``optimize``: solve, check, write; print the goal, mesh check and replays; returns 0."""
    from mtc_mujoco.cli.run_args import preset_choice, run_overrides
    from mtc_mujoco.outputs.study_clips import optimize

    overrides = run_overrides(args)
    s = optimize(args.out, goal=args.goal, curves=args.curves, mesh=args.mesh, force=args.force,
                 replay=args.replay, params=preset_choice(args, overrides).get("params"),
                 target_jump_height_m=args.target_jump_height,
                 allow_counter_movement=args.allow_counter_movement, solver=args.solver,
                 clip=args.clip, **overrides)
    _print_summary(s)
    print(f"wrote {args.out}")
    return 0


def _print_summary(s: dict[str, Any]) -> None:
    """The goal, the solver's statistics, the mesh check, the bound and the replays."""
    solver = s["solver"]
    print(f"goal {s['goal']} = {s['goal_value']:.6g}: take-off {s['takeoff_time_s'] * 1e3:.2f} ms, "
          f"flight {s['jump_height_m'] * 1e3:.3f} mm, rise {s['body_rise_peak_m'] * 1e3:.2f} mm, "
          f"least toe reaction {s['least_toe_reaction_N']:.1f} N")
    print(f"{solver['solver']} {solver['status']}: {solver['iterations']} iterations, "
          f"{solver['wall_time_s']:.2f} s, constraint violation "
          f"{solver['constraint_violation']:.2g}")
    for start in solver.get("starts", []):
        done = (f"goal {start['goal_value']:.6g}, {start['iterations']} iterations"
                if start["converged"] else "did not converge")
        print(f"  start {start['start']}: {done}")
    check = s.get("mesh_check")
    if check:
        print(f"mesh check: {check['coarse_mesh_intervals']} intervals give "
              f"{check['coarse_goal_value']:.6g}, a change of "
              f"{check['relative_change'] * 100:.3f} %")
    bound = s.get("maximal_excitation")
    if bound:
        print(f"maximal constant excitation: flight {bound['jump_height_m'] * 1e3:.3f} mm, "
              f"rise {bound['body_rise_peak_m'] * 1e3:.2f} mm")
    for engine, r in s.get("replay", {}).items():
        print(f"replay {engine}: take-off {r['takeoff_time_s'] * 1e3:.2f} ms "
              f"({r['takeoff_time_s_relative'] * 100:+.2f} %), flight "
              f"{r['jump_height_m'] * 1e3:.3f} mm ({r['jump_height_m_relative'] * 100:+.2f} %), "
              f"rise ({r['body_rise_peak_m_relative'] * 100:+.2f} %)")
