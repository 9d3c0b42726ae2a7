"""The Hill section's options: the one place their defaults are written. Imports nothing
heavy."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from mtc_mujoco.core.options import Options, option
from mtc_mujoco.studies.kawakami.options import REPORT_OPTIONS, KawakamiOptions

# The Hill choices behind a maximal-effort jump-height claim, 10 % either side of the defaults
# (the plantar-flexion limit 45-55 deg, the start fibre length 0.95-1.05 l_opt).
_CHOICE_RANGES = (
    ("hill_max_isometric_force_N", 9800.0, 12000.0),
    ("hill_optimal_fibre_length_m", 0.0433, 0.0530),
    ("hill_max_contraction_velocity_per_s", 9.0, 11.0),
    ("tendon_quadratic_stiffness_N_per_m2", 3.5e6, 4.3e6),
    ("hill_start_fibre_length_per_optimal", 0.95, 1.05),
    ("plantarflexion_limit_rad", math.radians(45.0), math.radians(55.0)),
)


@dataclass(frozen=True, kw_only=True)
class HillOptions(Options):
    """The Hill section: the curve comparison's output grid, the plantar-flexion limits run
    beside the default, the Morris design of the maximal-effort jump's sensitivity, and
    Kawakami's protocol."""

    what: ClassVar[str] = "Hill section's options"

    curve_sample_s: float = option(1e-3, "the curve comparison's output grid [s] (the bond "
                                   "graph's solver picks its own steps)", cli=False)
    other_limits_deg: tuple[float, ...] = option(
        (30.0, 40.0), "plantar-flexion limits [deg] run beside the default 50 deg (the take-off "
        "rule's effect)", cli=False)
    sensitivity_ranges: tuple[tuple[str, float, float], ...] = option(
        _CHOICE_RANGES, "the Hill choices' ranges of the Morris design (field, low, high)",
        cli=False)
    sensitivity_outputs: tuple[str, ...] = option(
        ("body_rise_peak_m", "tendon_force_peak_N"), "the summary keys the design ranks",
        cli=False)
    sensitivity_trajectories: int = option(16, "Morris trajectories (N (D + 1) MuJoCo runs)",
                                           cli=False)
    kawakami: KawakamiOptions = option(
        REPORT_OPTIONS, "Kawakami's protocol as the section runs it (`kawakami.options`)",
        cli=False)
