"""A finished fit: `FitParameter` (a value and its three intervals), `EngineSpread` (the values
under several engines) and `FitResult`, with the table `format_fit` prints."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtc_mujoco.core.measurement import Measurement, split_unit
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.plate_events import PlateEvents
from mtc_mujoco.studies.fit.verdict import Verdict

Interval = tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class FitParameter:
    """One fitted name: its value, start and range; the Wald standard error and interval
    (`ci95`; None where the data cannot identify it or the Wald interval would hold an
    unidentifiable one fixed, `reason` saying why); the profile and bootstrap intervals; the
    bound it ended at; where its intervals disagree."""

    name: str
    value: float
    start: float
    bounds: Interval
    stderr: float | None = None
    ci95: Interval | None = None
    identifiable: bool = True
    reason: str = ""
    at_bound: str | None = None  # "lower", "upper" or None
    profile_ci95: Interval | None = None
    profile_note: str = ""
    bootstrap_ci95: Interval | None = None
    disagreement: tuple[str, ...] = ()


@dataclass(frozen=True, kw_only=True)
class EngineSpread:
    """The fitted values and Wald intervals under each engine: the spread of the values, and
    the interval every engine allows (the union of theirs), as the model's own uncertainty."""

    engines: tuple[str, ...]
    values: dict[str, dict[str, float]]
    intervals: dict[str, dict[str, Interval | None]]

    def spread(self, name: str) -> Interval:
        """(least, largest) value of `name` over the engines."""
        values = [self.values[e][name] for e in self.engines]
        return min(values), max(values)

    def interval(self, name: str) -> Interval:
        """The union of the engines' Wald intervals and values of `name`."""
        ends = [v for e in self.engines for v in (self.intervals[e][name] or ())]
        ends += list(self.spread(name))
        return min(ends), max(ends)

    def as_dict(self) -> dict[str, Any]:
        """As fit.json records it."""
        names = list(self.values[self.engines[0]])
        return {
            "engines": list(self.engines),
            "values": self.values,
            "ci95": {e: {n: (list(c) if c else None) for n, c in i.items()}
                     for e, i in self.intervals.items()},
            "spread": {n: list(self.spread(n)) for n in names},
            "interval": {n: list(self.interval(n)) for n in names},
        }


@dataclass(frozen=True, kw_only=True)
class FitResult:
    """A finished fit: the parameters (`FitParameter` by name), their correlation, the residual
    and the verdict, the fitted model at the data's times, the trial's events and what made it
    (engine, scenario, window, steps, runs)."""

    output: str
    parameters: dict[str, FitParameter]
    correlation_names: list[str]
    correlation: np.ndarray
    residual_rms: float  # of data - model over the window, in the output's SI unit
    sigma: float  # s: sqrt(weighted RSS / (n - p)), the noise level the intervals assume
    degrees_of_freedom: int
    condition_number: float
    model_runs: int
    times_s: np.ndarray
    data: np.ndarray
    model: np.ndarray
    weights: np.ndarray
    start_model: np.ndarray
    measurement: Measurement
    params: Parameters  # every field at the fit
    plan: RunPlan  # the fitted model's run (its window and step as the fit ran it)
    window_s: Interval
    time_zero_s: float  # the data's time of the model's t = 0 (fitted, given, or 0)
    global_pass: dict[str, Any]
    optimizer: dict[str, Any]
    jacobian: dict[str, Any]
    verdict: Verdict
    events: PlateEvents
    rest: dict[str, float]  # the fields the quiet stance set (body mass, start force)
    failures: dict[str, Any]
    flight_samples: int
    weights_label: str | None = None
    fixed: dict[str, Any] = field(default_factory=dict)
    bootstrap: dict[str, Any] | None = None
    engines: EngineSpread | None = None

    @property
    def values(self) -> dict[str, float]:
        """The fitted values by name."""
        return {name: p.value for name, p in self.parameters.items()}

    @property
    def unit(self) -> str:
        """The output's SI unit, as its name ends (``N``, ``m``, ``m_per_s``)."""
        parts = split_unit(self.output)
        return parts[1] if parts else ""

    @property
    def adequate(self) -> bool:
        """Whether the model reproduces the trace to its noise (`verdict`)."""
        return self.verdict.adequate

    @property
    def disagreements(self) -> list[str]:
        """The lines where a parameter's intervals differ by more than a fifth."""
        return [line for p in self.parameters.values() for line in p.disagreement]


def _interval_text(ci: Interval | None) -> str:
    return "-" if ci is None else f"[{ci[0]:.6g}, {ci[1]:.6g}]"


def format_fit(result: FitResult) -> str:
    """The fit as printed: one row per parameter (value, stderr, the three intervals, range),
    the reasons and disagreements, the engines' spread, then the residual and the verdict."""
    lines = [f"{'parameter':26} {'value':>11} {'stderr':>9} {'Wald 95 %':>24} "
             f"{'profile 95 %':>24} {'bootstrap 95 %':>24} {'range':>15}"]
    for name, p in result.parameters.items():
        stderr = "-" if p.stderr is None else f"{p.stderr:.3g}"
        bounds = f"{p.bounds[0]:g}:{p.bounds[1]:g}" + (f" ({p.at_bound})" if p.at_bound else "")
        lines.append(f"{name:26} {p.value:11.6g} {stderr:>9} {_interval_text(p.ci95):>24} "
                     f"{_interval_text(p.profile_ci95):>24} "
                     f"{_interval_text(p.bootstrap_ci95):>24} {bounds:>15}")
        lines += [f"  {name}: {text}" for text in (p.reason, p.profile_note) if text]
    lines += [f"  {line}" for line in result.disagreements]
    if result.engines is not None:
        for name in result.parameters:
            low, high = result.engines.spread(name)
            lo, hi = result.engines.interval(name)
            lines.append(f"  {name} over {', '.join(result.engines.engines)}: values "
                         f"{low:.6g} to {high:.6g}, every engine's interval [{lo:.6g}, {hi:.6g}]")
    lines.append(
        f"{result.output} on the {result.plan.engine} engine, {result.plan.scenario} scenario: "
        f"residual RMS {result.residual_rms:.4g} {result.unit} over {result.times_s.size} samples "
        f"({result.window_s[0]:g} to {result.window_s[1]:g} s), {result.model_runs} model runs"
    )
    lines.append(result.verdict.line())
    return "\n".join(lines)
