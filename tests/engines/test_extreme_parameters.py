"""Property-based, over extreme but valid parameter sets: every number written is finite and every
invariant holds, or the run is refused with a one-line message (ValueError before the run,
RuntimeError after it) and nothing is written. Derandomised and bounded, so it stays fast.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.simulate import simulate

SETTINGS = dict(
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def _log(low: float, high: float):
    """Log-uniform floats: extremes a decade apart are as likely as ordinary values."""
    return st.floats(math.log10(low), math.log10(high)).map(lambda e: 10.0**e)


@st.composite
def extreme_parameters(draw, free: bool = False):
    l1 = draw(_log(0.01, 0.3))
    offset = draw(_log(10.0, 5000.0))
    fields = dict(
        toe_to_ankle_m=l1,
        toe_to_heel_m=l1 + draw(_log(1e-5, 0.2)),  # down to a near-degenerate heel arm
        body_mass_kg=draw(_log(1e-2, 1e3)),
        body_weight_N=draw(_log(1.0, 1e4)),
        foot_mass_kg=draw(_log(1e-3, 1.0)),
        junction_mass_kg=draw(_log(0.02, 1.0)),
        muscle_compliance_m_per_N=draw(_log(1e-3, 1.0)),
        tendon_quadratic_stiffness_N_per_m2=draw(_log(1e6, 1e8)),
        tendon_compliance_m_per_N=draw(_log(1e-7, 1e-5)),
        tendon_law=draw(st.sampled_from(["quadratic", "linear"])),
        force_offset_N=offset,
        force_amplitude_N=draw(st.floats(0.0, 1.0)) * offset,
        force_frequency_rad_per_s=draw(_log(2.0, 50.0)),
    )
    if free:
        fields["initial_foot_angle_rad"] = draw(st.floats(-0.7, 0.6))
        fields["initial_body_velocity_m_per_s"] = draw(st.floats(-1.0, 1.0))
    try:
        return Parameters(**fields)
    except ValueError:
        assume(False)  # an invalid set (e.g. the tendon stretch longer than the shank) is no case


def _numbers(value):
    if isinstance(value, dict):
        for item in value.values():
            yield from _numbers(item)
    elif isinstance(value, int | float) and not isinstance(value, bool):
        yield float(value)


def _run_and_check(tmp_path, scenario, engine, params, **options):
    out = tmp_path / "run"
    try:
        result = simulate(scenario, engine, params=params, **options)
        result.write(out)
    except (ValueError, RuntimeError) as refusal:
        message = str(refusal)
        assert message and "\n" not in message, message  # one line
        assert not out.exists() or not any(out.iterdir())
        return

    def refuse(constant):
        raise AssertionError(f"summary.json holds {constant}")

    summary = json.loads((out / "summary.json").read_text(), parse_constant=refuse)
    assert all(math.isfinite(v) for v in _numbers(summary))
    assert None not in summary.values()
    with open(out / "timeseries.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    ts = {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}
    assert all(np.all(np.isfinite(c)) for c in ts.values())
    _check_invariants(summary, ts, params)


def _check_invariants(summary, ts, params):
    """The invariants as docs/reference/errors.md states them, recomputed from the written files."""
    angle = ts["foot_angle_rad"]
    travel = float(np.max(np.abs(np.diff(angle)))) if len(angle) > 1 else 0.0
    assert np.all(angle >= -math.pi / 4)
    assert np.all(angle <= params.plantarflexion_limit_rad + travel)
    weight = params.body_weight_N
    if summary["scenario"] == "paper":
        # The held plate: R = W, within the foot's weight leak on MuJoCo plus 5 % of the load
        # through the ankle, W + T_max (the soft loop closure's ringing).
        leak = params.foot_mass_kg * params.gravity_m_per_s2 if summary["engine"] == "mujoco" else 0
        allowance = 0.05 * (weight + np.max(ts["tendon_force_N"]))
        assert leak <= 0.05 * weight
        assert np.max(np.abs(ts["toe_reaction_force_N"] - weight)) <= leak + allowance
    else:
        assert len(ts["time_s"]) >= 2  # a stance phase
        if "energy_closure_relative" in summary:
            assert summary["energy_closure_relative"] <= 2e-2
        if summary.get("takeoff_reason") == "none":
            assert "jump_height_m" not in summary and "tendon_force_at_takeoff_N" not in summary


@settings(max_examples=20, **SETTINGS)
@given(extreme_parameters())
def test_closed_form(tmp_path_factory, params):
    _run_and_check(tmp_path_factory.mktemp("cf"), "paper", "analytic", params, timestep_s=1e-3)


@settings(max_examples=12, **SETTINGS)
@given(extreme_parameters())
def test_mujoco_paper(tmp_path_factory, params):
    _run_and_check(tmp_path_factory.mktemp("mp"), "paper", "mujoco", params)


@settings(max_examples=12, **SETTINGS)
@given(extreme_parameters(free=True))
def test_mujoco_free(tmp_path_factory, params):
    _run_and_check(tmp_path_factory.mktemp("mf"), "free", "mujoco", params)


@pytest.mark.parametrize(
    "fields",
    [
        {"toe_to_heel_m": 0.1500001},  # the probe's near-degenerate heel arm
        {"toe_to_ankle_m": 0.01, "initial_foot_angle_rad": -0.7},
    ],
)
def test_bond_graph_free_extremes(tmp_path, fields):
    # The free graph costs ~10 ms a sample under load, so its extremes are listed, not drawn.
    _run_and_check(tmp_path, "free", "bondgraph", Parameters(**fields), timestep_s=1e-3)
