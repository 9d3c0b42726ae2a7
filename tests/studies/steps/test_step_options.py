"""The step studies' options: one class each, read by the studies and the command line; the
studies take the object or its fields, and refuse bad fields before any run."""

from __future__ import annotations

import dataclasses

import pytest

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.studies.steps import hill_steps, integrator, timestep
from mtc_mujoco.studies.steps.options import (
    HillStepStudyOptions,
    IntegratorStudyOptions,
    TimestepStudyOptions,
    parse_timesteps,
)


def test_steps_are_read_as_seconds_or_refused():
    assert parse_timesteps("0.001,2.5e-05") == (0.001, 2.5e-05)
    for text, message in (("", "is empty"), ("fast", "comma-separated seconds"),
                          ("0,1e-3", "positive numbers")):
        with pytest.raises(ArgumentError, match=message):
            parse_timesteps(text)


def test_the_studies_read_their_options_and_refuse_before_any_run():
    with pytest.raises(ArgumentError, match="longer than the studied run"):
        timestep.run_study(TimestepStudyOptions(timesteps=(1.0,)))
    with pytest.raises(ArgumentError, match="longer than the studied run"):
        timestep.run_study(timesteps=[1.0])  # the same field as a keyword
    with pytest.raises(ArgumentError, match="unknown argument 'steps'"):
        integrator.run_integrator_study(steps=[8e-4])
    with pytest.raises(ArgumentError, match="repeats"):
        integrator.run_integrator_study(IntegratorStudyOptions(repeats=0))
    with pytest.raises(ArgumentError, match="longer than the studied run"):
        hill_steps.run_step_study(HillStepStudyOptions(timesteps=(10.0,), cases=("rest",)))


def test_rows_are_frozen():
    row = timestep.StudyRow(timestep_s=1e-3, error="diverged")
    assert not row.passed
    with pytest.raises(dataclasses.FrozenInstanceError):
        row.error = ""  # type: ignore[misc]
