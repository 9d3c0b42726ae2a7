"""A sensitivity analysis's design: the ranges (``NAME=LOW:HIGH``), SALib's sample of them
(Saltelli's scheme for Sobol', Morris trajectories), the checks before any run, and SALib's
indices of one output."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import check_field_name
from mtc_mujoco.core.run_options import check_choice
from mtc_mujoco.core.validation import count_text
from mtc_mujoco.studies.sensitivity.options import METHODS
from mtc_mujoco.studies.sweep import run as sweep

Range = tuple[str, float, float]  # a field, its low and high end
# sensitivity.csv's index columns per method, after "output" and "parameter"
COLUMNS = {
    "sobol": ("S1", "S1_conf", "ST", "ST_conf"),
    "morris": ("mu_star", "mu_star_conf", "sigma"),
}
MORRIS_LEVELS = 4  # grid levels of the Morris design (SALib's default)
MAX_RUNS = sweep.MAX_VARIANTS


def parse_range(text: str) -> Range:
    """``NAME=LOW:HIGH`` for a numeric `Parameters` field, LOW < HIGH."""
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    parts = raw.split(":")
    if not sep or not name or len(parts) != 2:
        raise ArgumentError(f"<ranges> {text!r} must be NAME=LOW:HIGH, e.g. body_mass_kg=30:60")
    check_field_name(name)
    if name == "tendon_law":
        raise ArgumentError("tendon_law is a choice, not a number; give numeric parameters")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise ArgumentError(f"<ranges> {text!r}: LOW and HIGH must be numbers") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ArgumentError(f"<ranges> {text!r}: LOW and HIGH must be finite")
    if low >= high:
        raise ArgumentError(f"<ranges> {text!r}: LOW {low:g} must be below HIGH {high:g}")
    return name, low, high


def check_outputs(outputs: Sequence[str], names: Sequence[str], engine: str,
                  scenario: str) -> tuple[str, ...]:
    """The requested output keys, each a numeric column of this engine's sweep rows."""
    columns = sweep.columns_for(list(names), engine, scenario)
    numeric = [c for c in columns[len(names) :] if c not in sweep.STRING_COLUMNS]
    numeric = [c for c in numeric if c not in ("timestep_s", "duration_s")]
    if not outputs:
        raise ArgumentError("give at least one output in <outputs>")
    for key in outputs:
        if key not in numeric:
            raise ArgumentError(f"unknown output {key!r}; choose from {', '.join(numeric)}")
    return tuple(outputs)


def problem(ranges: Sequence[Range]) -> dict[str, Any]:
    """SALib's problem of the ranges: their number, names and bounds."""
    return {
        "num_vars": len(ranges),
        "names": [n for n, _, _ in ranges],
        "bounds": [[lo, hi] for _, lo, hi in ranges],
    }


def run_count(method: str, samples: int, dimensions: int) -> int:
    """Model runs of the design: Sobol' (with second order) N (2D + 2), Morris N (D + 1)."""
    return samples * (2 * dimensions + 2) if method == "sobol" else samples * (dimensions + 1)


def check_design(method: str, samples: int, ranges: Sequence[Range]) -> None:
    """Refuse a bad design: unknown method, too few samples, empty, duplicate or invalid ranges."""
    check_choice("method", method, METHODS)
    names = [n for n, _, _ in ranges]
    if not ranges:
        raise ArgumentError("give at least one range in <ranges> (NAME, LOW, HIGH)")
    if len(set(names)) != len(names):
        repeated = next(n for n in names if names.count(n) > 1)
        raise ArgumentError(f"{repeated} is given twice in <ranges>; give each parameter once")
    if method == "sobol" and (samples < 2 or samples & (samples - 1)):
        # Saltelli's scheme takes the first N points of a Sobol' sequence, balanced only for
        # powers of two (SALib warns otherwise and its convergence properties are lost).
        raise ArgumentError(
            f"<samples> {count_text(samples)}: Sobol' needs N a power of two (e.g. 256, 512)"
        )
    if method == "morris" and samples < 2:
        raise ArgumentError(
            f"<samples> {count_text(samples)}: Morris needs at least 2 trajectories"
        )
    total = run_count(method, samples, len(ranges))
    if total > MAX_RUNS:
        raise ArgumentError(
            f"{count_text(total)} runs is more than {MAX_RUNS}; use a smaller <samples>"
        )


def check_seed_and_outputs(seed: object, outputs: Sequence[str] | None) -> None:
    """Refuse a seed that is no whole number >= 0, and an empty list of outputs."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        # SALib seeds with seed + 1 (`_salib_seed`) and leaves a seed of 0 unseeded
        raise ArgumentError(
            f"<seed> must be a whole number >= 0 (a reproducible draw and bootstrap), got {seed!r}"
        )
    if outputs is not None and not outputs:
        raise ArgumentError("<outputs> names no summary key; name one or more, or leave it out "
                            "for the scenario's defaults")


def _salib_seed(seed: int) -> int:
    # SALib's analysers test `if seed:`, so a seed of 0 would leave the bootstrap unseeded and
    # the confidence intervals of a rerun different; every SALib call gets seed + 1.
    return seed + 1


def draw(method: str, problem: dict[str, Any], samples: int, seed: int) -> np.ndarray:
    """SALib's sample: (runs, D) parameter values."""
    seed = _salib_seed(seed)
    if method == "sobol":
        from SALib.sample import sobol

        return sobol.sample(problem, samples, calc_second_order=True, scramble=True, seed=seed)
    from SALib.sample import morris

    return morris.sample(problem, samples, num_levels=MORRIS_LEVELS, seed=seed)


def analyse(method: str, problem: dict[str, Any], points: np.ndarray, values: np.ndarray,
            seed: int) -> dict[str, np.ndarray]:
    """SALib's indices of one output: dict column -> (D,) array."""
    seed = _salib_seed(seed)
    if method == "sobol":
        from SALib.analyze import sobol

        result = sobol.analyze(problem, values, calc_second_order=True, seed=seed)
    else:
        from SALib.analyze import morris

        result = morris.analyze(problem, points, values, num_levels=MORRIS_LEVELS, seed=seed)
    return {c: np.asarray(result[c], dtype=float) for c in COLUMNS[method]}


@dataclass(frozen=True, kw_only=True)
class SensitivityRow:
    """One row of sensitivity.csv: an output, a parameter and SALib's indices of that pair
    (by column, `COLUMNS` of the method)."""

    output: str
    parameter: str
    indices: dict[str, float]

    def as_dict(self) -> dict[str, Any]:
        """The row as sensitivity.csv lays it out: output, parameter, then the indices."""
        return {"output": self.output, "parameter": self.parameter, **self.indices}
