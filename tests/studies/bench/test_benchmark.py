"""`bench`'s report: each target printed as met or missed by how much, from the timings given
(figures worked out by hand below; no timing is taken here)."""

from __future__ import annotations

from mtc_mujoco.studies.bench import suite as benchmark


def _machine(single: dict) -> dict:
    return {"cores": 2, "load_before": (0.5, 0.5, 0.5), "load_after": (1.0, 1.0, 1.0),
            "single": {"steps": 229, "timestep_s": 0.0025, **single}}


def test_single_run_line_says_met_or_by_how_much():
    missed = "\n".join(benchmark._single_lines(_machine({"full_run_s": 1.25e-3,
                                                         "mj_step_s": 1.0e-3})))
    # 1.25 / 1.2 - 1 = 4.17 %; the run adds 1.25 - 1.00 = 0.25 ms
    assert "ratio 1.250 (target <= 1.2): MISSED by 4.2%: the run adds 0.250 ms" in missed
    met = "\n".join(benchmark._single_lines(_machine({"full_run_s": 1.1e-3, "mj_step_s": 1e-3})))
    assert "ratio 1.100 (target <= 1.2): met" in met


def test_sweep_lines_compare_with_the_cores_and_with_what_they_delivered():
    sweep = {"variants": 1000, "failed": 0, "wall_s": 10.0, "steps": 1_000_000,
             "bare_rate": 100_000.0, "bare_all_cores_rate": 150_000.0, "threads": 2}
    text = "\n".join(benchmark._sweep_lines(sweep, "paper"))
    # 1e5 steps/s against 2 x 1e5: 0.5, missing 0.8 by 1 - 0.5 / 0.8 = 37.5 %; the two processes
    # delivered 1.5e5 = 0.75 of 2 x single-thread, and the sweep ran at 1e5 / 1.5e5 = 0.67 of it
    assert "ratio sweep / (2 x bare) 0.500 (target >= 0.8): MISSED by 37.5%" in text
    assert "reached 0.75 of 2 x single-thread" in text
    assert "(1.50 x single-thread); sweep / that 0.67" in text
    sweep["wall_s"] = 3.0  # 3.33e5 steps/s: 1.67 of 2 x bare
    assert "(target >= 0.7): met" in "\n".join(benchmark._sweep_lines(sweep, "free"))
