"""The report: written from real runs, its numbers equal to the engines' own summaries."""

from __future__ import annotations

import re

import pytest

from mtc_mujoco.core.transactions import MANIFEST
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.outputs import rendering


@pytest.fixture(scope="module")
def written(written_report):
    path, text, make_clip, _ = written_report
    return path, text, make_clip


def _row(text: str, label: str) -> list[str]:
    """The cells of the first table row whose first cell is `label`."""
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0] == label:
            return cells[1:]
    raise AssertionError(f"no row {label!r} in report.md")


def _close(text: str, value: float) -> None:
    """Equal to the printed precision: within half a unit of the last printed digit."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    assert abs(float(text) - value) <= 0.5 * 10.0**-decimals * (1 + 1e-9), (text, value)


def test_report_and_its_files_are_written(written):
    path, text, make_clip = written
    names = {p.name for p in path.parent.iterdir()}
    assert "report.md" in names
    for name in ("fig8_ankle_pivot", "fig15a_force_elongation", "free_vs_paper", "kawakami"):
        assert f"{name}.png" in names and f"{name}.svg" in names and f"({name}.png)" in text
    if make_clip:
        assert "clip_free.gif" in names and "(clip_free.gif)" in text
    assert not any(n.startswith(".") for n in names - {MANIFEST})  # no temporary files left


def test_quantity_table_equals_the_engines_summaries(written, mujoco_run):
    _, text, _ = written
    step, duration = mujoco_run.summary["timestep_s"], mujoco_run.summary["duration_s"]
    engines = [
        simulate("paper", "analytic", duration_s=duration, timestep_s=step).summary,
        simulate("paper", "bondgraph", duration_s=duration, timestep_s=step).summary,
        mujoco_run.summary,
        simulate("paper", "opensim", duration_s=duration, timestep_s=step).summary,
    ]
    for label, key in (
        ("peak tendon force [N]", "tendon_force_peak_N"),
        ("at time [s]", "tendon_force_peak_time_s"),
        ("peak tendon elongation [mm]", "tendon_elongation_peak_mm"),
        ("min tendon speed [m/s]", "tendon_velocity_min_m_per_s"),
        ("max tendon power [W]", "tendon_power_max_W"),
        ("energy stored [J]", "tendon_energy_stored_J"),
        ("peak toe reaction [N]", "toe_reaction_force_peak_N"),
    ):
        cells = _row(text, label)
        for cell, summary in zip(cells[2:], engines, strict=True):
            _close(cell, summary[key])


def test_ankle_pivot_numbers_equal_the_bond_graph_run(written):
    _, text, _ = written
    s = simulate("paper", "bondgraph", pivot="ankle").summary
    _close(_row(text, "peak toe force R [N]")[0], s["toe_reaction_force_peak_N"])
    _close(_row(text, "T = R l1/(l2 - l1) = 3R [N]")[0], s["tendon_force_from_toe_force_N"])
    inverted = _row(text, "T = R (l2 - l1)/l1 = R/3 (lever inverted) [N]")[0]
    _close(inverted, s["tendon_force_from_toe_force_inverted_lever_N"])
    factor = re.search(r"\(l1/\(l2 - l1\)\)\^2 = ([0-9.]+)", text).group(1)
    assert abs(float(factor) - s["inverted_lever_factor"]) < 0.005  # printed with 3 digits


def test_free_scenario_numbers_equal_the_free_run(written, mujoco_free_run):
    _, text, _ = written
    s = mujoco_free_run.summary
    _close(_row(text, "take-off time [s]")[0], s["takeoff_time_s"])
    assert _row(text, "take-off reason")[0] == s["takeoff_reason"]
    _close(_row(text, "body speed at take-off [m/s]")[0], s["takeoff_velocity_m_per_s"])
    _close(_row(text, "ballistic jump height v^2/(2g) [m]")[0], s["jump_height_m"])
    _close(_row(text, "peak tendon force reached [N]")[0], s["tendon_force_peak_N"])


def test_deviation_table_lists_every_compare_row(written):
    _, text, _ = written
    section = text.split("## Deviations between the engines")[1].split("\n## ")[0]
    rows = [
        line
        for line in section.splitlines()
        if line.startswith(("| analytic |", "| mujoco |", "| opensim |"))
    ]
    # 8 outputs, closed form, MuJoCo and OpenSim each against the bond graph, and OpenSim's
    # three peaks against the closed form
    assert len(rows) == 27


def test_engines_side_by_side_equal_the_runs(written, mujoco_run, mujoco_free_run):
    _, text, _ = written
    # each on its MuJoCo run's grid, as the report runs them
    paper = simulate("paper", "opensim", timestep_s=mujoco_run.summary["timestep_s"]).summary
    free = simulate("free", "opensim", timestep_s=mujoco_free_run.summary["timestep_s"]).summary
    cells = _row(text, "paper: peak tendon force [N]")  # closed form, graph, MuJoCo, OpenSim
    _close(cells[2], mujoco_run.summary["tendon_force_peak_N"])
    _close(cells[3], paper["tendon_force_peak_N"])
    cells = _row(text, "free: jump height [mm]")
    assert cells[0] == "-"  # the closed form has no free jump
    _close(cells[2], mujoco_free_run.summary["jump_height_m"] * 1e3)
    _close(cells[3], free["jump_height_m"] * 1e3)
    # The largest deviation from the bond graph's jump, and whose it is.
    graph_mm = float(cells[1])
    largest, engine = cells[4].split(" ")
    deviation = abs(mujoco_free_run.summary["jump_height_m"] * 1e3 - graph_mm) / graph_mm
    assert engine == "(MuJoCo)" and abs(float(largest) - deviation) < 0.05 * deviation


def test_curve_table_equals_the_bond_graph_under_each_curve_set(written):
    _, text, _ = written
    runs = [
        simulate("paper", "bondgraph", timestep_s=1e-3, muscle_model="hill", hill_curves=c)
        for c in ("mujoco", "degroote2016")
    ]
    cells = _row(text, "paper scenario")  # its first row: the peak tendon force
    assert cells[0] == "peak tendon force [N]"
    _close(cells[1], runs[0].summary["tendon_force_peak_N"])
    _close(cells[2], runs[1].summary["tendon_force_peak_N"])
    assert "(hill_curves.png)" in text


def test_clip_decodes(written, report_clip):
    import imageio_ffmpeg

    path, _, make_clip = written
    if not make_clip:
        pytest.skip("no OpenGL context can be created")
    clip = path.parent / "clip_free.gif"
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(clip))
    free = simulate("free", "mujoco").summary
    # Exact: one written frame per frame time (fps x slowmo per simulated second).
    assert frames == len(rendering.frame_times(free["duration_s"], report_clip["fps"],
                                               report_clip["slowmo"]))


def test_hill_section_shows_maximal_effort_beside_eq1(written):
    # the maximal-effort jumps in both engines beside Eq. 1's, the engines' agreement (no
    # FAIL), the take-off rule and its limits; Kawakami's power named for the whole unit
    _, text, _ = written
    flights = _row(text, "flight v^2/2g [mm]")
    assert len(flights) == 6 and all(float(f) > 0 for f in flights)
    lines = [line for line in text.splitlines()
             if "| jump_height_m |" in line and line.startswith(("| rest ", "| counter-mov"))]
    assert len(lines) == 2 and all(line.endswith("| ok |") for line in lines)
    assert "**The take-off rule**" in text and "| 30 | counter-movement |" in text
    assert "average power of the whole MTU" in text and "into the foot" in text
    assert "on the foot [W]" not in text
