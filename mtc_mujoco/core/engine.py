"""The engine protocol: what every engine of `mtc_mujoco.engines` provides to the registry."""

from __future__ import annotations

from typing import Protocol

from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import Capabilities, RunPlan
from mtc_mujoco.core.results import Result


class Engine(Protocol):
    """An engine: its name, what it can run, its default step, and `run(plan) -> Result`."""

    name: str
    capabilities: Capabilities

    def default_timestep_s(self, scenario: str, params: Parameters) -> float:
        """The step [s] a plan gets when none is given (before any stability bound)."""
        ...

    def stability_limit_s(self, scenario: str, params: Parameters,
                          drive: Drive = EQUATION_ONE) -> float:
        """The largest step [s] the engine accepts for these parameters and this drive (inf: no
        bound; a drive table can ask for more force than Eq. 1, so the bound reads it)."""
        ...

    def run(self, plan: RunPlan) -> Result:
        """Run the plan; returns a Result (summary, time series, extras)."""
        ...
