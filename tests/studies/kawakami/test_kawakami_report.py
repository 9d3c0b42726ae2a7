"""The report's Kawakami section: numbers, not only statements; both presets beside the measured
values, every number the study's own (a reduced study: 2 draws, the bond graph left out)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from mtc_mujoco.studies.kawakami import report
from mtc_mujoco.studies.kawakami.options import KawakamiOptions
from mtc_mujoco.studies.kawakami.study import run_study


@pytest.fixture(scope="module")
def study():
    return run_study(KawakamiOptions(samples=2), progress=False)


def _row(text: str, *first: str) -> list[str]:
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[:len(first)] == list(first):
            return cells[len(first):]
    raise AssertionError(f"no row {first!r}")


def test_the_section_compares_both_presets_numbers_with_the_measured_ones(study):
    text = report.section({"hill": SimpleNamespace(kawakami=study)})
    assert "3081 ± 667 N" in text and "about 30 mm, read as 25-35 mm" in text
    for preset in ("paper", "in-vivo"):
        for movement, label in (("nocm", "NoCM"), ("cm", "CM")):
            reading = study.runs[preset].movements[movement]
            cells = _row(text, preset, label)
            # the numbers as the study read them, to the printed digits
            assert cells[0] == f"{reading.tendon_force_peak_N:.0f}"
            assert cells[2] == f"{reading.tendon_elongation_peak_mm:.1f}"
            inside = reading.inside_measured_band["over_the_run"]
            assert cells[4].startswith("yes" if inside.force else "no")
    assert _row(text, "band, in-vivo sources (2 draws, 16-84 %)", "CM")
    assert "no values" not in text and "not reachable" not in text
    # what each preset reproduces, and why, in words from the numbers
    assert "**paper**" in text and "**in-vivo**" in text and "Peltonen" in text
