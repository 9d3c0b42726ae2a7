"""The headers force-plate software writes, read into SI units; every header problem at once;
the model output a trace can be compared with."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco import ArgumentError, read_measurement
from mtc_mujoco.core.measurement import from_arrays
from mtc_mujoco.core.measurement_headers import check_output, measured_output, parse_header
from mtc_mujoco.core.results import TIMESERIES_COLUMNS

TIME = np.arange(5) * 1e-3
FORCE_N = np.array([700.0, 701.0, 699.5, 702.0, 700.5])


@pytest.mark.parametrize(("time_label", "force_label", "factor"), [
    ("Time", "Fz", 1.0),
    ("Time (s)", "Fz [kN]", 1e3),
    ("Time [s]", "Fz (kN)", 1e3),
    ("time_ms", "Force Z (N)", 1.0),
    ("Time (ms)", "FZsum", 1.0),
    ("time_s", "vertical_force_kN", 1e3),
])
def test_force_plate_headers_are_read_in_si(tmp_path, time_label, force_label, factor):
    scale = 1e3 if "ms" in time_label else 1.0
    rows = "\n".join(f"{float(t) * scale!r},{float(f) / factor!r}"
                     for t, f in zip(TIME, FORCE_N, strict=True))
    path = tmp_path / "trial.csv"
    path.write_text(f"{time_label},{force_label}\n{rows}\n")
    m = read_measurement(path)
    # a value divided by 1e3 and multiplied back, and ms to s: a few ulp
    assert_allclose(m.value, FORCE_N, rtol=1e-14)
    assert_allclose(m.time_s, TIME, rtol=1e-14, atol=1e-18)
    assert (m.quantity, m.unit, m.column) == ("vertical_force", "N", force_label)


def test_the_vertical_force_is_chosen_among_the_plate_columns(tmp_path):
    path = tmp_path / "plate.csv"
    path.write_text("Time (s),Fx (N),Fy (N),Fz (N)\n0,1,2,700\n0.001,1,2,701\n")
    assert read_measurement(path).column == "Fz (N)"
    assert read_measurement(path, "Fx (N)").quantity == "fx"


def test_every_header_problem_is_reported_at_once(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("Zeit,Fz (kgf),Fx (stone),Fy\n0,1,2,3\n0.001,1,2,3\n")
    with pytest.raises(ArgumentError) as error:
        read_measurement(path)
    text = str(error.value)
    assert "\n" not in text
    for part in ("no time column", "'Zeit' has no unit", "unit 'kgf' is unknown",
                 "unit 'stone' is unknown", "'Fy' has no unit"):
        assert part in text, part


def test_parse_header_forms():
    assert parse_header("Force Z (N)") == ("vertical_force", "N")
    assert parse_header("GRF z [kN]") == ("vertical_force", "kN")
    assert parse_header("body_height_m") == ("body_height", "m")
    with pytest.raises(ArgumentError, match=r"'Fz \(\)': unit '' is unknown"):
        parse_header("Fz ()")


def test_a_force_plate_trace_is_the_toe_reaction():
    plate = from_arrays(TIME, FORCE_N / 1e3, "vertical_force_kN")
    assert measured_output(plate) == "toe_reaction_force_N"
    check_output(plate, "toe_reaction_force_N", TIMESERIES_COLUMNS)
    with pytest.raises(ArgumentError, match="tendon_force_N is not what the data holds"):
        check_output(plate, "tendon_force_N", TIMESERIES_COLUMNS)
    tendon = from_arrays(TIME, FORCE_N, "tendon_force_N")
    with pytest.raises(ArgumentError, match="the model's tendon_force_N"):
        check_output(tendon, "toe_reaction_force_N", TIMESERIES_COLUMNS)
    # a name that is no model column says nothing of the output: only the dimension counts
    check_output(from_arrays(TIME, FORCE_N, "force_N"), "tendon_force_N", TIMESERIES_COLUMNS)
