"""The engine comparison's options, in one place with their defaults (this module imports
nothing heavy)."""

from __future__ import annotations

from dataclasses import dataclass

from mtc_mujoco.core.options import Options, option


@dataclass(frozen=True, kw_only=True)
class CompareOptions(Options):
    """Which engines a comparison holds beside MuJoCo and the bond graph."""

    what = "comparison's options"

    opensim: bool | None = option(
        None, "include OpenSim (True), leave it out (False), or include it when installed and "
        "it builds the variant (None)", cli=False)
