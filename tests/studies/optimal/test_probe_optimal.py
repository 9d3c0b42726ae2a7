"""A hostile probe of optimize: a field it does not read, a muscle model or curve set given
against it and an unreachable flight are refused before any work; what it solved records its
parameters."""

from __future__ import annotations

import json

import pytest

import mtc_mujoco
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.run_options import module_available
from mtc_mujoco.studies.optimal.problem import OptimalProblem, fields_read, flight_bound_m

SET = "--set"  # the option that sets a field, spelled once here


@pytest.mark.parametrize("argv, message", [
    ([SET, "force_amplitude_N=1000"], "force_amplitude_N is set but not read by the optimal "
                                         "jump (an Eq. 1 constant"),
    ([SET, "muscle_model=eq1"], "the optimal jump is the Hill muscle's; drop muscle_model=eq1"),
    ([SET, "hill_curves=degroote2016"], "hill_curves=degroote2016 and --curves mujoco disagree"),
    ([SET, "junction_mass_kg=0.1"], "junction_mass_kg is set but not read by the optimal jump "
                                       "(its junction is massless)"),
    ([SET, "hill_activation=maximal"], "hill_activation is set but not read"),
    ([SET, "hill_excitation=0.5"], "hill_excitation is set but not read"),
    (["--goal", "effort", "--target-jump-height", "1e9"],
     "--target-jump-height 1e+09 m is out of reach: the muscle and tendon can give the body at "
     "most 1.89 m"),
])
def test_optimize_refuses_what_it_would_ignore_before_any_work(tmp_path, capsys, argv,
                                                               message):
    out = tmp_path / "o"
    assert main(["optimize", *argv, "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines
    assert not out.exists()


def test_the_api_refuses_a_field_the_optimal_jump_does_not_read(tmp_path):
    with pytest.raises(ArgumentError, match="force_amplitude_N is set but not read"):
        mtc_mujoco.optimize(tmp_path / "o", force_amplitude_N=1000.0)
    assert not (tmp_path / "o").exists()


def test_the_fields_the_optimal_jump_reads_are_the_ones_its_model_uses():
    read = fields_read(Parameters(muscle_model="hill"))
    # its model: the plate, the body, the Hill muscle, the tendon, the excitation's dynamics
    assert {"body_mass_kg", "toe_to_heel_m", "hill_max_isometric_force_N", "force_offset_N",
            "tendon_quadratic_stiffness_N_per_m2", "hill_activation_time_constant_s"} <= read
    assert not read & {"force_amplitude_N", "junction_mass_kg", "hill_excitation",
                       "tendon_compliance_m_per_N", "force_plate_inertia_kg_m2"}


def test_the_flight_bound_is_the_muscle_s_work_over_the_weight():
    p = Parameters(muscle_model="hill")
    fibre_work_J = p.hill_max_isometric_force_N * p.hill_fvmax * p.hill_optimal_fibre_length_m
    # the tendon's start energy is a small part: the bound lies within 4 % of the fibre's
    bound = fibre_work_J / p.body_weight_N
    assert bound < flight_bound_m(p) < 1.04 * bound
    OptimalProblem("effort", target_jump_height_m=flight_bound_m(p) * 0.99).check(p)


@pytest.mark.slow
def test_optimal_json_records_the_parameters_it_solved(tmp_path):
    if not module_available("casadi"):
        pytest.skip("needs casadi")
    out = tmp_path / "o"
    mtc_mujoco.optimize(out, mesh=20, replay=False, clip=False, body_mass_kg=42.0)
    record = json.loads((out / "optimal.json").read_text())
    assert record["parameters"]["body_mass_kg"] == 42.0
    assert record["parameters"]["muscle_model"] == "hill"
