"""The per-step warp kernels of `engines.warp.batch` (importing this module imports warp).

Kept apart because warp reads a kernel's annotations at definition, with `warp` a module global
(no ``from __future__ import annotations`` here), and warp is an optional extra that
`engines.warp.batch` imports only when a batch runs.
"""

import warp as wp


@wp.kernel
def set_ctrl(
    table: wp.array3d(dtype=float),  # type: ignore[valid-type]  # warp's annotations are calls
    step: wp.array(dtype=int),  # type: ignore[valid-type]
    ctrl: wp.array2d(dtype=float),  # type: ignore[valid-type]
) -> None:
    """ctrl[world, actuator] = table[step, world, actuator]: the drive at t_step, per world."""
    world, actuator = wp.tid()  # type: ignore[misc]  # tid()'s stub: int or a tuple of any size
    ctrl[world, actuator] = table[step[0], world, actuator]


@wp.kernel
def record(
    sensordata: wp.array2d(dtype=float),  # type: ignore[valid-type]  # (as set_ctrl's)
    step: wp.array(dtype=int),  # type: ignore[valid-type]
    out: wp.array3d(dtype=float),  # type: ignore[valid-type]
) -> None:
    """out[step, world, :] = the sensors computed in this step (at t_step, as mujoco.rollout)."""
    world, sensor = wp.tid()  # type: ignore[misc]  # (as set_ctrl's)
    out[step[0], world, sensor] = sensordata[world, sensor]


@wp.kernel
def advance(step: wp.array(dtype=int)) -> None:  # type: ignore[valid-type]  # (as set_ctrl's)
    """The device-side step counter, so that one captured step replays for every step."""
    step[0] = step[0] + 1
