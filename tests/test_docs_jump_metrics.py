"""The jump-metrics page's example prints what the page shows: its first python block is run
(`docs_blocks`, as every page's blocks are) and what it prints compared with the text block
after it, character for character (seeded noise, the MuJoCo engine's deterministic run)."""

from __future__ import annotations

import contextlib
import io

import pytest
from docs_blocks import ROOT, blocks, run_python

PAGE = ROOT / "docs" / "tutorials" / "jump-metrics.md"


@pytest.mark.slow
def test_the_pages_example_prints_what_the_page_shows(tmp_path, monkeypatch):
    page = blocks(PAGE)
    first = next(i for i, b in enumerate(page) if b.language == "python")
    example, shown = page[first], page[first + 1]
    assert shown.language == "text", "the example's output follows it"
    monkeypatch.chdir(tmp_path)  # the example writes trial.csv where it runs
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        run_python(example, {"__name__": "__docs__"})
    assert out.getvalue() == shown.code + "\n" * (not shown.code.endswith("\n"))
    assert (tmp_path / "trial.csv").read_text().startswith("Time (s),Fz (kN)\n")
