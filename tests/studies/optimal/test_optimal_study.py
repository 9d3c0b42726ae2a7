"""The optimal jump's study (studies.optimal.study): the tendon sweep's tendons, its chain of
optimisations by continuation against fresh solves, and the workers' order."""

from __future__ import annotations

import importlib.util
from dataclasses import replace

import pytest

from mtc_mujoco import Parameters
from mtc_mujoco.core.isolation import map_apart
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.studies.optimal import solve as optimal
from mtc_mujoco.studies.optimal.study import (
    K2_FACTORS,
    sweep_chain,
    tendon_label,
    tendon_sweep_params,
)

HILL = Parameters(muscle_model="hill")


def test_the_sweep_runs_from_the_calibrated_tendon_to_thelens():
    tendons = tendon_sweep_params(HILL)
    assert len(tendons) == len(K2_FACTORS) + 1
    assert tendons[0] == HILL and tendons[-1].tendon_law == "thelen"
    stiffness = []
    for params in tendons:
        law = tendon_law(params)
        stiffness.append(float(law.stiffness(law.elongation(2600.0))))
    # the quadratic law's stiffness at a force grows as sqrt(k2): 2 sqrt(k2 F)
    for factor, s in zip(K2_FACTORS, stiffness, strict=False):
        assert s == pytest.approx(stiffness[0] * factor**0.5, rel=1e-9)
    # OpenSim's Thelen tendon is about as stiff at 2600 N as the stiffest quadratic one
    assert stiffness[-1] == pytest.approx(stiffness[-2], rel=0.05)
    assert "Thelen" in tendon_label(tendons[-1])


def _square(x: int) -> int:
    return x * x


def test_workers_return_in_the_items_order():
    assert map_apart(_square, [3, 1, 2], workers=2) == [9, 1, 4]
    assert map_apart(_square, [], workers=2) == []


@pytest.mark.skipif(importlib.util.find_spec("casadi") is None, reason="casadi missing")
@pytest.mark.slow  # three 30-interval solves and two forward runs (~40 s)
def test_continuation_finds_the_optimum_a_fresh_start_finds():
    stiffer = replace(HILL, tendon_quadratic_stiffness_N_per_m2=2.0
                      * HILL.tendon_quadratic_stiffness_N_per_m2)
    problem = optimal.OptimalProblem(mesh=30)
    rows = sweep_chain(([HILL, stiffer], problem))
    assert [row["failure"] for row in rows] == [None, None]
    fresh = optimal.solve(stiffer, problem).summary
    # one optimum from two starts (the previous tendon's solution, the maximal-effort run):
    # equal to IPOPT's tolerance on the goal (1e-8), held to 1e-6 relative
    assert rows[1]["summary"]["goal_value"] == pytest.approx(fresh["goal_value"], rel=1e-6)
    # a stiffer tendon returns less energy here (it stores less at the same forces)
    assert (rows[1]["summary"]["tendon_energy_stored_J"]
            < rows[0]["summary"]["tendon_energy_stored_J"])
