"""Fitting chosen `Parameters` fields to a measured trace by least squares.

`fit(data, output, ranges, spec, options)` (and ``mtc-mujoco fit``) minimises
sum_i (w_i (model_i - data_i))^2 over the fields of `ranges`, where model_i is the engine's
`output` column at the data's time t_i (`studies.fit.model`: linear interpolation, at rest before
the model's start, the flight rule after its take-off), over a window fixed before the fit, so
every trial run has the same residual. A force plate's trace is read first
(`studies.fit.trial`): its quiet stance gives the body weight, the model's rest start, the
noise, and with the onset and take-off the window, the ranges and the fitted time zero. Then:

1. a global pass: the start and a Latin hypercube of `starts` points over the box
   (`scipy.stats.qmc.LatinHypercube`, seeded), run as one batch; the `REFINED` best go on (a
   sine's frequency makes the sum of squares multimodal);
2. from each, `scipy.optimize.least_squares` (trust-region reflective, inside the bounds, each
   parameter scaled by its range) with a forward-difference Jacobian whose steps follow the
   engine's output error (`studies.fit.derivatives`); the lowest converged cost is the fit. A
   failed trial point is a failed step. None converged: RunFailure, nothing written;
3. the intervals (`studies.fit.intervals`, `studies.fit.bootstrap`): Wald from the central-
   difference Jacobian, profile likelihood, residual bootstrap; and the verdict on the model
   (`studies.fit.verdict`).

Under several engines (`FitOptions.engines`) the trace is fitted under each and the spread of
their values is reported (`EngineSpread`).
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.run_options import ENGINES
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.validation import check_count
from mtc_mujoco.studies.fit import trial as trials
from mtc_mujoco.studies.fit.assemble import fit_one
from mtc_mujoco.studies.fit.model import FLIGHT_BALLISTIC
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, FitOptions
from mtc_mujoco.studies.fit.problem import parse_ranges
from mtc_mujoco.studies.fit.result import EngineSpread, FitResult

# worker processes per core at most (as a sweep's)
MAX_WORKERS_PER_CORE = 4
FIT_FILES = ["fit.json", "fit.png", "fit_timeseries.csv"]
# Outputs only the free scenario moves: a held plate's toe reaction is the body's weight
# whatever the muscle does, and its body does not rise.
FREE_OUTPUTS = (PLATE_OUTPUT, "foot_angle_rad", *FLIGHT_BALLISTIC)


def check_options(options: FitOptions) -> None:
    """The counts of the options (whole numbers in their ranges)."""
    check_count("starts", options.starts, 0)
    check_count("seed", options.seed, 0)
    check_count("max_evaluations", options.max_evaluations, 1)
    check_count("bootstrap", options.bootstrap, 0, 100_000)
    if options.bootstrap == 1:
        raise ArgumentError("<bootstrap> 1 gives no interval; give 0 or at least 2 refits")
    check_count("platform", options.platform, 1)
    if options.workers is not None:
        check_count("workers", options.workers, 1, MAX_WORKERS_PER_CORE * (os.cpu_count() or 1))
    if options.engines is not None:
        if not options.engines:
            raise ArgumentError("<engines> is empty; give engines, e.g. mujoco,bondgraph")
        unknown = [e for e in options.engines if e not in ENGINES]
        if unknown:
            raise ArgumentError(f"<engines>: unknown engine {unknown[0]!r}; choose from "
                                f"{', '.join(ENGINES)}")


def check_fitted(ranges: Any, spec: RunSpec) -> None:
    """The ranges parse, and no fitted field is also set."""
    if ranges is None:
        return
    both = sorted(set(spec.overrides) & {n for n, _, _ in parse_ranges(ranges)})
    if both:
        raise ArgumentError(f"{both[0]} is fitted; do not also set it (<fixed>)")


def fit_spec(spec: RunSpec | str | None, output: str, fields: dict[str, Any]) -> RunSpec:
    """The run the fit makes: ``spec`` and the run's fields, MuJoCo unless an engine is given,
    the scenario following the output unless given: the free one for `FREE_OUTPUTS` where the
    pivot is the toe and the engine runs it, else the paper's."""
    from mtc_mujoco.engines.registry import REGISTRY

    if isinstance(spec, RunSpec):
        return RunSpec.of(spec, **fields)
    scenario = spec if isinstance(spec, str) else fields.pop("scenario", None)
    fields.pop("scenario", None)
    if scenario is not None:
        return RunSpec.of(scenario, default_engine="mujoco", **fields)
    spec = RunSpec.of("free", default_engine="mujoco", **fields)
    engine = REGISTRY.get(spec.engine)
    free = output in FREE_OUTPUTS and spec.pivot == "toe" and \
        (engine is None or "free" in engine.capabilities.scenarios)
    return spec if free else dataclasses.replace(spec, scenario="paper")


def fit(data: Any, output: str = PLATE_OUTPUT, ranges: Any = None,
        spec: RunSpec | str | None = None, options: FitOptions | None = None,
        **fields: Any) -> FitResult:
    """Fit the `ranges` fields so the engine's `output` column matches a measured trace.

    data: a `Measurement` or a file (.csv, .mot/.sto, .c3d); output: a time-series column
    (default ``toe_reaction_force_N``, a force plate's trace) of the data's kind; ranges: the
    fitted fields, {name: (low, high)} or ``NAME=LOW:HIGH`` strings (``time_zero_s`` among them
    fits the data's time of the model's start; default for a force plate: from the data,
    `studies.fit.trial`); spec: the run (a `RunSpec` or the scenario's name; MuJoCo, and the
    scenario following the output, unless given); options: a `FitOptions`. Keyword fields are
    sorted into the options, the spec's own and `Parameters` fields held fixed.
    (`mtc_mujoco.fit` writes the fit's folder with ``out``.)

    Returns a FitResult. Raises ArgumentError for bad input (one line), RunFailure when the fit
    cannot go on (the message names the parameter values).
    """
    mine, rest = FitOptions.split(fields)
    options = FitOptions.make(options, **mine)
    check_options(options)
    spec = fit_spec(spec, output, dict(rest))
    check_fitted(ranges, spec)
    raw = trials.read_data(data, options)
    trials.check_output_quantity(output, raw)
    trial = trials.read_trial(raw, output, options)
    m = raw.shifted(options.time_zero_s) if options.time_zero_s is not None else raw
    engines = tuple(options.engines or (spec.engine,))
    results = [fit_one(m, trial, output, ranges, dataclasses.replace(spec, engine=e), options)
               for e in engines]
    if len(engines) == 1:
        return results[0]
    spread = EngineSpread(
        engines=engines,
        values={e: r.values for e, r in zip(engines, results, strict=True)},
        intervals={e: {n: p.ci95 for n, p in r.parameters.items()}
                   for e, r in zip(engines, results, strict=True)})
    return dataclasses.replace(results[0], engines=spread)
