"""Every python and bash block of the documentation runs, and shows what it gives
(`docs_blocks`: how blocks are read, marked and checked)."""

from __future__ import annotations

import pytest
from docs_blocks import ROOT, Block, blocks, check_install, run_bash, run_python, runnable

PAGES = sorted(p for p in (ROOT / "docs").rglob("*.md") if runnable(p))


def _name(page) -> str:
    return str(page.relative_to(ROOT / "docs"))


def _run(page, slow: bool) -> int:
    namespace: dict = {"__name__": "__docs__"}
    ran = 0
    ordered = sorted(runnable(page), key=lambda b: b.mark != "setup")  # setup blocks first
    for block in ordered:
        if block.mark == "skip":
            assert block.why, f"{block.page}:{block.line}: a skipped block says why"
            continue
        if block.mark == "install":
            check_install(block)
            continue
        if block.mark == "slow" and not slow:
            reduced = block.quick()
            if reduced is None:
                continue
            block = reduced
        (run_python(block, namespace) if block.language == "python" else run_bash(block))
        ran += 1
    return ran


@pytest.mark.parametrize("page", PAGES, ids=_name)
def test_the_blocks_of_a_page_run_and_show_what_they_give(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _run(page, slow=False)


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES if any(b.mark == "slow" for b in blocks(p))],
                         ids=_name)
def test_the_slow_blocks_of_a_page_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    assert _run(page, slow=True) > 0


def test_a_slow_block_runs_its_reduced_settings_and_refuses_one_that_does_not_apply():
    block = Block("page.md", 1, "bash", "mtc-mujoco fit --bootstrap 200", "slow",
                  "quick: --bootstrap 200 => --bootstrap 8")
    assert block.quick().code == "mtc-mujoco fit --bootstrap 8"
    with pytest.raises(AssertionError, match="is not in the block"):
        Block("page.md", 1, "bash", "mtc-mujoco fit", "slow", "quick: --x 1 => --x 2").quick()
    with pytest.raises(AssertionError, match="gives its reduced settings"):
        Block("page.md", 1, "bash", "mtc-mujoco fit", "slow", "").quick()
    assert Block("page.md", 1, "bash", "mtc-mujoco fit", "slow", "only: no cheaper form"
                 ).quick() is None


def test_a_shown_value_is_checked_to_its_digits():
    # the runner's own check can fail: 0.0008 is not shown as 2.5e-05
    from docs_blocks import check_shown

    check_shown((0.0008, 0.57119866), "(0.0008, 0.5712)", "here")
    with pytest.raises(AssertionError, match="shows"):
        check_shown(0.0008, "2.5e-05", "here")
    with pytest.raises(AssertionError, match="shows"):
        check_shown(0.57119866, "0.5713", "here")


def test_an_unmarked_shell_command_that_is_not_the_package_fails():
    block = Block("page.md", 1, "bash", "pip install something")
    with pytest.raises(AssertionError, match="not a mtc-mujoco command"):
        run_bash(block)

