"""The figures of a fit, of several trials' fits and of an estimate (matplotlib Agg, PNG).

fit.png       the data, the fitted model and the model at the start over the window; below,
              the residual (data - model) with the noise's +-2 sigma band and the verdict
trials.png    each fitted parameter by trial: its value and its Wald and profile intervals
estimate.png  the measured toe force and the tendon force under the three readings over time:
              the paper's Fig. 8 (ankle pivot) against its Fig. 15(a) (toe pivot)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mtc_mujoco.studies.fit.estimate import Estimate
from mtc_mujoco.studies.fit.result import FitResult


def _figure(size: tuple[float, float]) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def draw_fit(result: FitResult, path: Path) -> None:
    """fit.png of a `FitResult`."""
    fig = _figure((7.0, 5.6))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.5]})
    t_ms = result.times_s * 1e3
    top.plot(t_ms, result.data, ".", ms=2.5, color="0.45", label=result.measurement.name)
    top.plot(t_ms, result.start_model, "--", lw=1.0, color="tab:blue", label="model at the start")
    top.plot(t_ms, result.model, "-", lw=1.6, color="tab:red", label="fitted model")
    top.set_ylabel(f"{result.output} [{result.unit}]")
    top.legend(fontsize=7)
    top.grid(alpha=0.3)
    lines = []
    for name, p in result.parameters.items():
        shown = f" ± {p.stderr:.2g}" if p.stderr is not None else " (no Wald interval)"
        lines.append(f"{name} = {p.value:.6g}{shown}")
    top.set_title("; ".join(lines), fontsize=7)
    v = result.verdict
    bottom.plot(t_ms, result.data - result.model, ".", ms=2.0, color="0.3")
    bottom.axhline(0.0, color="tab:red", lw=1.0)
    for sign in (-2.0, 2.0):
        bottom.axhline(sign * v.noise, color="tab:green", lw=0.8, ls="--")
    bottom.set_ylabel(f"residual [{result.unit}]", fontsize=8)
    bottom.set_xlabel("time [ms]")
    bottom.set_title(f"{'adequate' if v.adequate else 'NOT adequate'}: RMS / noise "
                     f"{v.ratio:.3g} (±2 sigma dashed, {v.noise_source}), Ljung-Box p "
                     f"{v.ljung_box_p:.2g}", fontsize=7)
    bottom.grid(alpha=0.3)
    fig.suptitle(f"fit: {result.plan.engine} engine, {result.plan.scenario} scenario, "
                 f"residual RMS {result.residual_rms:.3g} {result.unit}, "
                 f"{result.model_runs} model runs", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, format="png")


def draw_trials(frame: Any, names: list[str], path: Path) -> None:
    """trials.png: each parameter's value and intervals by trial (`trials.trial_table`)."""
    fig = _figure((7.0, 1.0 + 2.0 * len(names)))
    axes = fig.subplots(len(names), 1, squeeze=False)[:, 0]
    x = list(range(len(frame)))
    for ax, name in zip(axes, names, strict=True):
        for offset, kind, color in ((-0.12, "wald", "tab:red"), (0.12, "profile", "tab:blue")):
            low, high = frame[f"{name}_{kind}_low"], frame[f"{name}_{kind}_high"]
            ax.errorbar([i + offset for i in x], frame[name], yerr=[frame[name] - low,
                        high - frame[name]], fmt="o", ms=3, color=color, capsize=2,
                        label=f"{kind} 95 %")
        ax.set_ylabel(name, fontsize=7)
        ax.set_xticks(x, [str(t) for t in frame["trial"]], fontsize=6, rotation=30)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("fitted values by trial", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, format="png")


def draw_estimate(e: Estimate, path: Path) -> None:
    """estimate.png of an `Estimate`."""
    fig = _figure((7.0, 4.4))
    ax = fig.subplots()
    t = e.table["time_s"] * 1e3
    ax.plot(t, e.table["measured_toe_force_N"], ".", ms=2.5, color="0.5",
            label="measured toe force R")
    ax.plot(t, e.table["toe_reaction_force_N"], "-", lw=1.0, color="tab:green",
            label="fitted model's toe force")
    ax.plot(t, e.table["tendon_force_N"], "-", lw=1.8, color="tab:red",
            label="tendon force, toe pivot (fitted model)")
    ax.plot(t, e.table["tendon_force_from_toe_force_N"], "--", lw=1.2, color="tab:orange",
            label="tendon force, ankle pivot: R l1/(l2 - l1)")
    ax.plot(t, e.table["tendon_force_from_toe_force_inverted_lever_N"], ":", lw=1.5,
            color="tab:purple", label="tendon force, lever inverted: R (l2 - l1)/l1")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("force [N]")
    ax.set_title("Two readings of one force-plate trace (Fig. 8 against Fig. 15(a))", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format="png")
