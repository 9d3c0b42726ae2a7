"""The report's curve comparison: the Hill muscle with MuJoCo's curves against De Groote's.

The bond graph evaluates both sets (`hill_curves`, `core.muscle_law`), so it runs each scenario
twice with every other choice the same: the paper scenario, the free jump from rest and with the
counter-movement, activation derived from Eq. 1 (for each set the isometric force at the start
length equals F(t), so what differs is the curves alone). The figure draws the two sets; the
table gives each result under both and the change the curve choice makes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.tasks import Task, run_here
from mtc_mujoco.studies.hill.options import HillOptions

# the runs by (scenario, counter-movement, curve set)
CurveRuns = dict[tuple[str, bool, str], Result]

FIGURE_NAME = "hill_curves"
CURVE_SETS = ("mujoco", "degroote2016")
CURVE_LABELS = {"mujoco": "MuJoCo's", "degroote2016": "De Groote's"}
RUNS = (("paper", False), ("free", False), ("free", True))  # (scenario, counter-movement)
RUN_LABELS = {
    ("paper", False): "paper scenario",
    ("free", False): "free, from rest",
    ("free", True): "free, counter-movement",
}


def tasks(options: HillOptions | None = None) -> list[Task]:
    """The bond graph's Hill runs under both curve sets as tasks of the main job;
    "hill.curves" gives {(scenario, cm, curves): Result}."""
    step = (options or HillOptions()).curve_sample_s
    out = [Task(key=f"hill.curves.{scenario}.{cm}.{curves}", call=_run,
                args=(scenario, cm, curves, step), cost_s=4.0,
                label=f"the Hill curves: bond graph, {RUN_LABELS[scenario, cm]}, {curves}")
           for scenario, cm in RUNS for curves in CURVE_SETS]
    return [*out, Task(key="hill.curves", call=_runs, needs=tuple(t.key for t in out),
                       here=True)]


def collect(options: HillOptions | None = None) -> CurveRuns:
    """`tasks`' runs, made in this process."""
    return run_here(tasks(options))["hill.curves"]


def _run(scenario: str, cm: bool, curves: str, step_s: float) -> Result:
    from mtc_mujoco.engines.simulate import simulate

    return simulate(scenario, "bondgraph", timestep_s=step_s, counter_movement=cm,
                    muscle_model="hill", hill_curves=curves)


def _runs(*results: Result) -> CurveRuns:
    keys = [(scenario, cm, curves) for scenario, cm in RUNS for curves in CURVE_SETS]
    return dict(zip(keys, results, strict=True))


def _rise_mm(result: Result) -> float:
    height = result.timeseries["body_height_m"]
    return float(np.max(height) - height[0]) * 1e3


# (label, value of a Result or None where it does not apply, format)
QUANTITIES: tuple[tuple[str, Callable[[Result], float | None], str], ...] = (
    ("peak tendon force [N]", lambda r: r.summary["tendon_force_peak_N"], "{:.1f}"),
    ("its time [s]", lambda r: r.summary["tendon_force_peak_time_s"], "{:.4f}"),
    ("peak tendon elongation [mm]", lambda r: r.summary["tendon_elongation_peak_mm"], "{:.2f}"),
    ("shortest fibre [mm]", lambda r: float(np.min(r.timeseries["fibre_length_m"])) * 1e3,
     "{:.2f}"),
    ("fastest fibre shortening [m/s]",
     lambda r: -float(np.min(r.timeseries["fibre_velocity_m_per_s"])), "{:.4f}"),
    ("peak contractile power [W]",
     lambda r: float(np.max(r.timeseries["contractile_power_W"])), "{:.1f}"),
    ("highest body rise [mm]", lambda r: _rise_mm(r) if r.summary["scenario"] == "free" else None,
     "{:.2f}"),
    ("contractile work [J]", lambda r: r.summary.get("muscle_work_J"), "{:.3f}"),
    ("take-off time [s]", lambda r: r.summary.get("takeoff_time_s"), "{:.4f}"),
)


