"""The optimal jump's figures (matplotlib Agg): one jump's four panels (optimal.png) and the
report's figure of the study (standing against the counter-movement, and the tendon sweep)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mtc_mujoco.core.palette import OKABE_ITO

COLOURS = (OKABE_ITO["blue"], OKABE_ITO["vermillion"], OKABE_ITO["bluish_green"],
           OKABE_ITO["orange"])
PANELS = (
    ((("excitation", "excitation u", 1.0), ("activation", "activation a", 1.0)),
     "excitation, activation [1]"),
    ((("tendon_force_N", "tendon force", 1.0),
      ("contractile_force_N", "contractile (fibre) force", 1.0)), "force [N]"),
    ((("tendon_elongation_m", "tendon elongation", 1e3),
      ("fibre_length_m", "fibre length", 1e3)), "length [mm]"),
    ((("body_height_m", "body height [mm]", 1e3),
      ("body_velocity_m_per_s", "body speed [mm/s / 10]", 1e2)), "body"),
)


def _figure(size: tuple[float, float]) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def draw_jump(jump: Any, path: Path) -> None:
    """optimal.png of an `OptimalJump` (or Moco's `MocoJump`): the four panels of `PANELS`
    against time."""
    fig = _figure((10.0, 7.0))
    axes = fig.subplots(2, 2, sharex=True).ravel()
    ts = jump.timeseries
    t_ms = ts["time_s"] * 1e3
    for ax, (lines, label) in zip(axes, PANELS, strict=True):
        for (column, name, scale), colour in zip(lines, COLOURS, strict=False):
            if column in ts:
                ax.plot(t_ms, ts[column] * scale, color=colour, label=name)
        ax.set_ylabel(label)
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel("time [ms]")
    what = f"{getattr(jump, 'goal', 'takeoff_speed')}, {getattr(jump, 'problem', 'squat')}"
    fig.suptitle(f"optimal jump ({what}): take-off {jump.takeoff_time_s * 1e3:.1f} ms, rise "
                 f"{jump.body_rise_peak_m * 1e3:.2f} mm, flight {jump.jump_height_m * 1e3:.2f} mm",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")


def draw_study(study: dict[str, Any], fig: Any) -> None:
    """The report's figure: (top) excitation and activation of each problem's optimum,
    (middle) its body height, (bottom) the rise over the tendon's stiffness per problem."""
    top, middle, bottom = fig.subplots(3, 1)
    for (problem, result), colour in zip(study["main"].items(), COLOURS, strict=False):
        if result.found is None:
            continue
        ts = result.found.jump.timeseries
        t_ms = ts["time_s"] * 1e3
        top.plot(t_ms, ts["excitation"], color=colour, label=f"u, {problem}")
        top.plot(t_ms, ts["activation"], "--", color=colour, label=f"a, {problem}")
        middle.plot(t_ms, ts["body_height_m"] * 1e3, color=colour, label=problem)
    top.set_ylabel("excitation, activation [1]")
    top.legend(fontsize=7, loc="best")
    middle.set_ylabel("body height [mm]")
    middle.set_xlabel("time [ms]")
    middle.legend(fontsize=7, loc="best")
    # the quadratic tendons as lines over stiffness, OpenSim's Thelen tendon as open markers
    for problem, colour in zip(study["main"], COLOURS, strict=False):
        rows = [r for r in study["sweep"] if r.job.label.startswith(f"{problem}|")
                and r.found is not None]
        quadratic = [r for r in rows if r.job.params.tendon_law == "quadratic"]
        thelen = [r for r in rows if r.job.params.tendon_law == "thelen"]
        bottom.plot([r.stiffness_kN_per_m for r in quadratic],
                    [r.found.jump.body_rise_peak_m * 1e3 for r in quadratic], "o-",
                    color=colour, label=f"{problem}, quadratic tendon")
        bottom.plot([r.stiffness_kN_per_m for r in thelen],
                    [r.found.jump.body_rise_peak_m * 1e3 for r in thelen], "o", color=colour,
                    mfc="none", ms=9)
    bottom.plot([], [], "o", color="0.3", mfc="none", ms=9, label="open: Thelen tendon (OpenSim)")
    bottom.set_xscale("log")
    bottom.set_xlabel("tendon stiffness at 2600 N [kN/m]")
    bottom.set_ylabel("rise of the body [mm]")
    bottom.legend(fontsize=7, loc="best")
    for ax in (top, middle, bottom):
        ax.grid(alpha=0.3)
    fig.suptitle("The optimal jump from quiet standing (MuJoCo's curves; the sweep De Groote's, "
                 f"on {study['sweep_mesh']} intervals)", fontsize=10)
