"""Shared fixtures: each engine's paper run is made once per session (no model at import time)."""

from __future__ import annotations

import pytest

from mtc_mujoco.core.parameters import Parameters

# The suite's longest tests (tens of seconds each: the docs' pages, the checkers, the report's
# group, Ctrl-C to a sweep, the clusters) are sent to the workers first, so that the short ones
# fill the end on every core rather than one core finishing a long test alone
LONG_FIRST = ("tests/test_docs_blocks.py", "tests/test_checkers.py", "tests/outputs/",
              "tests/studies/sweep/test_sweep_kill.py", "tests/studies/sweep/test_sweep_dask.py",
              "tests/studies/sweep/test_distributed.py", "tests/core/test_isolation.py")


def pytest_collection_modifyitems(items):
    """The collected tests with `LONG_FIRST`'s first, in that order (the rest as collected)."""
    def rank(item) -> int:
        found = [i for i, prefix in enumerate(LONG_FIRST) if item.nodeid.startswith(prefix)]
        return found[0] if found else len(LONG_FIRST)

    items.sort(key=rank)


@pytest.fixture(scope="session")
def params() -> Parameters:
    return Parameters()


@pytest.fixture(scope="session")
def analytic_run():
    from mtc_mujoco.engines.simulate import simulate

    return simulate("paper", "analytic")


@pytest.fixture(scope="session")
def bondgraph_run():
    from mtc_mujoco.engines.simulate import simulate

    return simulate("paper", "bondgraph")


@pytest.fixture(scope="session")
def mujoco_run():
    from mtc_mujoco.engines.simulate import simulate

    return simulate("paper", "mujoco")


@pytest.fixture(scope="session")
def mujoco_free_run():
    from mtc_mujoco.engines.simulate import simulate

    return simulate("free", "mujoco")


@pytest.fixture(scope="session")
def bondgraph_on_mujoco_grid(mujoco_run):
    """The bond graph sampled on the MuJoCo run's own time grid."""
    from mtc_mujoco.engines.simulate import simulate

    return simulate(
        "paper",
        "bondgraph",
        duration_s=mujoco_run.summary["duration_s"],
        timestep_s=mujoco_run.summary["timestep_s"],
    )
