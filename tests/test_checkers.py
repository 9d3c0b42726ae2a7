"""The checkers as tests of the suite, run beside its other tests on every core: mypy over the
whole package (its configuration in pyproject.toml) and import-linter's layer contracts. Each in
a process of its own, as its command line runs it, reading the tree on disk."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(*command: str) -> subprocess.CompletedProcess:
    return subprocess.run(list(command), cwd=ROOT, capture_output=True, text=True, timeout=900)


def test_mypy_finds_no_issue_in_the_whole_package():
    done = _run(sys.executable, "-m", "mypy")
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "Success: no issues found" in done.stdout


def test_the_import_layers_hold():
    done = _run(str(Path(sys.executable).with_name("lint-imports")))
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "kept, 0 broken." in done.stdout