def table(runs: CurveRuns) -> str:
    """Each result under MuJoCo's and De Groote's curves, and the change, as markdown."""
    lines = [
        "| run | quantity | MuJoCo's curves | De Groote's curves | change |",
        "|---|---|---:|---:|---:|",
    ]
    for scenario, cm in RUNS:
        mj, dg = (runs[scenario, cm, c] for c in CURVE_SETS)
        for label, value, fmt in QUANTITIES:
            a, b = value(mj), value(dg)
            if a is None and b is None:
                continue
            cells = [fmt.format(v) if v is not None else "none" for v in (a, b)]
            if a is None or b is None:
                change = "-"
            elif label.endswith("[s]"):  # a time: the shift, not a ratio
                change = f"{(b - a) * 1e3:+.1f} ms"
            else:
                change = f"{(b - a) / abs(a):+.2%}"
            lines.append(
                f"| {RUN_LABELS[scenario, cm]} | {label} | {cells[0]} | {cells[1]} | {change} |"
            )
    return "\n".join(lines)


def draw(runs: CurveRuns, fig: Any) -> None:
    """The two curve sets (active and passive force-length, force-velocity) and the paper
    scenario's tendon force under each."""
    axes = fig.subplots(2, 2).ravel()
    from mtc_mujoco.core.parameters import Parameters

    params = Parameters(**runs["paper", False, "mujoco"].summary["parameters"])
    mj = muscle_law.HillMuscle(params)
    L = np.linspace(0.4, 1.7, 400)
    V = np.linspace(-1.0, 1.0, 400)
    sets = {
        "mujoco": (
            muscle_law.force_length(L, mj.lmin, mj.lmax),
            muscle_law.passive_force(L, mj.lmax, mj.fpmax),
            muscle_law.force_velocity(V, mj.fvmax),
        ),
        "degroote2016": (
            muscle_law.degroote_force_length(L),
            muscle_law.degroote_passive_force(L, params.hill_passive_strain),
            muscle_law.degroote_force_velocity(V),
        ),
    }
    for curves, style in zip(CURVE_SETS, ("-", "--"), strict=True):
        fl, fp, fv = sets[curves]
        label = CURVE_LABELS[curves]
        axes[0].plot(L, fl, style, label=label)
        axes[1].plot(L, fp, style, label=label)
        axes[2].plot(V, fv, style, label=label)
        ts = runs["paper", False, curves].timeseries
        axes[3].plot(ts["time_s"] * 1e3, ts["tendon_force_N"], style, label=label)
    titles = (
        ("normalised fibre length L", "active force-length FL"),
        ("normalised fibre length L", f"passive FP (strain {params.hill_passive_strain:g})"),
        ("normalised fibre velocity V", "force-velocity FV"),
        ("time [ms]", "paper scenario: tendon force [N]"),
    )
    for ax, (xlabel, ylabel) in zip(axes, titles, strict=True):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[1].set_ylim(0.0, 1.2)
    axes[0].legend(fontsize=8)
    fig.suptitle("The Hill muscle's two curve sets (bond graph, activation derived from Eq. 1)")


def opensim_sentence(rows: Sequence[Any]) -> str:
    """How OpenSim's Hill muscle (De Groote's curves) compares with the bond graph's, from the
    paper scenario's deviation rows ("" when OpenSim was not run)."""
    ours = [r for r in rows if r.engine == "opensim"]
    if not ours:
        return ""
    peak = next((r for r in ours if r.column == "tendon_force_peak_N"), None)
    tail = f", the peak tendon force {peak.relative:.1e} apart" if peak else ""
    return (
        "OpenSim's Hill muscle, a DeGrooteFregly2016Muscle, against the bond graph with De "
        f"Groote's curves (rows `opensim` vs `bg-degroote` above): {sum(r.passed for r in ours)} "
        f"of {len(ours)} outputs within tolerance{tail}."
    )


def section(runs: CurveRuns, rows: Sequence[Any] = ()) -> str:
    """The markdown of the curve comparison: what is compared, the figure and the table, and
    OpenSim's agreement from the paper scenario's deviation ``rows``."""
    step = runs["paper", False, "mujoco"].summary["timestep_s"]  # the runs' output grid
    return "\n".join(
        [
            "**MuJoCo's curves against De Groote's** (`hill_curves`). MuJoCo's muscle evaluates "
            "its own piecewise-quadratic curves; OpenSim's DeGrooteFregly2016Muscle and optimal "
            "control use De Groote et al.'s (2016) smooth ones (three Gaussians, an exponential "
            "passive curve, the inverse-sinh force-velocity curve). The bond graph runs both, "
            f"everything else the same (output grid {step:g} s): the change is the curve "
            "choice alone.",
            "",
            f"![MuJoCo's and De Groote's curves]({FIGURE_NAME}.png) ([SVG]({FIGURE_NAME}.svg))",
            "",
            table(runs),
            "",
            opensim_sentence(rows),
        ]
    )
