"""The fit's files: every key fit.json and estimate.json write is in the schema, one name a
quantity (a run summary's quantity under the summary's own name); the residual bootstrap is
seeded, the same on one worker and on two, and agrees with the Wald interval where the model is
nearly linear; intervals that disagree by more than a fifth are named."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mtc_mujoco.core.measurement import from_arrays
from mtc_mujoco.core.schema import SCHEMA
from mtc_mujoco.core.study_schema import FIT_SCHEMA, SHARED_FIT_KEYS, fit_keys
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.fit.intervals import disagreement
from mtc_mujoco.studies.fit.outputs import estimate, fit
from mtc_mujoco.studies.fit.synthetic import synthetic_trial, write_trial_csv

TRUE = {"force_amplitude_N": 1000.0, "force_frequency_rad_per_s": 5.5}
RANGES = {"force_amplitude_N": (500.0, 1200.0), "force_frequency_rad_per_s": (3.0, 8.0)}
GROUPS = ("parameters", "verdict", "jacobian", "bootstrap", "engines", "failures", "events")


def _tendon_trace(seed: int = 0):
    ts = simulate("paper", "analytic", timestep_s=1e-3, **TRUE).timeseries
    noise = np.random.default_rng(seed).normal(0.0, 5.0, ts["time_s"].size)
    return from_arrays(ts["time_s"], ts["tendon_force_N"] + noise, "tendon_force_N")


def _check_keys(record: dict, top: str) -> None:
    assert set(record) <= set(fit_keys(top)), set(record) - set(fit_keys(top))
    for name in GROUPS:
        entry = record.get(name)
        if name == "parameters":
            for one in entry.values():
                assert set(one) <= set(fit_keys("fit.parameters")), one
        elif isinstance(entry, dict):
            assert set(entry) <= set(fit_keys(f"{top}.{name}")), (name, entry)


def test_one_name_a_quantity():
    # A fit key never takes a summary key's name for another meaning; a name in several groups
    # has one unit; the shared names are the summary's (or Parameters fields).
    from mtc_mujoco.core.parameters import field_names

    # (the run summary's keys: optimal.json's, listed beside them, are another study's file)
    summary = {name for name, key in SCHEMA.items() if key.group != "optimal"}
    units: dict[str, str] = {}
    for key in FIT_SCHEMA:
        assert key.name not in summary, key.name
        assert units.setdefault(key.name, key.unit) == key.unit, key.name
    for group, names in SHARED_FIT_KEYS.items():
        for name in names:
            assert name in SCHEMA or name in field_names(), (group, name)


def test_every_key_of_the_files_is_in_the_schema(tmp_path):
    result = fit(_tendon_trace(), "tendon_force_N", RANGES, engine="analytic",
                 timestep_s=1e-3, starts=0, bootstrap=40, workers=1,
                 engines=("analytic", "bondgraph"), out=tmp_path / "fit")
    record = json.loads((tmp_path / "fit" / "fit.json").read_text())
    _check_keys(record, "fit")
    assert record["engines"]["engines"] == ["analytic", "bondgraph"]
    assert result.bootstrap is not None and record["bootstrap"]["converged"] == 40
    trial = synthetic_trial("mujoco", noise_N=2.0, seed=4, force_amplitude_N=1100.0,
                            force_frequency_rad_per_s=6.0)
    data = write_trial_csv(tmp_path / "trial.csv", trial, headers=("time_s", "Fz_kN"))
    estimate(data, profile=False, starts=0, out=tmp_path / "estimate")
    record = json.loads((tmp_path / "estimate" / "estimate.json").read_text())
    assert set(record) <= set(fit_keys("estimate")), set(record) - set(fit_keys("estimate"))
    assert set(record["peaks"]) <= set(fit_keys("estimate.peaks"))
    _check_keys(json.loads((tmp_path / "estimate" / "fit.json").read_text()), "fit")


def test_the_bootstrap_is_seeded_and_agrees_with_wald_on_a_near_linear_model():
    data = _tendon_trace(seed=1)
    one = fit(data, "tendon_force_N", RANGES, engine="analytic", timestep_s=1e-3, starts=0,
              profile=False, bootstrap=200, workers=1, seed=7)
    two = fit(data, "tendon_force_N", RANGES, engine="analytic", timestep_s=1e-3, starts=0,
              profile=False, bootstrap=200, workers=2, seed=7)
    for name, p in one.parameters.items():
        # One seed, one draw a replicate whatever the workers: the same refits, bit for bit.
        assert p.bootstrap_ci95 == two.parameters[name].bootstrap_ci95
        # Percentile ends of 200 refits: each end's sampling error is about 13 % of the half-
        # width (the 2.5 % quantile from 200 draws of a normal); 30 % is over two of those.
        half = 0.5 * (p.ci95[1] - p.ci95[0])
        assert p.bootstrap_ci95[0] == pytest.approx(p.ci95[0], abs=0.3 * half)
        assert p.bootstrap_ci95[1] == pytest.approx(p.ci95[1], abs=0.3 * half)


def test_intervals_that_disagree_by_more_than_a_fifth_are_named():
    # Wald [9, 11] about 10: a profile [8.7, 11] moves the lower end by 30 % of the half-width.
    assert disagreement("x", 10.0, (9.0, 11.0), (8.85, 11.1), "profile") == ""
    line = disagreement("x", 10.0, (9.0, 11.0), (8.7, 11.0), "profile")
    assert line == "x: the profile interval's ends differ from the Wald's by lower +30 %"
