"""A sensitivity analysis takes one run specification and one options object (or their fields,
by keyword or by the older positions); its rows are typed; what it writes is in the schema."""

from __future__ import annotations

import csv
import dataclasses
import json

import pytest

from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.study_schema import study_keys
from mtc_mujoco.studies.sensitivity.analysis import (
    SensitivityOptions,
    SensitivityRow,
    run_sensitivity,
)

RANGES = [("body_mass_kg", 30.0, 60.0), ("force_amplitude_N", 800.0, 1300.0)]


def test_the_spec_and_options_are_the_positional_call(tmp_path):
    positional = run_sensitivity("paper", "analytic", "morris", RANGES, 4,
                                 ["tendon_force_peak_N"], tmp_path / "a", progress=False)
    options = SensitivityOptions(method="morris", samples=4, outputs=("tendon_force_peak_N",))
    typed = run_sensitivity(RunSpec(scenario="paper", engine="analytic"), ranges=RANGES,
                            out=tmp_path / "b", options=options, progress=False)
    assert typed.rows == positional.rows  # the same design and seed: the same indices
    assert all(isinstance(row, SensitivityRow) for row in typed.rows)
    assert [row.parameter for row in typed.rows] == ["body_mass_kg", "force_amplitude_N"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        typed.ran = 0  # type: ignore[misc]
    for name in ("sensitivity.csv", "sweep.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_every_key_it_writes_is_in_the_schema(tmp_path):
    run_sensitivity("paper", "analytic", ranges=RANGES, out=tmp_path, method="sobol", samples=2,
                    outputs=["tendon_force_peak_N"], progress=False)
    with open(tmp_path / "sensitivity.csv", newline="") as handle:
        header = next(csv.reader(handle))
    assert set(header) <= set(study_keys("sensitivity.csv"))
    record = json.loads((tmp_path / "sweep.json").read_text())
    assert set(record) <= set(study_keys("sweep.json"))
    assert {"method", "ranges", "samples", "seed"} <= set(record)
