"""The fit's and the estimate's choices, `FitOptions` and `EstimateOptions`: the one place their
defaults are written. The command line builds its options from these fields (help = the
field's doc), so this module imports nothing heavy."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from mtc_mujoco.core.options import Options, option

# The model output a force plate's trace is fitted to: the vertical force of the plate on the toe.
PLATE_OUTPUT = "toe_reaction_force_N"


@dataclass(frozen=True, kw_only=True)
class FitOptions(Options):
    """How a trace is read, which part of it is fitted, how, and which intervals are given."""

    what = "fit's options"

    column: str | None = option(None, "the column to read (CSV, .mot/.sto; default the only "
                                "value column, or the one *_vy force of a .mot)")
    platform: int = option(1, "C3D: the force platform, from 1")
    lowpass_hz: float | None = option(None, "zero-lag low-pass cut-off in Hz (4th-order "
                                      "Butterworth, forwards and backwards; default none)")
    flip_sign: bool = option(False, "multiply the force by -1 (a plate that reports the force "
                             "on itself)")
    time_zero_s: float | None = option(
        None, "the file's time in s that is the model's t = 0, earlier samples dropped "
        "(default: fitted as time_zero_s where the trace has a quiet stance, else the file's 0)",
        flag="--time-zero")
    window_s: tuple[float, float] | None = option(
        None, "the span fitted, START:END in s of the data's clock (default: from before the "
        "movement's onset to the last sample before take-off, where the trace has them; else "
        "all of it)", flag="--window", metavar="START:END")
    weights: Any = option(None, "a column of the data file with each sample's weight (>= 0; "
                          "1/sigma); the API also takes one weight a sample", metavar="COLUMN")
    start: Mapping[str, float] = option(
        default_factory=dict, doc="a fitted field's start, inside its range (default the value "
        "the data suggests, else the base value where inside, else the middle)", cli=False)
    starts: int = option(16, "Latin-hypercube points of the global pass (0: the start alone)")
    seed: int = option(0, "the seed of the global pass and of the bootstrap")
    max_evaluations: int = option(100, "residual evaluations per local fit before it counts "
                                  "as not converged")
    profile: bool = option(True, "profile-likelihood intervals beside the Wald ones (each end "
                           "found by refits with the parameter held)")
    bootstrap: int = option(0, "residual-bootstrap refits for a third interval (0: none); "
                            "seeded, run on every core")
    workers: int | None = option(None, "worker processes for the bootstrap and for several "
                                 "trials (default one per core)")
    engines: tuple[str, ...] | None = option(
        None, "fit under each of these engines (comma-separated, the first the reported fit) "
        "and give the spread of their values as the model's own uncertainty", metavar="E1,E2")
    rest_start: bool = option(
        True, "where the trace has a quiet stance: the body's weight read from it and the model "
        "started at rest under it, C = W l1/(l2 - l1) (unless given with --set or --range)")
    strict: bool = option(False, "an inadequate fit fails (exit 1) once its files are written")


@dataclass(frozen=True, kw_only=True)
class EstimateOptions(FitOptions):
    """The fit's options (for the model fitted on the way) and the fit folder to read instead."""

    what = "estimate's options"

    fit_dir: Any = option(None, "a folder written by fit: its model gives the toe-pivot tendon "
                          "force (the fit's options then do not apply)", flag="--fit",
                          metavar="FIT_DIR")


def reading_fields() -> tuple[str, ...]:
    """The fields that say how a file is read (the rest say how it is fitted)."""
    return ("column", "platform", "lowpass_hz", "flip_sign", "time_zero_s")


def as_kwargs(options: Options, names: tuple[str, ...]) -> Mapping[str, Any]:
    """Some fields of ``options`` as keyword arguments."""
    return {name: getattr(options, name) for name in names}
