"""The speed bench's options, in one place with their defaults (the command line builds its
options from these fields, `cli.grammar`, so this module imports nothing heavy)."""

from __future__ import annotations

from dataclasses import dataclass

from mtc_mujoco.core.options import Options, option

QUICK = "smaller sweeps (1,000 paper and 200 free variants, Sobol' N = 64), no 10,000 grid"


@dataclass(frozen=True, kw_only=True)
class BenchOptions(Options):
    """The bench's best-of repeats, its sweeps' worker processes, and its quick form."""

    what = "bench's options"

    repeats: int = option(5, "best of this many runs")
    threads: int | None = option(None, "sweep worker processes (default: cores)")
    quick: bool = option(False, QUICK)
