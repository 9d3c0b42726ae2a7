"""A drive table read by MuJoCo to its own last sample: the activation is read on the plan's grid
k dt, where the controls were, not on MuJoCo's clock, which gathers rounding past the table's
end (9e-15 s after 750 steps of 0.8 ms)."""

from __future__ import annotations

import numpy as np

import mtc_mujoco


def test_an_activation_table_runs_to_its_last_sample_on_mujoco():
    t = np.arange(601) * 1e-3  # 0 to 0.6 s: the default window ends on the last sample
    activation = 0.1 + 0.8 * np.sin(np.pi * t / 0.6) ** 2
    table = mtc_mujoco.TableDrive(t, activation, "activation_1")
    result = mtc_mujoco.simulate("paper", "mujoco", muscle_model="hill", drive=table)
    assert result.plan.duration_s == 0.6
    assert np.all(np.isfinite(result.timeseries["activation"]))
    # the last sample reads the table's last value (0.1), the spline being exact at its knots
    np.testing.assert_allclose(result.timeseries["activation"][-1], 0.1, rtol=1e-12)
