"""The summary schema (core.schema): every key a run reports is listed once with its unit, and
the sweep CSV, the command line's table and the DataFrame of a summary read it."""

from __future__ import annotations

import pytest

import mtc_mujoco
from mtc_mujoco.core.schema import SCHEMA, SUMMARY_SCHEMA, summary_keys, table_keys
from mtc_mujoco.studies.sweep.table import columns_for

# SI suffix -> the unit the schema must state for it
SUFFIX_UNITS = {"_N": "N", "_Nm": "N m", "_mm": "mm", "_m": "m", "_s": "s", "_J": "J", "_W": "W",
                "_rad": "rad", "_m_per_s": "m/s"}


def test_each_key_once_with_the_unit_its_name_says():
    names = [key.name for key in SUMMARY_SCHEMA]
    assert len(names) == len(set(names))
    for key in SUMMARY_SCHEMA:
        suffix = max((s for s in SUFFIX_UNITS if key.name.endswith(s)), key=len, default=None)
        if suffix is not None:
            assert key.unit == SUFFIX_UNITS[suffix], key.name
        assert key.meaning, key.name


@pytest.mark.parametrize(
    ("scenario", "engine", "pivot"),
    [("paper", "analytic", "ankle"), ("paper", "mujoco", "toe"), ("free", "mujoco", "toe"),
     ("free", "bondgraph", "toe")],
)
def test_a_runs_summary_holds_the_schemas_keys_in_order(scenario, engine, pivot):
    summary = mtc_mujoco.simulate(scenario, engine, pivot=pivot).summary
    keys = [k for k in summary if k != "parameters"]
    expected = [k for k in summary_keys(engine, scenario, pivot) if k in summary]
    assert keys == expected
    assert set(keys) <= set(SCHEMA)


def test_the_sweep_columns_and_the_table_come_from_the_schema():
    columns = columns_for(["body_mass_kg"], "mujoco", "free")
    assert columns == ["body_mass_kg", "error", *summary_keys("mujoco", "free")]
    assert all(key.label and key.fmt for key in table_keys())


def test_summary_frame_gives_units_and_meanings(analytic_run):
    frame = analytic_run.summary_frame()
    assert frame.loc["tendon_force_peak_N", "unit"] == "N"
    assert frame.loc["tendon_force_peak_N", "value"] == analytic_run.summary["tendon_force_peak_N"]
    assert "parameters" not in frame.index
