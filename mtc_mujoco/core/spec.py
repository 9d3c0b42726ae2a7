"""The run specification: what one run is asked to be, before the engine resolves it.

Every entry that runs the model (`simulate`, `make_plan`, `sweep`, `sensitivity`, `fit`,
`estimate`, `view`, `render_clip`) takes one `RunSpec`, or its fields as keywords
(``simulate("free", "mujoco", counter_movement=True, body_mass_kg=60)``): `RunSpec.of` sorts
them, the `Parameters` fields among them kept as the fields the call set (a field set that the
run does not read is refused). `engines.registry.make_plan` resolves a spec into a `RunPlan`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from mtc_mujoco.core.choices import BACKENDS, ENGINES, PIVOTS, SCENARIOS
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.options import Options, option

if TYPE_CHECKING:  # the command line reads this class's docs without loading numpy
    from mtc_mujoco.core.parameters import Parameters


@dataclass(frozen=True, kw_only=True)
class RunSpec(Options):
    """One run's choices as asked: scenario, engine, pivot, window, start, drive, parameters."""

    what = "run specification"

    scenario: str = option("paper", "paper: the plate held (the paper's reading); free: the "
                           "plate turns about the toe and the body may take off",
                           choices=SCENARIOS)
    engine: str = option("bondgraph", "the engine", choices=ENGINES)
    pivot: str = option("toe", "toe (the paper's model) or ankle (its first reading; graph "
                        "engines)", choices=PIVOTS)
    duration_s: float | None = option(None, "the window in s (default pi/omega of Eq. 1, or "
                                      "the drive table's end)", flag="--duration")
    timestep_s: float | None = option(None, "the step in s (default the engine's: MuJoCo's "
                                      "per scenario and muscle, lowered to its stability "
                                      "bound; the others' 1e-4 s output grid)",
                                      flag="--timestep")
    counter_movement: bool = option(False, "free scenario: start dorsiflexed 0.17 rad with "
                                    "the body moving down at 0.3 m/s")
    backend: str = option("cpu", "how MuJoCo steps: cpu (C MuJoCo) or warp (MuJoCo Warp; "
                          "pip install 'mtc_mujoco[warp]')", choices=BACKENDS)
    drive: Any = option(None, "the muscle's drive: None for Eq. 1, or a table (a .csv, .sto "
                        "or .mot file, a DataFrame or Series, a mapping of columns, a "
                        "TableDrive)", cli=False)
    drive_column: str | None = option(None, "the drive table's value column, where it has "
                                      "several", cli=False)
    drive_kind: str | None = option(None, "the drive column's kind, where its name does not "
                                    "say", cli=False)
    params: Parameters | None = option(None, "the model's numbers and choices (default Table "
                                       "1 and Eq. 1); `overrides` change them", cli=False)
    preset: str | None = option(None, "a named parameter set (`Parameters.preset`: paper or "
                                "in-vivo) in place of `params`; `overrides` apply after it",
                                cli=False)
    overrides: Mapping[str, Any] = option(
        default_factory=dict, doc="Parameters fields this call sets (refused where the run "
        "does not read them)", cli=False)

    @classmethod
    def of(cls, spec: RunSpec | str | None = None, engine: str | None = None, /, *,
           default_engine: str | None = None, **fields: Any) -> RunSpec:
        """The spec a call describes: ``spec`` (a RunSpec, or the scenario's name), ``engine``
        and keyword ``fields`` (the spec's own, else `Parameters` fields, which become
        overrides); ``default_engine`` is the entry's engine when none is given."""
        if not (spec is None or isinstance(spec, str | RunSpec)):
            raise ArgumentError(
                f"<scenario> must be a scenario's name or a RunSpec, got {type(spec).__name__}")
        mine, rest = cls.split(fields)
        if engine is not None:
            mine["engine"] = engine
        if rest:
            from mtc_mujoco.core.parameters import field_names

            unknown = sorted(set(rest) - set(field_names()))
            if unknown:
                own = ", ".join(n for n in cls.field_names() if n != "overrides")
                raise ArgumentError(
                    f"unknown parameter {unknown[0]!r}; valid names: "
                    f"{', '.join(field_names())} (and the run's own choices: {own})"
                )
            given = spec.overrides if isinstance(spec, RunSpec) else {}
            mine["overrides"] = {**dict(mine.get("overrides", given)), **rest}
        if isinstance(spec, RunSpec):
            return dataclasses.replace(spec, **mine) if mine else spec
        start: dict[str, Any] = {"scenario": spec} if spec is not None else {}
        if default_engine:
            start["engine"] = default_engine
        return cls(**{**start, **mine})
