"""Eq. 1 as MuJoCo controls.

The muscle's contractile force depends on time only, so the whole run's control sequence is known
before it starts and is handed to `mujoco.rollout` at once: no Python call per step.
"""

from __future__ import annotations

import numpy as np

from mtc_mujoco.core.parameters import Parameters


def control_sequence(params: Parameters, times_s: np.ndarray) -> np.ndarray:
    """Controls (n, 1) for steps starting at times_s: the tension F(t_k), held over each step
    (for the Hill muscle the activation a(t_k) derived from it)."""
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.mujoco.hill import hill_control_sequence

        return hill_control_sequence(params, times_s)
    return np.asarray(params.muscle_force_N(times_s), dtype=float)[:, None]


class EquationOneController:
    """The same law as a per-step callback, for interactive use (mujoco.viewer, manual stepping)."""

    def __init__(self, params: Parameters, actuator_id: int = 0):
        self.params = params
        self.actuator_id = actuator_id

    def __call__(self, model, data) -> None:
        """Set the actuator's control to Eq. 1 (or the Hill activation) at ``data.time`` [s]."""
        # the same law as the rollouts' controls (the tension, or the Hill muscle's activation)
        now = np.array([data.time])
        data.ctrl[self.actuator_id] = float(control_sequence(self.params, now)[0, 0])
