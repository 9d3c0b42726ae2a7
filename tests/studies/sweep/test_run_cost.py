"""The cheaper paths of one run and of a sweep against the plain ones they stand in for, value
for value (bits, bytes, messages): the tendon force with its zero terms left out, the
checks' whole-series passes, `Parameters.replace` checking only what it changes, the sweep's
keys built from one encoded head, and the CSV export kept as text rather than read back.
No timing is taken here (`mtc-mujoco bench` prints the figures)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mtc_mujoco.core import invariants
from mtc_mujoco.core.errors import ArgumentError, ResultRefused
from mtc_mujoco.core.parameters import Parameters, field_names
from mtc_mujoco.engines.mujoco import measure
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.sweep import run as sweep
from mtc_mujoco.studies.sweep.keys import store_key, store_keys, sweep_config
from mtc_mujoco.studies.sweep.store import _csv_text, open_store


def _all_terms(length: np.ndarray, pieces: np.ndarray) -> np.ndarray:
    """The tendon force with every term added, as `measure._tendon_force` adds them."""
    force = np.zeros(length.shape)
    for dead, a, b, c in pieces.transpose(1, 2, 0)[:, :, :, None]:
        x = np.maximum(length - dead, 0.0)
        force = force + a * x + b * x**2 + c * x**3
    return force


@pytest.mark.parametrize("coefficients", [(0.0, 3.9e6, 0.0), (3.3e5, 0.0, 0.0),
                                          (-2.0e3, 5.0e6, -1.0e7), (0.0, 0.0, 0.0)])
def test_tendon_force_without_its_zero_terms_is_the_same(coefficients):
    """A zero coefficient's term adds exactly +0, so leaving it out changes no bit, for any
    sign of the others; a stretch past the bound or a NaN takes every term (0 x inf is NaN)."""
    rng = np.random.default_rng(3)
    length = 0.25 + rng.uniform(-0.01, 0.04, size=(3, 200))
    length[0, :5] = 0.25  # exactly at the dead band: x = +0
    pieces = np.array([[[0.25, *coefficients]]] * 3)
    for case in ("plain", "huge", "nan"):
        if case == "huge":
            length[1, 7] = 1e103  # x^3 overflows: 0 x inf = NaN with every term
        if case == "nan":
            length[2, 9] = np.nan
        force = np.empty_like(length)
        with np.errstate(over="ignore", invalid="ignore"):  # 0 x inf, as MuJoCo's law gives
            measure._tendon_force_into(force, length, pieces)
            expected = _all_terms(length, pieces)
        assert np.array_equal(force, expected, equal_nan=True), case
        assert np.array_equal(np.signbit(force), np.signbit(expected)), case


def test_a_sum_that_overflows_is_not_a_refusal():
    """The checks sum the finite values at once; a sum past the doubles' range goes on to the
    exact test, which finds every value finite (and still names a bad one)."""
    run = simulate("paper", "mujoco")
    summary = dict(run.summary, tendon_force_peak_N=1.7e308, toe_moment_peak_Nm=1.7e308)
    series = {name: np.array(column) for name, column in run.timeseries.items()}
    series["muscle_force_N"][:] = 1.7e308
    assert not invariants._all_finite_floats(summary)  # the quick pass gives up ...
    with np.errstate(over="ignore", invalid="ignore"):
        assert not invariants._sum_is_finite(series.values())
        invariants._check_finite(summary, series)  # ... and the exact one refuses nothing
        series["body_height_m"][3] = -np.inf
        with pytest.raises(ResultRefused, match=r"body_height_m \(first at sample 3\)"):
            invariants._check_finite(summary, series)


def test_series_checked_at_their_extremes_decide_as_sample_by_sample():
    """The foot's range and a constant balance are tested at the series' extremes first; the
    verdict is the sample-by-sample one, up to the first sample past the limit."""
    params = Parameters()
    limit = params.plantarflexion_limit_rad
    travel = np.linspace(0.0, limit, 50)
    step = travel[1]
    invariants._check_foot_angle(params, travel)  # within the limit itself
    # past it by up to the largest step (the one that crossed it), and no further
    invariants._check_foot_angle(params, np.append(travel, limit + 0.9 * step))
    with pytest.raises(ResultRefused, match="foot angle reached"):
        invariants._check_foot_angle(params, np.append(travel, limit + np.array([0.9, 1.8]) * step))
    with pytest.raises(ResultRefused, match="foot angle reached"):
        invariants._check_foot_angle(params, np.append(travel, np.nan))
    run = simulate("paper", "mujoco")
    weight = params.body_weight_N
    allowance = invariants.BALANCE_ALLOWANCE_FRACTION * (
        weight + float(np.max(run.timeseries["tendon_force_N"])))
    tolerance = invariants.foot_weight_leak_N("mujoco", params) + allowance
    for offset, held in ((0.999, True), (1.001, False), (-0.999, True), (-1.001, False)):
        series = dict(run.timeseries)
        reaction = np.full_like(series["toe_reaction_force_N"], weight)
        reaction[17] = weight + offset * tolerance
        series["toe_reaction_force_N"] = reaction
        if held:
            invariants._check_held_plate("mujoco", "toe", params, series)
        else:
            with pytest.raises(ResultRefused, match="toe reaction off R = W"):
                invariants._check_held_plate("mujoco", "toe", params, series)


@pytest.mark.parametrize("changes", [
    {"body_mass_kg": 55.0}, {"body_mass_kg": 55, "gravity_m_per_s2": 9.81},
    {"body_weight_N": 450.0}, {"tendon_law": "thelen", "toe_to_heel_m": 0.21},
    {"muscle_model": "hill", "hill_activation": "maximal"},
])
def test_replace_is_a_new_parameter_set(changes):
    """`replace` checks only the fields it changes (and W = m g): the same object, and its
    as_dict, as building one from every field; also after a change of weight or gravity."""
    for start in (Parameters(), Parameters(body_weight_N=500.0), Parameters(gravity_m_per_s2=9.7)):
        weight_given, gravity_given = start.given_weight()
        values = start.as_dict()
        if not weight_given:
            values["body_weight_N"] = None
        if not gravity_given:
            values["gravity_m_per_s2"] = None
        try:
            made = Parameters(**{**values, **changes})
        except ArgumentError as refusal:  # (a weight and a gravity both given disagree)
            with pytest.raises(ArgumentError) as replaced_refusal:
                start.replace(**changes)
            assert str(replaced_refusal.value) == str(refusal)
            continue
        replaced = start.replace(**changes)
        assert replaced == made and replaced.given_weight() == made.given_weight()
        assert list(replaced.as_dict().items()) == list(made.as_dict().items())
        assert list(replaced.as_dict()) == field_names()


@pytest.mark.parametrize("changes", [
    {"body_mass_kg": -1.0}, {"tendon_law": "cubic"}, {"toe_to_heel_m": 0.1},
    {"force_amplitude_N": -1.0}, {"body_mass_kg": float("nan")}, {"shank_length_m": True},
])
def test_replace_refuses_as_a_new_parameter_set_does(changes):
    with pytest.raises(ArgumentError) as built:
        Parameters(**changes)
    with pytest.raises(ArgumentError) as replaced:
        Parameters().replace(**changes)
    assert str(replaced.value) == str(built.value)


def test_store_keys_are_each_variants_key():
    base = sweep.make_plan("paper", "mujoco", counter_movement=False, body_weight_N=420.0)
    specs = [("body_mass_kg", [30, 42.5, 60.0]), ("tendon_law", ["quadratic", "thelen"]),
             ("force_amplitude_N", [800.0, 1.0e3])]
    names = [name for name, _ in specs]
    grid = sweep.expand_grid(specs)
    config = sweep_config(base, names)
    assert store_keys(config, grid, names) == [store_key(config, v, names) for v in grid]
    assert store_keys(config, grid, []) == [store_key(config, {}, [])] * len(grid)
    json.loads(store_keys(config, grid, names)[0])  # (and the text is JSON)


def test_the_csv_is_the_databases_export(tmp_path):
    """Kept as text batch by batch, the CSV is byte for byte what the database exports, while
    it runs, at its end and when it is resumed."""
    out = tmp_path / "s"
    specs = [("force_amplitude_N", [900.0 + 50.0 * k for k in range(9)])]
    first = sweep.run_sweep("paper", "analytic", specs[:1] and [(specs[0][0], specs[0][1][:5])],
                            out, threads=1, batch=2, plots=None)
    assert first.ran == 5
    again = sweep.run_sweep("paper", "analytic", specs, out, threads=1, batch=2, plots=None)
    assert (again.ran, again.skipped) == (4, 5)
    base = sweep.make_plan("paper", "analytic")
    columns = sweep.columns_for(["force_amplitude_N"], "analytic", "paper")
    store = open_store(out, sweep_config(base, ["force_amplitude_N"]), columns,
                       ["force_amplitude_N"])
    try:
        exported = _csv_text(columns, store.cells())
        assert (out / sweep.CSV_NAME).read_bytes() == exported
        store.append(["k1"], [["1234.5", *[""] * (len(columns) - 1)]])
        store.export()
        assert (out / sweep.CSV_NAME).read_bytes() == _csv_text(columns, store.cells())
        assert len(store.cells()) == 10
    finally:
        store.close()
    assert math.isclose(sweep.read_sweep_csv(out / sweep.CSV_NAME)[-1]["force_amplitude_N"],
                        1234.5, rel_tol=0.0)  # (exact: the cell's own text read back)


def test_unread_fields_are_found_once_per_choice_set():
    """`unread_by` asks `fields_read` once per set of choices; the answer is the union over
    every variant's own."""
    from mtc_mujoco.core.reads import fields_read, unread_by
    from mtc_mujoco.engines.registry import REGISTRY

    reads = REGISTRY["mujoco"].capabilities.reads
    variants = [Parameters(tendon_law=law, body_mass_kg=m, muscle_model=muscle)
                for law in ("quadratic", "linear", "thelen") for m in (40.0, 50.0)
                for muscle in ("eq1", "hill")]
    names = ["tendon_quadratic_stiffness_N_per_m2", "tendon_compliance_m_per_N", "body_mass_kg",
             "hill_max_isometric_force_N", "thelen_max_force_N"]
    union = sorted({n for p in variants for n in set(names) - fields_read(reads, "paper", p)})
    assert unread_by(reads, "paper", variants, names) == union
    assert len(union) == 4  # all but the mass go unread by some variant


def test_the_command_line_sweep_is_named_as_such():
    from mtc_mujoco.studies.bench import suite as benchmark

    figures = {"variants": 10_000, "failed": 0, "wall_s": 8.0, "steps": 2_290_000,
               "bare_rate": 150_000.0, "bare_all_cores_rate": 280_000.0, "threads": 2}
    assert "run_sweep in this process" in benchmark._sweep_lines(figures, "free")[0]
    lines = benchmark._sweep_lines({**figures, "command_line": True}, "paper")
    # 2.29e6 steps in 8 s: 286,250 steps/s against 2 x 150,000: 0.954
    assert "all in from the command line (process start to exit): 8.00 s" in lines[0]
    assert "ratio sweep / (2 x bare) 0.954 (target >= 0.8): met" in lines[2]
