"""The optimal jump's files: `optimize` solves the problem (`studies.optimal`), replays the
optimal activation through the forward engines and writes one output set.

Files (`OPTIMAL_FILES`): optimal.json (the summary, the solver's statistics, the mesh check and
the replays), optimal_timeseries.csv (the collocation nodes), optimal.png (excitation and
activation, tendon and fibre forces, tendon elongation and fibre length, body height and
speed). Nothing is written unless IPOPT converged on both meshes.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.studies import optimal

OPTIMAL_FILES = ["optimal.json", "optimal_timeseries.csv", "optimal.png"]
CSV_COLUMNS = ("time_s", "excitation", "activation", "foot_angle_rad", "foot_rate_rad_per_s",
               "body_height_m", "body_velocity_m_per_s", "fibre_length_m",
               "fibre_velocity_m_per_s", "contractile_force_N", "tendon_elongation_m",
               "tendon_force_N", "toe_reaction_force_N")


def optimize(out: str | Path | None = None, goal: str = "jump_height", curves: str = "mujoco",
             mesh: int = 100, force: bool = False, replay: bool = True,
             params: Parameters | None = None,
             target_jump_height_m: float | None = None,
             max_iterations: int = optimal.IPOPT_MAX_ITERATIONS,
             allow_counter_movement: bool = False) -> dict[str, Any]:
    """Solve the optimal free jump with the Hill muscle and write its files to ``out``.

    goal: `studies.optimal.GOALS`; curves: the Hill curve set (mujoco, degroote2016); mesh:
    trapezoidal intervals (>= `studies.optimal.MIN_MESH`; the mesh check solves mesh // 2 too);
    replay: the optimal activation through the bond graph and, for MuJoCo's curves, MuJoCo
    (`studies.optimal.replay`); params: the model (default the package's, muscle hill);
    target_jump_height_m: goal effort's flight height [m]; max_iterations: IPOPT's limit per
    solve; allow_counter_movement: the plate may turn below its start angle (down to -pi/4)
    before it pushes. Returns the summary optimal.json
    holds. Raises ArgumentError for a bad problem, RunFailure when IPOPT does not converge
    (then nothing is written)."""
    base = params or Parameters(muscle_model="hill")
    params = replace(base, muscle_model="hill", hill_curves=curves)
    optimal.check_problem(params, goal, mesh, target_jump_height_m)
    outputs = OutputSet(Path(out), OPTIMAL_FILES, force, owner="optimize") if out else None
    options = {"target_jump_height_m": target_jump_height_m, "max_iterations": max_iterations,
               "allow_counter_movement": allow_counter_movement}
    jump = optimal.solve(params, goal, mesh, **options)
    summary = dict(jump.summary, allow_counter_movement=allow_counter_movement)
    summary["mesh_check"] = optimal.mesh_check(params, goal, mesh, jump, **options)
    summary["maximal_excitation"] = optimal.maximal_excitation_summary(params)
    if replay:
        summary["replay"] = {engine: optimal.replay(params, jump, engine)
                             for engine in optimal.replay_engines(params)}
    if outputs is not None:
        with outputs as staging:
            (staging / "optimal.json").write_text(json.dumps(_clean(summary), indent=2) + "\n")
            _write_csv(staging / "optimal_timeseries.csv", jump.timeseries)
            write_figure(staging / "optimal.png", jump)
    return summary


def _clean(value: Any) -> Any:
    """JSON values: floats that are not finite become null (never NaN written as valid)."""
    if isinstance(value, dict):
        return {key: _clean(item) for key, item in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _write_csv(path: Path, ts: dict) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(CSV_COLUMNS)
        for k in range(len(ts["time_s"])):
            writer.writerow([f"{float(ts[name][k]):.10g}" for name in CSV_COLUMNS])


def write_figure(path: Path, jump: optimal.OptimalJump) -> None:
    """Four panels of the optimal jump against time (module docstring) as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ts = jump.timeseries
    t_ms = ts["time_s"] * 1e3
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    panels = (
        (axes[0, 0], (("excitation", "excitation u", 1.0), ("activation", "activation a", 1.0)),
         "dimensionless"),
        (axes[0, 1], (("tendon_force_N", "tendon force", 1.0),
                      ("contractile_force_N", "contractile (fibre) force", 1.0)), "force [N]"),
        (axes[1, 0], (("tendon_elongation_m", "tendon elongation", 1e3),
                      ("fibre_length_m", "fibre length", 1e3)), "length [mm]"),
        (axes[1, 1], (("body_height_m", "body height [m]", 1.0),
                      ("body_velocity_m_per_s", "body speed [m/s]", 1.0)), "m, m/s"),
    )
    for ax, lines, label in panels:
        for column, name, scale in lines:
            ax.plot(t_ms, ts[column] * scale, label=name)
        ax.set_ylabel(label)
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [ms]")
    s = jump.summary
    fig.suptitle(f"optimal jump ({s['goal']}, {s['hill_curves']} curves): take-off "
                 f"{s['takeoff_time_s'] * 1e3:.1f} ms, flight {s['jump_height_m'] * 1e3:.2f} mm")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
