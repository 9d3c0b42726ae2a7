"""render_clip and view take one run specification and their options (or the fields of both
as keywords); bad combinations are refused before any run or window."""

from __future__ import annotations

from pathlib import Path

import pytest

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.outputs import rendering, viewer
from mtc_mujoco.outputs.clip_options import ClipOptions, ViewOptions


def test_clip_options_are_checked_for_the_runs_scenario():
    checked = rendering.check_options("free", ClipOptions(size=(320, 180), fps=10))
    assert (checked.size, checked.fps, checked.out) == ((320, 180), 10.0,
                                                         Path("renders/clip_free.mp4"))
    assert rendering.check_options("free", size="320x180", fps=10) == checked
    with pytest.raises(ArgumentError, match="unknown argument 'fsp'"):
        rendering.check_options("paper", fsp=10)


def test_a_plan_and_a_spec_are_refused_together():
    from mtc_mujoco.engines.registry import make_plan

    plan = make_plan("paper", "mujoco")
    with pytest.raises(ArgumentError, match="give plan or the run's options, not both"):
        rendering.render_clip(plan=plan, spec=RunSpec(scenario="paper"))
    with pytest.raises(ArgumentError, match="give plan or the run's options, not both"):
        rendering.render_clip(plan=plan, body_mass_kg=50.0)


def test_view_reads_its_options_before_any_window():
    with pytest.raises(ArgumentError, match="slowdown"):
        viewer.view(RunSpec(scenario="paper"), ViewOptions(slowdown=0.0))
    with pytest.raises(ArgumentError, match="slowdown"):
        viewer.view("paper", slowdown=0.0)
