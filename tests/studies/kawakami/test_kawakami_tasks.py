"""The Kawakami study as the main job's tasks (`report.tasks`) gives the study `run_study`
makes: the same readings and band, to the bit (a reduced study: 3 draws in batches of two, so
that the band spans the tasks' batches)."""

from __future__ import annotations

from mtc_mujoco.core.tasks import run_here
from mtc_mujoco.studies.kawakami import report
from mtc_mujoco.studies.kawakami.options import KawakamiOptions
from mtc_mujoco.studies.kawakami.study import run_study


def test_the_tasks_make_the_study_run_study_makes():
    options = KawakamiOptions(samples=3, presets=("in-vivo",))
    tasks = report.tasks(options, key="k", batch_runs=4)
    assert len([t for t in tasks if ".band." in t.key]) == 2
    mine, theirs = run_here(tasks)["k"], run_study(options, progress=False)
    assert mine.options == theirs.options and set(mine.runs) == set(theirs.runs)
    for preset, run in theirs.runs.items():
        for movement, reading in run.movements.items():
            other = mine.runs[preset].movements[movement]
            # exact: the same runs, in another process order
            assert other.tendon_force_peak_N == reading.tendon_force_peak_N
            assert other.phase == reading.phase
    assert mine.band == theirs.band  # the same draws in the same order: every statistic equal
    assert mine.graph == {} == theirs.graph
