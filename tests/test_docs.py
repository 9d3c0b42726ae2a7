"""The documentation site builds in strict mode, and documents every public name and column.

`mkdocs build --strict` fails on a broken link, a page missing from the nav, a generated part
that is unknown, or a warning of the API reference; this test runs it into a temporary folder.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import mtc_mujoco
from mtc_mujoco.core.results import TIMESERIES_COLUMNS
from mtc_mujoco.core.schema import COLUMN_SCHEMA, SUMMARY_SCHEMA

ROOT = Path(__file__).resolve().parents[1]
# Product text speaks of the product: development history belongs in CHANGELOG.md.
HISTORY = re.compile(r"issue [0-9]+|first round|used to ", re.I)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1", MPLBACKEND="Agg")
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
         "-d", str(out)],
        capture_output=True, text=True, cwd=ROOT, env=env, timeout=300,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    return out


@pytest.mark.slow
def test_the_site_builds_strict_with_every_page(site):
    nav = re.findall(r":\s*([\w/.-]+\.md)\s*$", (ROOT / "mkdocs.yml").read_text(), re.M)
    assert len(nav) >= 20
    for page in nav:
        html = site / page.replace("index.md", "").replace(".md", "/") / "index.html"
        assert html.exists(), page


def test_every_public_name_has_a_docstring_and_an_api_entry(site):
    # griffe (mkdocstrings' loader) reads the docstrings as the API page does, the attributes'
    # too; a public name without one, or missing from the page, fails here.
    import griffe

    package = griffe.load("mtc_mujoco", search_paths=[str(ROOT)])
    api = (site / "reference" / "api" / "index.html").read_text()
    for name in mtc_mujoco.__all__:
        docstring = package[name].docstring
        assert docstring is not None and docstring.value.strip(), f"{name} has no docstring"
        assert f'id="mtc_mujoco.{name}"' in api, f"{name} is not on the API page"


def test_every_command_is_on_the_command_page(site):
    from mtc_mujoco.cli.main import build_parser

    page = (site / "reference" / "cli" / "index.html").read_text()
    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    for name, command in sub.choices.items():
        assert f'id="{name}"' in page, name
        for action in command._actions:  # every option of every command
            for flag in action.option_strings:
                assert flag in page, (name, flag)


def test_every_summary_key_is_on_the_formats_page(site):
    page = (site / "reference" / "formats" / "index.html").read_text()
    for key in SUMMARY_SCHEMA:
        assert f"<code>{key.name}</code>" in page, key.name
    for column in COLUMN_SCHEMA:
        assert f"<code>{column.name}</code>" in page, column.name


def test_every_column_an_engine_writes_is_in_the_schema(
    analytic_run, bondgraph_run, mujoco_run, mujoco_free_run
):
    from mtc_mujoco.engines.simulate import simulate

    documented = [c.name for c in COLUMN_SCHEMA]
    assert documented[: len(TIMESERIES_COLUMNS)] == list(TIMESERIES_COLUMNS)
    runs = [analytic_run, bondgraph_run, mujoco_run, mujoco_free_run,
            simulate("free", "bondgraph"), simulate("paper", "bondgraph", muscle_model="hill")]
    for run in runs:
        missing = set(run.timeseries) - set(documented)
        assert not missing, (run.summary["engine"], run.summary["scenario"], missing)


def test_product_text_names_no_development_history():
    paths = [ROOT / "README.md", *(ROOT / "docs").rglob("*"), *(ROOT / "mtc_mujoco").rglob("*")]
    found = []
    for path in paths:
        if path.is_file() and path.suffix in {".md", ".py", ".yml", ".txt"}:
            for number, line in enumerate(path.read_text().splitlines(), 1):
                if HISTORY.search(line):
                    found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not found, "\n".join(found)


def test_the_architecture_page_lists_every_module_with_its_docstring(site):
    page = (site / "development" / "index.html").read_text()
    for path in sorted((ROOT / "mtc_mujoco").rglob("*.py")):
        assert f"<code>{path.name}</code>" in page, path
    # the first sentence of a module's docstring is what the page says it holds
    first = "The run plan: every choice of one run, resolved and checked once, then handed down"
    assert first in (ROOT / "mtc_mujoco" / "core" / "plan.py").read_text()
    assert first in page


def test_every_extra_says_what_it_adds_on_the_install_page(site):
    import tomllib

    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    described = pyproject["tool"]["mtc_mujoco"]["extras"]
    page = (site / "getting-started" / "index.html").read_text()
    for name in pyproject["project"]["optional-dependencies"]:
        assert described.get(name), f"[tool.mtc_mujoco.extras] has no line for {name}"
        assert f"<code>{name}</code>" in page, name
