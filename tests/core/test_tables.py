"""Quantity tables from the schema (core.tables) and the package's one JSON writer
(core.files.json_text)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.schema import SCHEMA
from mtc_mujoco.core.tables import QuantityRow, cell, quantity_table, row_label


def test_labels_and_formats_are_the_schemas():
    assert row_label(("tendon_force_peak_N",)) == SCHEMA["tendon_force_peak_N"].label
    assert (row_label(("tendon_velocity_max_m_per_s", "tendon_velocity_min_m_per_s"))
            == "max / min tendon speed [m/s]")
    # no shared wording but the unit: both labels, one unit
    assert (row_label(("tendon_force_from_toe_force_N",
                       "tendon_force_from_toe_force_inverted_lever_N"))
            == "T from toe force, 3R / T, lever inverted, R/3 [N]")
    summary = {"tendon_power_max_W": 71.004, "tendon_power_min_W": -70.996}
    assert cell(summary, ("tendon_power_max_W", "tendon_power_min_W")) == "71.00 / -71.00"
    assert cell(summary, ("takeoff_time_s",), missing="–") == "–"
    with pytest.raises(ArgumentError, match="'duration_s' has no label"):
        row_label(("duration_s",))


def test_a_table_has_one_row_per_quantity_and_one_column_per_summary():
    rows = [QuantityRow(("tendon_force_peak_N",), "2600", "3081 ± 667"),
            QuantityRow(("takeoff_time_s",))]
    text = quantity_table(rows, [("a", {"tendon_force_peak_N": 2599.94}),
                                 ("b", {"tendon_force_peak_N": 2527.0, "takeoff_time_s": 0.224})],
                          right_align=True)
    assert text.splitlines() == [
        "| quantity | paper | experiment | a | b |",
        "|---|---|---|---:|---:|",
        "| peak tendon force [N] | 2600 | 3081 ± 667 | 2599.9 | 2527.0 |",
        "| take-off time [s] | - | - | - | 0.2240 |",
    ]


def test_json_text_writes_null_for_what_is_not_finite_and_plain_numbers_for_numpy():
    value = {"a": float("nan"), "b": [1.5, float("inf")], "c": np.float64(2.0),
             "d": np.arange(3), "e": (True, None), "f": np.int64(4)}
    text = json_text(value)
    assert text.endswith("}\n") and "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": None, "b": [1.5, None], "c": 2.0, "d": [0, 1, 2],
                                "e": [True, None], "f": 4}
    assert text == json.dumps(json.loads(text), indent=2) + "\n"  # indent 2, keys in order
    assert math.isnan(value["a"])  # the value itself is left as it was
