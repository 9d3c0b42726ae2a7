"""The progress API (core.progress) off a terminal and quiet: one log line per stage and per
bar's start, stage and end; nothing when quiet. (On a terminal: tests/cli/test_progress_pty.py.)"""

from __future__ import annotations

import logging

import pytest

from mtc_mujoco.core import progress


@pytest.fixture
def lines(caplog):
    """The progress logger's messages, with progress on and stderr not a terminal (pytest's
    capture)."""
    progress.set_quiet(False)
    caplog.set_level(logging.INFO, logger="mtc_mujoco.progress")
    yield lambda: [r.getMessage() for r in caplog.records if r.name == "mtc_mujoco.progress"]
    progress.set_quiet(False)


def test_a_stage_is_one_line_and_nested_stages_read_outer_inner(lines):
    assert progress.mode() == "lines"
    with progress.stage("compare"):
        with progress.stage("MuJoCo, paper scenario"):
            pass
    with progress.stage("render", line=False):  # a command's own: its stages name it
        with progress.stage("MuJoCo, free scenario"):
            pass
    assert lines() == ["compare ...", "compare: MuJoCo, paper scenario ...",
                       "render: MuJoCo, free scenario ..."]


def test_a_bar_logs_its_start_each_stage_and_its_end(lines):
    with progress.bar(3, "study", unit="run") as bar:
        for item in bar.iterate(["a", "b", "c"]):
            bar.set_stage(f"run {item}")
    got = lines()
    assert got[:4] == ["study: 3 runs ...", "[study 1/3] run a", "[study 2/3] run b",
                       "[study 3/3] run c"]
    assert len(got) == 5 and got[4].startswith("study: 3 runs in ")
    assert bar.count == 3


def test_quiet_shows_nothing(lines):
    progress.set_quiet(True)
    assert progress.mode() is None
    with progress.stage("compare"), progress.bar(2, "study") as bar:
        bar.set_stage("one")
        bar.update(2)
    assert lines() == []
    assert progress.tqdm(range(2)).disable  # the tqdm bars are hidden too
