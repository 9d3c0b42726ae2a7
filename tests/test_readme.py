"""The README's headline table is what the engines give (the main job's runs, remade here)."""

from __future__ import annotations

from pathlib import Path

import pytest

from mtc_mujoco.outputs.reproduce import HEADLINE_COLUMNS, HEADLINE_HEADING, headline_table

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture(scope="module")
def summaries():
    """The summaries `reproduce` puts in the table, by run folder, made the way it makes them
    (`outputs.main_job`: compare's runs on MuJoCo's paper grid, the ankle pivot alone)."""
    pytest.importorskip("opensim")  # the table has OpenSim's columns
    from mtc_mujoco.engines.simulate import simulate
    from mtc_mujoco.studies.compare.engines import compare

    paper, free = compare("paper").results, compare("free").results
    runs = {
        "analytic_toe": paper["analytic"],
        "bondgraph_toe": paper["bondgraph"],
        "bondgraph_ankle": simulate("paper", "bondgraph", pivot="ankle"),
        "mujoco_paper": paper["mujoco"],
        "mujoco_free": free["mujoco"],
        "opensim_paper": paper["opensim"],
        "opensim_free": free["opensim"],
    }
    assert set(runs) == {folder for _, folder in HEADLINE_COLUMNS}
    return {folder: result.summary for folder, result in runs.items()}


@pytest.mark.slow
def test_the_readme_table_is_the_engines_table(summaries):
    # Text equality: every cell is the engines' number formatted as the table formats it, so a
    # change in any engine's result (or a hand edit of the README) fails here.
    text = README.read_text()
    section = text.split(HEADLINE_HEADING, 1)[1]
    lines = section.strip().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    end = next((i for i in range(start, len(lines)) if not lines[i].startswith("|")), len(lines))
    assert "\n".join(lines[start:end]) == headline_table(summaries)


def test_the_readme_is_a_front_page():
    text = README.read_text()
    assert len(text.splitlines()) <= 250
    assert HEADLINE_HEADING in text
