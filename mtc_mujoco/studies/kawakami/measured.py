"""Kawakami et al. (2002)'s measured values as the paper quotes them, each with its source and
its band: the peak tendon force 3081 +- 667 N (mean +- SD) and the peak tendon elongation
"about 30 mm", read as 25-35 mm. The paper does not say which movement (CM or NoCM) they are
of, so each movement of the model is held against both."""

from __future__ import annotations

from dataclasses import dataclass

from mtc_mujoco.core import reference as ref
from mtc_mujoco.studies.kawakami.protocol import KAWAKAMI_2002

# "about 30 mm" read as rounded to the nearest 10 mm, so +- 5 mm (the paper gives no spread)
ELONGATION_READING_MM = 5.0
QUOTED_BY = ("as the paper quotes it (where it compares Fig. 8 and Fig. 15 with the "
             "experiment); the movement is not stated")


@dataclass(frozen=True, kw_only=True)
class MeasuredBand:
    """One measured value: the summary key it is held against, its value, band [low, high] in
    the key's unit, how the band is read, and where it comes from."""

    key: str
    label: str
    value: float
    low: float
    high: float
    spread: str
    source: str

    def holds(self, value: float) -> bool:
        """Whether ``value`` lies inside the band (its ends included)."""
        return self.low <= value <= self.high

    def text(self) -> str:
        """The band as printed: "3081 +- 667 N", "about 30 mm (25-35)"."""
        return self.spread


FORCE = MeasuredBand(
    key="tendon_force_peak_N", label="peak tendon force [N]", value=ref.EXPERIMENT_FORCE_N,
    low=ref.EXPERIMENT_FORCE_N - ref.EXPERIMENT_FORCE_SD_N,
    high=ref.EXPERIMENT_FORCE_N + ref.EXPERIMENT_FORCE_SD_N,
    spread=f"{ref.EXPERIMENT_FORCE_N:.0f} ± {ref.EXPERIMENT_FORCE_SD_N:.0f} N (mean ± SD)",
    source=f"{KAWAKAMI_2002}, {QUOTED_BY}")
ELONGATION = MeasuredBand(
    key="tendon_elongation_peak_mm", label="peak tendon elongation [mm]",
    value=ref.EXPERIMENT_ELONGATION_MM,
    low=ref.EXPERIMENT_ELONGATION_MM - ELONGATION_READING_MM,
    high=ref.EXPERIMENT_ELONGATION_MM + ELONGATION_READING_MM,
    spread=(f"about {ref.EXPERIMENT_ELONGATION_MM:.0f} mm, read as "
            f"{ref.EXPERIMENT_ELONGATION_MM - ELONGATION_READING_MM:.0f}-"
            f"{ref.EXPERIMENT_ELONGATION_MM + ELONGATION_READING_MM:.0f} mm"),
    source=f"{KAWAKAMI_2002}, {QUOTED_BY}")
MEASURED = {"force": FORCE, "elongation": ELONGATION}
