"""mujoco, imported with its warnings sent to the package's logger.

MuJoCo prints each warning and appends it to MUJOCO_LOG.TXT in the working folder. Every module
of the package that uses mujoco imports it from here (``from mtc_mujoco.engines.mujoco.quiet
import mujoco``), so its first import installs the handler: a warning becomes a DEBUG record of
``logging.getLogger("mtc_mujoco")`` and no file is written in the caller's folder. The engines
read MuJoCo's warning counters themselves and report what they mean in one line.

MUJOCO_GL is read when mujoco is imported: import this module only where mujoco may load.
"""

from __future__ import annotations

import logging

import mujoco

_LOG = logging.getLogger("mtc_mujoco")


def log_warning(message: str) -> None:
    """MuJoCo's warning as a DEBUG record of the package's logger."""
    _LOG.debug("MuJoCo: %s", message.strip())


mujoco.set_mju_user_warning(log_warning)

__all__ = ["log_warning", "mujoco"]
