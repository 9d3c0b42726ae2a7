"""Recordings in: CSV, OpenSim .mot and C3D read into one Measurement (SI units, the centre of
pressure, the history), the sign rule, the zero-lag low-pass filter, resampling, and every bad
file refused in one line."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from recordings import write_c3d, write_csv, write_mot

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.measurement import from_arrays
from mtc_mujoco.core.measurement_readers import read_measurement

RATE_HZ = 1000.0
TIME = np.arange(500) / RATE_HZ
FORCE = 400.0 + 300.0 * np.sin(5.5 * TIME)  # N


def test_csv_in_kilonewtons_reads_as_newtons_with_its_history(tmp_path):
    path = write_csv(tmp_path / "a.csv", TIME, {"vertical_force_kN": FORCE / 1e3,
                                               "cop_x_mm": np.full(TIME.size, 12.0),
                                               "cop_y_mm": np.full(TIME.size, -4.0)})
    m = read_measurement(path)
    assert m.name == "vertical_force_N" and m.unit == "N" and m.column == "vertical_force_kN"
    # kN -> N is a factor of 1000: one multiplication of the read value, ~1 ulp from FORCE.
    assert_allclose(m.value, FORCE, rtol=4e-16, atol=0)
    assert_array_equal(m.time_s, TIME)  # repr round-trips exactly
    assert_allclose(m.cop_m, [[0.012, -0.004]] * TIME.size, rtol=1e-15)
    assert m.cop_axes == ("x", "y")
    assert any("kN to N" in line for line in m.history)
    assert m.rate_hz == pytest.approx(RATE_HZ, rel=1e-12) and m.uniform


def test_pound_force_is_the_avoirdupois_pound_under_standard_gravity(tmp_path):
    path = write_csv(tmp_path / "a.csv", TIME, {"force_lbf": np.full(TIME.size, 100.0)})
    # 1 lbf = 0.45359237 kg x 9.80665 m/s^2 = 4.4482216152605 N (both exact by definition).
    assert_allclose(read_measurement(path).value, 444.82216152605, rtol=1e-15)


def test_mot_reads_the_vertical_force_and_its_centre_of_pressure(tmp_path):
    path = write_mot(tmp_path / "a.mot", TIME, {
        "ground_force_vx": np.zeros(TIME.size), "ground_force_vy": FORCE,
        "ground_force_px": np.full(TIME.size, 0.1), "ground_force_pz": np.full(TIME.size, 0.2)})
    m = read_measurement(path)  # no column: the one *_vy label (OpenSim's Y is up)
    assert m.column == "ground_force_vy" and m.unit == "N"
    assert_array_equal(m.value, FORCE)  # N by OpenSim's convention: read as written
    assert m.cop_axes == ("x", "z")
    assert_array_equal(m.cop_m, [[0.1, 0.2]] * TIME.size)


def test_c3d_fz_and_its_centre_of_pressure_agree_with_ezc3d(tmp_path):
    # A type-2 plate: forces in N, moments in N mm, origin (a, b, c) = (3, -2, -40) mm. The
    # centre of pressure is checked against ezc3d's own force-platform module, a separate
    # implementation of the same C3D formula.
    import ezc3d

    fx, fy = 0.1 * FORCE, -0.05 * FORCE
    mx, my = 30.0 * FORCE + 5.0, -46.0 * FORCE
    path = write_c3d(tmp_path / "a.c3d", RATE_HZ, FORCE, fx=fx, fy=fy, mx=mx, my=my,
                     origin_mm=(3.0, -2.0, -40.0))
    m = read_measurement(path)
    # ezc3d writes analogs as 32-bit floats: each sample within half an ulp, 2^-24 relative.
    assert_allclose(m.value, FORCE, rtol=2.0**-24, atol=0)
    assert_array_equal(m.time_s, TIME)  # sample / ANALOG:RATE, from 0
    platform = ezc3d.c3d(str(path), extract_forceplat_data=True)["data"]["platform"][0]
    theirs = platform["center_of_pressure"][:2].T * 1e-3  # mm, lab axes = plate axes here
    # Both compute from the same float32 channels in float64: rounding-level agreement.
    assert_allclose(m.cop_m, theirs, rtol=1e-12, atol=1e-15)


def test_negative_force_is_refused_unless_flipped(tmp_path):
    path = write_csv(tmp_path / "a.csv", TIME, {"fz_N": -FORCE})
    with pytest.raises(ArgumentError, match="negative mean.*flip_sign"):
        read_measurement(path)
    m = read_measurement(path, flip_sign=True)
    assert_array_equal(m.value, FORCE)  # -(-x) is exact
    assert any("sign flipped" in line for line in m.history)


def test_lowpass_has_no_lag_and_halves_a_sine_at_its_cutoff():
    # A Butterworth filter is 1/sqrt(2) in amplitude at its cut-off (bilinear design prewarped
    # there); run forwards and backwards the response is its square, 1/2, with no phase shift.
    t = np.arange(4000) / RATE_HZ
    m = from_arrays(t, 1000.0 + np.sin(2 * np.pi * 50.0 * t), "force_N").lowpass(50.0)
    middle = slice(1000, 3000)  # away from the ends' transients
    ac = m.value[middle] - 1000.0
    amplitude = np.sqrt(2.0 * np.mean(ac**2))
    assert amplitude == pytest.approx(0.5, rel=1e-3)  # 1e-3: 40 whole periods, no edge left
    lag = np.dot(ac, np.cos(2 * np.pi * 50.0 * t[middle])) / np.dot(ac, ac)
    assert abs(lag) < 1e-6  # zero phase: no cosine component (numerical rounding only)
    slow = from_arrays(t, 1000.0 + np.sin(2 * np.pi * 2.0 * t), "force_N").lowpass(50.0)
    # 2 Hz against a 50 Hz cut-off: |H|^2 = 1 / (1 + (2/50)^16) differs from 1 by 6e-23.
    assert_allclose(slow.value[middle], 1000.0 + np.sin(2 * np.pi * 2.0 * t[middle]), atol=1e-9)
    assert "order-4 Butterworth, cut-off 50 Hz" in m.history[-1]


def test_lowpass_refuses_a_cutoff_above_nyquist_and_uneven_times():
    m = from_arrays(TIME, FORCE, "force_N")
    with pytest.raises(ArgumentError, match="below half the sampling rate"):
        m.lowpass(600.0)
    uneven = from_arrays(np.r_[TIME[:-1], TIME[-1] + 0.01], FORCE, "force_N")
    with pytest.raises(ArgumentError, match="not evenly spaced"):
        uneven.lowpass(50.0)


def test_resampling_is_linear_or_natural_cubic_and_never_extrapolated():
    m = from_arrays(TIME, 2.0 + 3.0 * TIME, "force_N")
    times = np.linspace(0.0, TIME[-1], 37)
    # A straight line is reproduced exactly by both schemes (a natural spline of a line is it).
    assert_allclose(m.resampled(times).value, 2.0 + 3.0 * times, rtol=1e-14)
    assert_allclose(m.resampled(times, "cubic").value, 2.0 + 3.0 * times, rtol=1e-12)
    with pytest.raises(ArgumentError, match="never extrapolated"):
        m.resampled([0.0, TIME[-1] + 1e-3])


def test_time_zero_drops_the_samples_before_it():
    m = from_arrays(TIME, FORCE, "force_N").shifted(0.1)
    assert m.time_s[0] == 0.0 and m.samples == TIME.size - 100
    assert_array_equal(m.value, FORCE[100:])


@pytest.mark.parametrize(
    "text, message",
    [
        ("force_N\n1.0\n2.0\n", "no time column"),
        ("time_s,force_N\n0.0,1.0\n0.002,2.0\n0.001,3.0\n", "time is not increasing"),
        ("time_s,force_N\n0.0,1.0\n0.001,nan\n", "every value must be a finite number"),
        ("time_s,force_N\n0.0,1.0\n0.001,inf\n", "every value must be a finite number"),
        ("time_s,force_N\n0.0,1.0\n0.001,\n", "every value must be a finite number"),
        ("time_s,force_stone\n0.0,1.0\n0.001,2.0\n", "'stone' is not a unit the package knows"),
        ("time_s,force_N\n0.0,1.0\n0.001,x\n", "is not a number"),
        ("Time (h),force_N\n0.0,1.0\n0.001,2.0\n", "unit 'h' is unknown"),
    ],
)
def test_bad_csv_is_refused_in_one_line(tmp_path, text, message):
    (tmp_path / "a.csv").write_text(text)
    with pytest.raises(ArgumentError, match=message) as error:
        read_measurement(tmp_path / "a.csv")
    assert "\n" not in str(error.value)


def test_missing_column_and_c3d_without_platforms_are_refused(tmp_path):
    path = write_csv(tmp_path / "a.csv", TIME, {"a_N": FORCE, "b_N": FORCE})
    with pytest.raises(ArgumentError, match="2 value columns"):
        read_measurement(path)
    with pytest.raises(ArgumentError, match="no column 'c_N'"):
        read_measurement(path, "c_N")
    bare = write_c3d(tmp_path / "bare.c3d", RATE_HZ, FORCE, platforms=False)
    with pytest.raises(ArgumentError, match="no force-platform data"):
        read_measurement(bare)
    kilo = write_c3d(tmp_path / "kilo.c3d", RATE_HZ, FORCE, units=("N", "N", "kgf", "Nmm",
                                                                   "Nmm", "Nmm"))
    with pytest.raises(ArgumentError, match="unit 'kgf' is unknown"):
        read_measurement(kilo)
    with pytest.raises(ArgumentError, match="platform must be a number from 1 to 1"):
        read_measurement(write_c3d(tmp_path / "b.c3d", RATE_HZ, FORCE), platform=2)
