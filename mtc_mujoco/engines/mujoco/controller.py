"""The muscle's drive (Eq. 1 or a table, `core.drive`) as MuJoCo controls.

The muscle's contractile force (or the Hill muscle's activation) depends on time only, so the
whole run's control sequence is known before it starts and is handed to `mujoco.rollout` at
once: no Python call per step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.parameters import Parameters

if TYPE_CHECKING:
    from mtc_mujoco.engines.mujoco.quiet import mujoco


def control_sequence(params: Parameters, times_s: np.ndarray,
                     drive: Drive = EQUATION_ONE) -> np.ndarray:
    """Controls (n, 1) for steps starting at times_s: the drive's tension F(t_k), held over
    each step (for the Hill muscle its activation a(t_k): derived from Eq. 1, or an activation
    table's)."""
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.mujoco.hill import hill_control_sequence

        return hill_control_sequence(params, times_s, drive)
    return np.asarray(drive.force_N(params, times_s), dtype=float)[:, None]


class EquationOneController:
    """The same law as a per-step callback, for interactive use (mujoco.viewer, manual
    stepping): the drive's control at the step's time (Eq. 1 by default)."""

    def __init__(self, params: Parameters, actuator_id: int = 0, drive: Drive = EQUATION_ONE):
        self.params = params
        self.actuator_id = actuator_id
        self.drive = drive

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Set the actuator's control to the drive (or the Hill activation) at ``data.time``."""
        # the same law as the rollouts' controls (the tension, or the Hill muscle's activation)
        now = np.array([data.time])
        data.ctrl[self.actuator_id] = float(control_sequence(self.params, now, self.drive)[0, 0])
