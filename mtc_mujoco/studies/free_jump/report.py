"""The report's free-scenario section: the plate turns about the toe, take-off, the engines
against the free bond graph, and the body load that reaches the paper's peak in contact."""

from __future__ import annotations

from typing import Any

from mtc_mujoco.core.report_section import MainRuns, ReportSection
from mtc_mujoco.studies.compare.report import ENGINE_COLUMNS, deviation_table, listing

FREE_COLUMNS = (
    ("MuJoCo, from rest", "mujoco_free"),
    ("OpenSim, from rest", "opensim_free"),
    ("bond graph, from rest", "bondgraph_free"),
    ("MuJoCo, counter-movement", "mujoco_free_cm"),
    ("OpenSim, counter-movement", "opensim_free_cm"),
    ("bond graph, counter-movement", "bondgraph_free_cm"),
)
FREE_ROWS = (
    ("take-off time [s]", "takeoff_time_s", "{:.4f}"),
    ("take-off reason", "takeoff_reason", "{}"),
    ("body speed at take-off [m/s]", "takeoff_velocity_m_per_s", "{:.3f}"),
    ("ballistic jump height v^2/(2g) [m]", "jump_height_m", "{:.4f}"),
    ("body height at take-off [m]", "takeoff_body_height_m", "{:.4f}"),
    ("peak tendon force reached [N]", "tendon_force_peak_N", "{:.1f}"),
    ("at time [s]", "tendon_force_peak_time_s", "{:.4f}"),
    ("peak tendon elongation [mm]", "tendon_elongation_peak_mm", "{:.2f}"),
    ("peak toe reaction [N]", "toe_reaction_force_peak_N", "{:.1f}"),
    ("muscle work in contact [J]", "muscle_work_J", "{:.2f}"),
    ("tendon energy stored [J]", "tendon_energy_stored_J", "{:.3f}"),
    ("tendon energy returned before take-off [J]", "tendon_energy_returned_J", "{:.3f}"),
    ("energy bookkeeping residual [% of muscle work]", "energy_closure_relative", "{:.3%}"),
)


def _table(runs: MainRuns) -> str:
    columns = [(label, run.summary) for label, key in FREE_COLUMNS
               if (run := runs.run(key)) is not None]
    lines = ["| | " + " | ".join(label for label, _ in columns) + " |"]
    lines.append("|---|" + "---:|" * len(columns))
    for label, key, fmt in FREE_ROWS:
        cells = ["-" if c.get(key) is None else fmt.format(c[key]) for _, c in columns]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _load_paragraph(load: dict[str, Any]) -> str:
    return (
        f"**What load lets the paper's peak be reached in contact?** Bisection on the body "
        f"weight (mass = weight / 10 m/s^2) with MuJoCo: {load['body_weight_N']:.1f} N "
        f"({load['body_mass_kg']:.1f} kg) delays take-off to {load['takeoff_time_s']:.4f} s "
        f"({load['takeoff_reason']}), past the force peak, and the tendon reaches "
        f"{load['tendon_force_peak_in_contact_N']:.1f} N in contact; the jump is "
        f"{load['jump_height_m'] * 1e3:.1f} mm. Table 1's 400 N body leaves the plate first."
    )


def free_text(runs: MainRuns, data: Any = None) -> str:
    """The free-jump section: take-off time [s], forces [N] and speed [m/s] per engine."""
    s = runs.mujoco_free.summary
    paper = runs.mujoco.summary
    if s.get("takeoff_time_s") is None:
        return (
            f"The free run reached no take-off within {s['duration_s']:.4f} s "
            f"(reason: {s['takeoff_reason']})."
        )
    free_rows = runs.free_rows
    held = [r for r in free_rows if r.tolerance != float("inf")]
    text = [
        _table(runs),
        "",
        "When the force plate's inertia no longer holds the plate, the tendon force turns the "
        f"foot about the toe and lifts the body. Take-off ({s['takeoff_reason']}) comes at "
        f"{s['takeoff_time_s']:.4f} s, before the paper run's force peak at "
        f"{paper['tendon_force_peak_time_s']:.4f} s, so the tendon reaches "
        f"{s['tendon_force_peak_N']:.1f} N of the paper run's "
        f"{paper['tendon_force_peak_N']:.1f} N "
        f"({s['tendon_force_peak_N'] / paper['tendon_force_peak_N'] * 100:.1f} %). The toe "
        f"reaction rises to {s['toe_reaction_force_peak_N']:.1f} N while the body accelerates "
        f"upward, then falls; the body leaves at {s['takeoff_velocity_m_per_s']:.3f} m/s, "
        f"which would carry it {s['jump_height_m'] * 1e3:.1f} mm higher.",
    ]
    if free_rows:
        text += [
            "",
            f"{listing([c for c, n in ENGINE_COLUMNS if any(r.engine == n for r in free_rows)])}"
            " against the free "
            "bond graph (same mechanism: plate mass and inertia, ankle pin, junction bead, rigid "
            "loop closure), up to take-off: "
            f"{sum(r.passed for r in held)} of {len(held)} held outputs within tolerance.",
            "",
            deviation_table(free_rows),
        ]
    if runs.load_finding:
        text += ["", _load_paragraph(runs.load_finding)]
    return "\n".join(text)


SECTION = ReportSection(name="free", order=500, text=free_text,
                        heading="The free scenario: the plate turns about the toe")
