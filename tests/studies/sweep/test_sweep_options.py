"""A sweep takes one run specification and one options object, or their fields as keywords;
what it writes is named in the schema; its report is frozen; a variant has one key."""

from __future__ import annotations

import dataclasses
import json

import pytest

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.schema import SCHEMA
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.study_schema import study_keys
from mtc_mujoco.studies.sweep import run as sweep
from mtc_mujoco.studies.sweep.grid import variant_key
from mtc_mujoco.studies.sweep.keys import store_key
from mtc_mujoco.studies.sweep.options import SweepOptions

SPECS = [("body_mass_kg", [30.0, 50.0])]


def test_a_spec_and_options_are_the_keyword_sweep(tmp_path):
    by_keywords = sweep.run_sweep("paper", "analytic", SPECS, tmp_path / "a", plots=None,
                                  threads=1, force_amplitude_N=1200.0)
    spec = RunSpec(scenario="paper", engine="analytic", overrides={"force_amplitude_N": 1200.0})
    by_objects = sweep.run_sweep(spec, specs=SPECS, out=tmp_path / "b",
                                 options=SweepOptions(plots=None, threads=1))
    # the same variants and settings: the same rows, byte for byte
    csv_a, csv_b = (tmp_path / name / "sweep.csv" for name in "ab")
    assert csv_a.read_bytes() == csv_b.read_bytes()
    assert dataclasses.replace(by_keywords, csv_path=by_objects.csv_path) == by_objects
    with pytest.raises(dataclasses.FrozenInstanceError):
        by_objects.ran = 0  # type: ignore[misc]
    with pytest.raises(ArgumentError, match="unknown argument 'nope' of the sweep's options"):
        SweepOptions().replace(nope=1)
    with pytest.raises(ArgumentError, match="^give out, the sweep.s folder"):
        sweep.run_sweep(spec, specs=SPECS)


def test_every_key_a_sweep_writes_is_in_the_schema(tmp_path):
    sweep.run_sweep("free", "bondgraph", [("body_mass_kg", [40.0])], tmp_path, plots=None,
                    timestep_s=0.01, threads=1, backend="cpu", counter_movement=True)
    record = json.loads((tmp_path / "sweep.json").read_text())
    assert set(record) <= set(study_keys("sweep.json")), set(record) - set(study_keys("sweep.json"))
    header = (tmp_path / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "body_mass_kg"  # the swept field, a Parameters field
    own = set(study_keys("sweep.csv"))
    assert all(name in SCHEMA or name in own for name in header[1:]), header


def test_one_key_of_a_variant_however_its_values_are_written():
    names = ["body_mass_kg", "tendon_law"]
    a = {"body_mass_kg": 30, "tendon_law": "linear"}
    b = {"body_mass_kg": "30.0", "tendon_law": "linear"}  # as a CSV cell reads
    assert variant_key(a, names) == variant_key(b, names) == ("30.0", "linear")
    config = {"engine": "analytic", "scenario": "paper", "parameters": names}
    # the store's key holds the variant's key with the sweep's settings
    assert json.loads(store_key(config, a, names))[3] == [list(p) for p in zip(
        names, variant_key(a, names), strict=True)]
    assert store_key(config, a, names) == store_key(config, b, names)
