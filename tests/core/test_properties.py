"""Property-based: over valid parameter sets every engine gives finite outputs, a tension-only
tendon force, and energy bookkeeping that closes."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.engines.simulate import simulate


@st.composite
def parameter_sets(draw):
    l1 = draw(st.floats(0.08, 0.20))
    mass = draw(st.floats(20.0, 100.0))
    offset = draw(st.floats(300.0, 2000.0))
    return Parameters(
        toe_to_ankle_m=l1,
        toe_to_heel_m=l1 + draw(st.floats(0.02, 0.10)),
        body_mass_kg=mass,  # weighing m g with g = 10 m/s^2
        force_offset_N=offset,
        force_amplitude_N=draw(st.floats(0.0, 1.0)) * offset,
        force_frequency_rad_per_s=draw(st.floats(2.0, 10.0)),
        tendon_quadratic_stiffness_N_per_m2=draw(st.floats(1e6, 1e7)),
        tendon_law=draw(st.sampled_from(["quadratic", "linear"])),
    )


def _check(result, params):
    ts = result.timeseries
    for name, column in ts.items():
        assert np.all(np.isfinite(column)), name
    assert np.all(ts["tendon_force_N"] >= 0.0)
    # Work on the tendon = change of its elastic energy. The paper reading's tendon lengthens
    # then shortens, so the positive-power integral equals E(x_max) - E(x_0). Trapezoid error
    # at these samplings is < 1e-4; MuJoCo's ringing speed adds up to ~1 % (see test_paper_values)
    # plus a floor of 1e-4 of the stored energy, which the ringing reaches when F barely changes.
    law = tendon_law(params)
    x = ts["tendon_elongation_m"]
    gained = float(law.energy(np.max(x)) - law.energy(x[0]))
    rel = 2e-2 if result.summary["engine"] == "mujoco" else 1e-3
    tolerance = rel * gained + 1e-4 * float(law.energy(np.max(x)))
    assert abs(result.summary["tendon_energy_stored_J"] - gained) <= tolerance


@settings(
    max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(parameter_sets())
def test_closed_form(params):
    _check(simulate("paper", "analytic", params=params, timestep_s=1e-3), params)


@settings(
    max_examples=4, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(parameter_sets())
def test_bond_graph(params):
    _check(simulate("paper", "bondgraph", params=params, timestep_s=2e-3), params)


@settings(
    max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(parameter_sets())
def test_mujoco(params):
    _check(simulate("paper", "mujoco", params=params), params)
