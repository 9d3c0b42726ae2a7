"""The replays' drive table (studies.optimal.checks): every engine's replay plan fits inside the
optimal activation's table, whatever the take-off time and the mesh."""

from __future__ import annotations

import numpy as np
import pytest

from mtc_mujoco import Parameters
from mtc_mujoco.engines.registry import make_plan
from mtc_mujoco.studies.optimal import checks


@pytest.mark.parametrize("engine", ["bondgraph", "mujoco"])
@pytest.mark.parametrize("mesh", [200, 400, 800])
def test_a_replay_plan_fits_inside_the_activation_table(engine, mesh):
    """On 400 intervals the table's step (t_f / 3200, about 66 us) is shorter than the engines'
    output step (0.1 ms), to which the run's last sample is rounded up: 40 take-off times from
    0.20 to 0.26 s each give a plan the table covers (make_plan refuses one reading past it)."""
    params = Parameters(muscle_model="hill").replace(hill_activation="derived")
    for takeoff_s in np.linspace(0.20, 0.26, 40):
        t = np.linspace(0.0, takeoff_s, mesh + 1)
        table = checks.activation_table_of(t, np.linspace(0.05, 1.0, mesh + 1))
        duration_s = checks.replay_duration_s(table, engine)
        assert duration_s > takeoff_s  # the take-off and its margin are replayed
        make_plan("free", engine, params=params, drive=table, duration_s=duration_s,
                  check_reads=False, timestep_s=checks.REPLAY_STEP_S[engine])
