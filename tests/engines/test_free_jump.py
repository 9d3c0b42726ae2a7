"""The free reading: bond graph with the real geometry against MuJoCo, up to take-off.

Real engines, no mocks. Each engine pair runs once per module (Table 1 from rest, and the
counter-movement start); the load finding bisects with MuJoCo (fast) and checks the result
with one bond-graph run.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from mtc_mujoco.core import geometry as free_geometry
from mtc_mujoco.core import takeoff
from mtc_mujoco.core.energy import energy_balance
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.reference import PAPER_PEAK_TENDON_FORCE_N
from mtc_mujoco.engines.graphs import free_graph
from mtc_mujoco.engines.mujoco.measure import _mass_matrix, takeoff_index
from mtc_mujoco.engines.mujoco.model import build_model
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.compare.engines import compare
from mtc_mujoco.studies.free_jump import load_finding

COUNTER_MOVEMENT = {"initial_foot_angle_rad": -0.17, "initial_body_velocity_m_per_s": -0.3}


@pytest.fixture(scope="module")
def rest_pair():
    return compare("free")


@pytest.fixture(scope="module")
def cm_pair():
    return compare("free", **COUNTER_MOVEMENT)


@pytest.fixture(scope="module", params=["rest", "counter_movement"])
def pair(request, rest_pair, cm_pair):
    return rest_pair if request.param == "rest" else cm_pair


def test_graph_structure_and_causality():
    g = free_graph.build(Parameters())
    report = g.causality
    # The body and the slot pin are tied to the plate's rotation by the rigid loop: derivative
    # causality, solved by the library; the plate, the bead and both springs integrate.
    assert sorted(report.derivative) == ["I_body", "I_pin_x"]
    assert sorted(report.integral) == sorted(free_graph.PREFERRED_ORDER)
    assert not report.algebraic_loops
    mtfs = [name for name, el in g.elements.items() if el.kind == "MTF"]
    assert len(mtfs) == 8 and not [el for el in g.elements.values() if el.kind == "TF"]


def test_same_mechanism_and_start_as_mujoco():
    # Exact (1e-12): the same numbers computed two ways, no integration in between.
    for overrides in ({}, COUNTER_MOVEMENT):
        params = Parameters().replace(**overrides)
        model = build_model("free", params=params)
        mass = _mass_matrix(model)
        assert free_geometry.plate_inertia_about_toe_kg_m2(params) == pytest.approx(
            mass[0, 0], rel=1e-12
        )
        # the tibia's slider carries the body, the pin and the junction bead (both hang from
        # the tibia); the bead's own sliders are relative to it, so they couple by its mass
        bead = params.junction_mass_kg
        vertical = params.body_mass_kg + params.ankle_slot_mass_kg + bead
        assert mass[1, 1] == pytest.approx(vertical, rel=1e-12)
        assert mass[1, 4] == pytest.approx(bead, rel=1e-12) and mass[1, 3] == 0.0
        foot = model.body("foot").id
        assert model.body_mass[foot] == pytest.approx(params.foot_mass_kg)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
        mujoco.mj_forward(model, data)
        start = free_geometry.free_start(params)
        junction = data.site("junction").xpos[[0, 2]]
        assert np.allclose(junction, start.junction_xz_m, atol=1e-12)
        gap = data.site("ankle_tibia").xpos - data.site("ankle").xpos
        assert np.linalg.norm(gap) < 1e-12
        achilles = data.ten_length[model.tendon("achilles").id]
        assert achilles - params.tendon_slack_length_m == pytest.approx(
            start.tendon_elongation_m, abs=1e-12
        )


def test_engines_agree_up_to_takeoff(pair):
    rows, results = pair
    by_column = {r.column: r for r in rows}
    # The tolerances: body height 1 mm, tendon force 1 % of its peak, take-off time 2 ms,
    # jump height 2 % (see mtc_mujoco.studies.compare.engines.FREE_TOLERANCES for the rest and why).
    assert by_column["body_height_m"].max_abs <= 1e-3
    assert by_column["tendon_force_N"].relative <= 1e-2
    assert by_column["takeoff_time_s"].max_abs <= 2e-3
    assert by_column["jump_height_m"].relative <= 2e-2
    failed = [r.column for r in rows if not r.passed]
    assert not failed, failed
    m, b = results["mujoco"].summary, results["bondgraph"].summary
    assert m["takeoff_reason"] == b["takeoff_reason"] != "none"
    for result in results.values():  # both series end at the take-off sample
        assert result.timeseries["time_s"][-1] == pytest.approx(result.summary["takeoff_time_s"])


def test_energy_bookkeeping_closes(pair):
    # Muscle work = kinetic + gravity + tendon + muscle-spring energy gained + losses; losses
    # within 1 % of the work (the graph has none but quadrature; MuJoCo's are its step error).
    _, results = pair
    for result in results.values():
        balance = energy_balance(result.timeseries)
        gains = sum(v for k, v in balance.items() if k.endswith("_gain_J"))
        assert balance["muscle_work_J"] == pytest.approx(gains + balance["losses_J"], rel=1e-12)
        assert balance["closure_relative"] < 1e-2
        assert result.summary["energy_closure_relative"] == pytest.approx(
            balance["closure_relative"]
        )
        s = result.summary
        assert s["muscle_work_J"] > 0 and s["tendon_energy_stored_J"] > 0
        # Stored minus returned is what the tendon holds at take-off (within 0.1 %: sums of
        # energy steps against the energy itself differ only by the start's energy).
        held = s["tendon_energy_at_takeoff_J"] - result.timeseries["tendon_energy_J"][0]
        assert s["tendon_energy_stored_J"] - s["tendon_energy_returned_J"] == pytest.approx(
            held, rel=1e-3
        )


def test_table1_takes_off_before_the_force_peak(rest_pair, params):
    _, results = rest_pair
    for result in results.values():
        s = result.summary
        assert s["takeoff_time_s"] < params.force_peak_time_s  # pi / (2 omega) = 0.2856 s
        assert s["contact_time_s"] == pytest.approx(s["takeoff_time_s"])
        assert s["jump_height_m"] == pytest.approx(
            s["takeoff_velocity_m_per_s"] ** 2 / (2 * params.gravity_m_per_s2), rel=1e-12
        )
        # The tendon never gets to the paper's 2600 N (more than 0.5 % short).
        assert s["tendon_force_peak_N"] < (1 - 5e-3) * PAPER_PEAK_TENDON_FORCE_N


def test_counter_movement_start_is_consistent_and_reported(rest_pair, cm_pair, params):
    cm_params = params.replace(**COUNTER_MOVEMENT)
    start = free_geometry.free_start(cm_params)
    gaps = free_geometry.start_consistency(cm_params, start)
    # Closed loop, junction on the line, tendon length and junction balance: exact to rounding.
    assert gaps["loop_gap_m"] < 1e-12
    assert gaps["junction_off_line_m"] < 1e-12
    assert abs(gaps["tendon_length_error_m"]) < 1e-12
    assert abs(gaps["junction_imbalance_N"]) < 1e-6
    # The tendon carries F(0) plus the (stretched) muscle spring's share, below 1 N.
    assert 0 < start.tendon_force_N - params.force_offset_N < 1.0
    _, rest = rest_pair
    _, cm = cm_pair
    for engine in ("mujoco", "bondgraph"):
        s, ts = cm[engine].summary, cm[engine].timeseries
        assert s["initial_foot_angle_rad"] == -0.17
        assert s["initial_body_velocity_m_per_s"] == -0.3
        assert ts["foot_angle_rad"][0] == pytest.approx(-0.17, abs=1e-12)
        # First sample: the start itself (1e-6 relative: MuJoCo's sensors at t = 0).
        assert ts["tendon_force_N"][0] == pytest.approx(start.tendon_force_N, rel=1e-6)
        assert ts["body_height_m"][0] == pytest.approx(start.body_height_m, abs=1e-9)
        # Moving down first, the body takes off later and faster than from rest.
        assert s["takeoff_time_s"] > rest[engine].summary["takeoff_time_s"]
        assert s["jump_height_m"] > rest[engine].summary["jump_height_m"]
    assert np.max(cm["mujoco"].timeseries["constraint_violation_m"]) < 1e-4


def test_load_that_reaches_the_paper_peak(rest_pair, params):
    # Bisection with MuJoCo (0.2 s), checked with one bond-graph run at its answer: there the
    # tendon reaches 2600 N within 0.5 % in contact; under Table 1's 400 N it does not.
    found = load_finding.load_for_paper_peak("mujoco", xtol_N=0.05)
    assert params.body_weight_N < found["body_weight_N"] < params.force_offset_N / 3 + 100
    check = simulate(
        "free",
        "bondgraph",
        timestep_s=8e-4,
        body_weight_N=found["body_weight_N"],
        body_mass_kg=found["body_mass_kg"],
    )
    peak = load_finding.contact_peak_tendon_force_N(check)
    assert peak == pytest.approx(PAPER_PEAK_TENDON_FORCE_N, rel=5e-3)
    # Contact lasts to the Eq. 1 peak within 1 ms (the load's tolerance 0.05 N moves it less).
    assert check.summary["takeoff_event_time_s"] >= params.force_peak_time_s - 1e-3
    _, table1 = rest_pair
    for result in table1.values():
        assert load_finding.contact_peak_tendon_force_N(result) < (1 - 5e-3) * 2600.0


def test_takeoff_rule_is_shared(rest_pair, params):
    # The rule on synthetic samples: the first sample at or past either margin's zero.
    t = np.arange(5) * 0.1
    reaction = np.array([10.0, 5.0, 1.0, -1.0, -2.0])
    angle = np.array([0.0, 0.2, 0.4, 0.6, params.plantarflexion_limit_rad])
    found = takeoff.find_takeoff(params, t, reaction, angle)
    assert (found.index, found.reason) == (3, "toe_reaction_zero")
    found = takeoff.find_takeoff(params, t, reaction + 10, angle)
    assert (found.index, found.reason) == (4, "plantarflexion_limit")
    assert takeoff.find_takeoff(params, t, reaction + 10, angle * 0).reason == "none"
    # MuJoCo's take-off and the graph's both come from find_takeoff on their own samples.
    _, results = rest_pair
    ts = results["bondgraph"].timeseries
    again = takeoff.find_takeoff(
        params, ts["time_s"], ts["toe_reaction_force_N"], ts["foot_angle_rad"]
    )
    assert again.index == len(ts["time_s"]) - 1
    assert takeoff_index.__module__ == "mtc_mujoco.engines.mujoco.measure"


def test_counter_movement_parameters_are_validated():
    with pytest.raises(ValueError, match="initial_foot_angle_rad"):
        Parameters(initial_foot_angle_rad=-1.0)
    with pytest.raises(ValueError, match="initial_foot_angle_rad"):
        Parameters(initial_foot_angle_rad=math.radians(60))
    with pytest.raises(ValueError, match="initial_body_velocity_m_per_s must be finite"):
        Parameters(initial_body_velocity_m_per_s=float("nan"))


def test_analytic_engine_refuses_the_free_scenario():
    with pytest.raises(ValueError, match="free scenario runs on"):
        simulate("free", "analytic")


def test_both_engines_report_the_same_free_summary_keys(rest_pair):
    _, results = rest_pair
    for result in results.values():
        keys = list(result.summary)
        start = keys.index("takeoff_time_s")
        assert keys[start : start + len(free_geometry.FREE_SUMMARY_KEYS)] == list(
            free_geometry.FREE_SUMMARY_KEYS
        )
