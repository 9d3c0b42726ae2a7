"""The figures of a fit and of an estimate (matplotlib Agg, PNG).

fit.png       the data, the fitted model and the model at the start over the window; the
              residual (data - model) below
estimate.png  the measured toe force and the tendon force under the three readings over time:
              the paper's Fig. 8 (ankle pivot) against its Fig. 15(a) (toe pivot)
"""

from __future__ import annotations

from pathlib import Path


def _figure(size: tuple[float, float]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def draw_fit(result, path: Path) -> None:
    """fit.png of a `FitResult`."""
    fig = _figure((7.0, 5.2))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    t_ms = result.times_s * 1e3
    top.plot(t_ms, result.data, ".", ms=2.5, color="0.45", label=result.measurement.name)
    top.plot(t_ms, result.start_model, "--", lw=1.0, color="tab:blue", label="model at the start")
    top.plot(t_ms, result.model, "-", lw=1.6, color="tab:red", label="fitted model")
    top.set_ylabel(f"{result.output} [{result.unit}]")
    top.legend(fontsize=7)
    top.grid(alpha=0.3)
    lines = []
    for name, p in result.parameters.items():
        shown = f" ± {p.stderr:.2g}" if p.stderr is not None else " (not identifiable)"
        lines.append(f"{name} = {p.value:.6g}{shown}")
    top.set_title("; ".join(lines), fontsize=7)
    bottom.plot(t_ms, result.data - result.model, ".", ms=2.0, color="0.3")
    bottom.axhline(0.0, color="tab:red", lw=1.0)
    bottom.set_ylabel(f"data - model [{result.unit}]", fontsize=8)
    bottom.set_xlabel("time [ms]")
    bottom.grid(alpha=0.3)
    fig.suptitle(f"fit: {result.plan.engine} engine, {result.plan.scenario} scenario, "
                 f"residual RMS {result.residual_rms:.3g} {result.unit}, "
                 f"{result.model_runs} model runs", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, format="png")


def draw_estimate(e, path: Path) -> None:
    """estimate.png of an `Estimate`."""
    fig = _figure((7.0, 4.4))
    ax = fig.subplots()
    t = e.table["time_s"] * 1e3
    ax.plot(t, e.table["measured_toe_force_N"], ".", ms=2.5, color="0.5",
            label="measured toe force R")
    ax.plot(t, e.table["model_toe_reaction_force_N"], "-", lw=1.0, color="tab:green",
            label="fitted model's toe force")
    ax.plot(t, e.table["tendon_force_toe_pivot_N"], "-", lw=1.8, color="tab:red",
            label="tendon force, toe pivot (fitted model)")
    ax.plot(t, e.table["tendon_force_ankle_pivot_N"], "--", lw=1.2, color="tab:orange",
            label="tendon force, ankle pivot: R l1/(l2 - l1)")
    ax.plot(t, e.table["tendon_force_ankle_pivot_inverted_lever_N"], ":", lw=1.5,
            color="tab:purple", label="tendon force, lever inverted: R (l2 - l1)/l1")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("force [N]")
    ax.set_title("Two readings of one force-plate trace (Fig. 8 against Fig. 15(a))", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format="png")
