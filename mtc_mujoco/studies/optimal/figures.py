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


def _figure(size: tuple[float, float]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def draw_jump(jump: Any, path: Path) -> None:
    """optimal.png of an `OptimalJump`: the four panels of `PANELS` against time."""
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
    s = jump.summary
    fig.suptitle(f"optimal jump ({s['goal']}, {s['hill_curves']} curves): take-off "
                 f"{s['takeoff_time_s'] * 1e3:.1f} ms, rise {s['body_rise_peak_m'] * 1e3:.2f} mm, "
                 f"flight {s['jump_height_m'] * 1e3:.2f} mm", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")


def draw_study(study: dict, fig) -> None:
    """The report's figure: (top) excitation and body height of the standing and the
    counter-movement optimum; (bottom) the rise over the tendon's stiffness."""
    top, middle, bottom = fig.subplots(3, 1)
    for (key, label), colour in zip((("standing", "standing start"),
                                     ("counter_movement", "counter-movement allowed")),
                                    COLOURS, strict=False):
        jump = study["main"][key].jump
        t_ms = jump.timeseries["time_s"] * 1e3
        top.plot(t_ms, jump.timeseries["excitation"], color=colour, label=f"u, {label}")
        top.plot(t_ms, jump.timeseries["activation"], "--", color=colour, label=f"a, {label}")
        middle.plot(t_ms, jump.timeseries["body_height_m"] * 1e3, color=colour, label=label)
    top.set_ylabel("excitation, activation [1]")
    top.legend(fontsize=7, loc="best")
    middle.set_ylabel("body height [mm]")
    middle.set_xlabel("time [ms]")
    middle.legend(fontsize=7, loc="best")
    # the quadratic tendons as lines over stiffness, OpenSim's Thelen tendon as open markers
    rows = [row for row in study["sweep"] if not row["tendon"].startswith("Thelen")]
    thelen = [row for row in study["sweep"] if row["tendon"].startswith("Thelen")]
    for key, label, colour, style in (
            ("maximal_rise_mm", "maximal constant excitation (MuJoCo)", COLOURS[2], "s--"),
            ("standing_rise_mm", "optimum, standing", COLOURS[0], "o-"),
            ("counter_movement_rise_mm", "optimum, counter-movement (local)", COLOURS[1], "o-")):
        bottom.plot([row["stiffness_kN_per_m"] for row in rows], [row[key] for row in rows],
                    style, color=colour, label=f"{label}, quadratic tendon")
        bottom.plot([row["stiffness_kN_per_m"] for row in thelen], [row[key] for row in thelen],
                    style[0], color=colour, mfc="none", ms=9)
    bottom.plot([], [], "o", color="0.3", mfc="none", ms=9, label="open: Thelen tendon (OpenSim)")
    bottom.set_xscale("log")
    bottom.set_xlabel("tendon stiffness at 2600 N [kN/m]")
    bottom.set_ylabel("rise of the body [mm]")
    bottom.legend(fontsize=7, loc="best")
    for ax in (top, middle, bottom):
        ax.grid(alpha=0.3)
    fig.suptitle("The optimal jump (MuJoCo's curves; sweep on "
                 f"{study['sweep_mesh']} intervals)", fontsize=10)
