"""The jump-metrics page's example prints what the page shows: its python block is run and its
output compared with the text block after it, character for character (seeded noise, the
MuJoCo engine's deterministic run)."""

from __future__ import annotations

import contextlib
import io
import os
import re
from pathlib import Path

import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "tutorials" / "jump-metrics.md"


@pytest.mark.slow
def test_the_pages_example_prints_what_the_page_shows(tmp_path):
    text = PAGE.read_text(encoding="utf-8")
    match = re.search(r"```python\n(.*?)```\n\nIt prints:\n\n```text\n(.*?)```", text, re.S)
    assert match, "the page's example and its printed output"
    code, shown = match.groups()
    out = io.StringIO()
    here = os.getcwd()
    os.chdir(tmp_path)  # the example writes trial.csv where it runs
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, str(PAGE), "exec"), {"__name__": "__main__"})
    finally:
        os.chdir(here)
    assert out.getvalue() == shown
    assert (tmp_path / "trial.csv").read_text().startswith("Time (s),Fz (kN)\n")
