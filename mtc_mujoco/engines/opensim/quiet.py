"""The `opensim` module as the package uses it: its log kept out of the working directory.

OpenSim's Logger writes each message to the console and, from the first message on, to a file
`opensim.log` in the current working directory. Every module of the package that uses OpenSim
imports it from here: the file sink is removed before anything can log (so no `opensim.log` is
left wherever a command runs) and the level is set to warn (the Manager otherwise logs at info on
every call); warnings still reach the console.

Importing this module imports opensim (an optional extra); the engine's package does not. An
OpenSim that is installed but whose libraries fail to load is refused in one line
(MissingDependency, naming the loader's error and the fix).
"""

from __future__ import annotations

import sys

from mtc_mujoco.core.errors import MissingDependency

try:
    import opensim as osim
except ImportError as error:  # installed (found) but its libraries fail to load
    detail = " ".join(str(error).split())[:160]
    if isinstance(error, ModuleNotFoundError) and error.name == "opensim":
        raise  # not installed: the callers name the extra
    if "casadi" in sys.modules:  # its CasADi library is another version (`core.isolation`)
        raise MissingDependency(
            f"OpenSim cannot load in a process that has loaded the casadi package ({detail}): "
            "their CasADi libraries differ; run it in a fresh process, or through the "
            "package's entries, which start one") from None
    raise MissingDependency(
        f"OpenSim is installed but fails to import ({detail}); reinstall it with pip install "
        "--force-reinstall opensim (in a fresh environment if the fault stays)"
    ) from None

LOG_LEVEL = "warn"

osim.Logger.removeFileSink()
osim.Logger.setLevelString(LOG_LEVEL)


__all__ = ["LOG_LEVEL", "osim"]
