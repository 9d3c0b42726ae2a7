"""Fitting chosen `Parameters` fields to a measured trace by least squares.

`fit(data, output, ranges, ...)` (and ``mtc-mujoco fit``) minimises
sum_i (w_i (model_i - data_i))^2 over the fields of `ranges`, where model_i is the engine's
`output` column at the data's time t_i (`fit_model`: linear interpolation, the flight rule after
take-off), over a window fixed before the fit (the data's span, or `window_s`), so every trial
run has the same residual. The steps:

1. a global pass: the start and a Latin hypercube of `starts` points over the box
   (`scipy.stats.qmc.LatinHypercube`, seeded), run as one batch; the `REFINED` best go on (a
   sine's frequency makes the sum of squares multimodal);
2. from each, `scipy.optimize.least_squares` (trust-region reflective, inside the bounds, each
   parameter scaled by its range), with a finite-difference Jacobian run as one batch per
   evaluation (`FD_STEP` of each range, forward, backward at the upper bound); the lowest
   converged cost is the fit. None converged: RunFailure, nothing written;
3. the uncertainty from the Jacobian J of the weighted residual at the fit:
   cov = s^2 (J^T J)^-1 with s^2 = RSS / (n - p) (n the samples of non-zero weight), standard
   errors sqrt(diag cov), 95 % intervals value +- t_{0.975, n-p} stderr (Student's t), the
   correlation matrix. A parameter the data cannot identify has no interval: one whose column
   of J is zero (the output does not depend on it), or, while the condition number of J with
   unit-norm columns exceeds `CONDITION_LIMIT`, the one with the largest share of the direction
   the data does not see (set aside in turn); and one whose 95 % interval is wider than its
   whole range.

The files (`fit_files`, and `mtc_mujoco.studies.fit.outputs` for the folder and its figure):
DIR/fit.json, DIR/fit.png and DIR/fit_timeseries.csv.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.measurement import Measurement, dimension_of, split_unit
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.run_options import MAX_DURATION_S
from mtc_mujoco.core.validation import check_count
from mtc_mujoco.studies.fit.model import evaluate
from mtc_mujoco.studies.fit.solve import (
    FitParameter,
    FitProblem,
    best_fit,
    check_cost,
    fit_parameters,
    global_pass,
    uncertainty,
)

FIT_FILES = ["fit.json", "fit.png", "fit_timeseries.csv"]


@dataclass
class FitResult:
    """A finished fit: the parameters (`FitParameter` by name), their correlation, the residual,
    the fitted model at the data's times and what made it (engine, scenario, window, runs)."""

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
    window_s: tuple[float, float]
    global_pass: dict
    optimizer: dict
    flight_samples: int
    weights_label: str | None = None
    fixed: dict = field(default_factory=dict)

    @property
    def values(self) -> dict[str, float]:
        """The fitted values by name."""
        return {name: p.value for name, p in self.parameters.items()}

    @property
    def unit(self) -> str:
        """The output's SI unit, as its name ends (``N``, ``m``, ``m_per_s``)."""
        parts = split_unit(self.output)
        return parts[1] if parts else ""


def parse_ranges(ranges) -> list[tuple[str, float, float]]:
    """`ranges` as (name, low, high): a dict name -> (low, high) or (name, low, high) items, or
    ``NAME=LOW:HIGH`` strings; numeric fields, low < high, each once."""
    from mtc_mujoco.studies.sensitivity.analysis import parse_range

    items = ranges.items() if isinstance(ranges, dict) else ranges
    out = []
    for item in items:
        if isinstance(item, str):
            out.append(parse_range(item))
            continue
        name, *bounds = item if len(item) == 3 else (item[0], *item[1])
        out.append(parse_range(f"{name}={float(bounds[0])!r}:{float(bounds[1])!r}"))
    names = [n for n, _, _ in out]
    if not out:
        raise ArgumentError("give at least one fitted parameter, <ranges> NAME=LOW:HIGH")
    repeated = [n for n in names if names.count(n) > 1]
    if repeated:
        raise ArgumentError(f"{repeated[0]} is fitted twice; give each range once")
    return out


def start_values(ranges, start: dict | None, base: Parameters) -> np.ndarray:
    """The start of each range: `start`'s value (within the range, else refused), else the base
    parameters' value where it lies inside, else the range's middle."""
    start = dict(start or {})
    names = [n for n, _, _ in ranges]
    unknown = sorted(set(start) - set(names))
    if unknown:
        raise ArgumentError(f"<start> {unknown[0]} is not a fitted parameter ({', '.join(names)})")
    values = []
    for name, low, high in ranges:
        value = start.get(name)
        if value is not None:
            value = float(value)
            if not low <= value <= high:
                raise ArgumentError(
                    f"<start> {name}={value:g} lies outside its range {low:g}:{high:g}; move the "
                    "start or widen the range"
                )
        else:
            own = getattr(base, name)
            value = own if low <= own <= high else 0.5 * (low + high)
        values.append(value)
    return np.array(values)


def check_box(ranges, base: Parameters) -> None:
    """Every corner of the box must be a valid Parameters (Eq. 1's A <= C, l2 > l1, ...): the
    fit moves only inside it."""
    import itertools

    if len(ranges) > 12:
        raise ArgumentError(f"{len(ranges)} fitted parameters; fit at most 12 at once")
    for corner in itertools.product(*[(lo, hi) for _, lo, hi in ranges]):
        values = dict(zip([n for n, _, _ in ranges], corner, strict=True))
        try:
            base.replace(**values)
        except ArgumentError as error:
            shown = ", ".join(f"{k}={v:g}" for k, v in values.items())
            raise ArgumentError(
                f"the corner {shown} of the fitted ranges is refused ({error.template}); narrow "
                "the ranges so that every point inside is valid"
            ) from None


def check_output_unit(output: str, measurement: Measurement) -> None:
    """The output and the data must measure the same thing (a force against a force)."""
    if dimension_of(output) is None:
        raise ArgumentError(f"<output> {output!r} names no time-series column with a unit")
    if dimension_of(output) != measurement.dimension:
        raise ArgumentError(
            f"<output> {output} is a {dimension_of(output)}, the data {measurement.name} a "
            f"{measurement.dimension}; fit an output of the data's kind"
        )


def read_data(data, *, column=None, platform=1, lowpass_hz=None, flip_sign=False,
              time_zero_s=None, weights=None) -> Measurement:
    """`data` as a Measurement: one given, or a file read (`read_measurement`); a weights
    column name is read with it."""
    if isinstance(data, Measurement):
        if column is not None or lowpass_hz is not None or flip_sign or time_zero_s is not None:
            raise ArgumentError("<data> is a Measurement already; filter or shift it with its "
                                "own methods (lowpass, shifted)")
        return data
    from mtc_mujoco.core.measurement_readers import read_measurement

    return read_measurement(data, column, platform=platform, flip_sign=flip_sign,
                            lowpass_hz=lowpass_hz, time_zero_s=time_zero_s,
                            weights_column=weights if isinstance(weights, str) else None)


def _weights(measurement: Measurement, weights) -> tuple[np.ndarray, str | None]:
    if weights is None:
        return np.ones(measurement.samples), None
    if isinstance(weights, str):
        if "weight" not in measurement.extra:
            raise ArgumentError(
                f"<weights> {weights!r} names a column of a data file; give one weight a sample "
                "with a Measurement"
            )
        return measurement.extra["weight"], weights
    values = np.asarray(weights, dtype=float)
    if values.shape != (measurement.samples,) or not np.all(np.isfinite(values)):
        raise ArgumentError(f"<weights> must be {measurement.samples} finite numbers, one a sample")
    if np.any(values < 0) or not np.any(values > 0):
        raise ArgumentError("<weights> must be >= 0 and not all 0")
    return values, "array"


def _window(measurement: Measurement, window_s) -> tuple[Measurement, tuple[float, float]]:
    """The data inside ``window_s`` (None: all of it), within the model's span: from its t = 0
    to at most MAX_DURATION_S."""
    check_time_origin(measurement, window_s is not None)
    start, end = (measurement.time_s[0], measurement.time_s[-1]) if window_s is None else window_s
    start, end = float(start), float(end)
    if not 0.0 <= start < end:
        raise ArgumentError(
            f"<window_s> {start:g}:{end:g} s must satisfy 0 <= start < end (the model starts at "
            "t = 0: shift the data with <time_zero_s>)"
        )
    if min(end, float(measurement.time_s[-1])) > MAX_DURATION_S:
        what = "the data runs" if window_s is None else "<window_s> runs"
        raise ArgumentError(
            f"{what} to {min(end, float(measurement.time_s[-1])):g} s, beyond the model's "
            f"{MAX_DURATION_S:g} s (Eq. 1 is one push); give a <window_s> that ends by "
            f"{MAX_DURATION_S:g} s"
        )
    return measurement.window(start, end), (start, end)


def check_time_origin(measurement: Measurement, windowed: bool = False) -> None:
    """The model starts at t = 0: data before it is refused (unless a window leaves it out)."""
    if measurement.time_s[0] < 0.0 and not windowed:
        raise ArgumentError(
            f"the data starts at {measurement.time_s[0]:g} s, before the model's t = 0 (the "
            "start of the push); give <time_zero_s> or a <window_s> from 0"
        )


def make_problem(measurement: Measurement, output: str, ranges, start, choices: dict,
                 window_s=None, weights=None) -> FitProblem:
    """The fit's fixed parts: ranges checked against the base parameters, the window cut, the
    base plan made (every choice checked by `make_plan`) and the output checked on a first run
    at the start."""
    from mtc_mujoco.engines.registry import run_parameters
    from mtc_mujoco.studies.fit.model import check_output, make_setup, model_series

    check_output_unit(output, measurement)
    weight_values, label = _weights(measurement, weights)
    windowed, window = _window(measurement, window_s)
    keep = (measurement.time_s >= window[0]) & (measurement.time_s <= window[1])
    weight_values = weight_values[keep]
    names = tuple(n for n, _, _ in ranges)
    base = run_parameters(choices["scenario"], choices.get("params"), choices["overrides"],
                          choices.get("counter_movement", False))
    check_box(ranges, base)
    x0 = start_values(ranges, start, base)
    if np.count_nonzero(weight_values > 0) <= len(names):
        raise ArgumentError(f"{len(names)} parameters need more than {len(names)} samples")
    plan_choices = {k: v for k, v in choices.items() if k not in ("overrides",)}
    plan_choices.update(choices["overrides"])
    setup = make_setup(plan_choices, names, dict(zip(names, map(float, x0), strict=True)),
                       output, windowed.time_s)
    ts, summary = model_series(setup, x0)
    check_output(ts, output, setup.base.engine)
    lower = np.array([lo for _, lo, _ in ranges])
    upper = np.array([hi for _, _, hi in ranges])
    return FitProblem(setup, windowed, weight_values, lower, upper, x0, window, label)


def solve(problem: FitProblem, ranges, output: str, starts: int, seed: int,
          fixed: dict) -> FitResult:
    """The global pass, the local fits and the uncertainty at the best: a FitResult."""
    candidates, pass_info = global_pass(problem, starts, seed)
    best = best_fit(problem, candidates)
    x = np.asarray(best.x, dtype=float)
    r = problem.residual(x)
    model = problem.cache["model"]
    flight = problem.setup.flight_samples[0]
    jac = problem.jacobian(x)
    names = [n for n, _, _ in ranges]
    stats = uncertainty(problem, x, r, jac, names)
    start_model = evaluate(problem.setup, problem.start[None, :])[0]
    params = problem.setup.params_at(x)
    from mtc_mujoco.engines.registry import plan_variant

    plan = plan_variant(problem.setup.base, params)
    optimizer = {"method": "scipy.optimize.least_squares, trf", "status": int(best.status),
                 "message": str(best.message), "cost": float(best.cost),
                 "evaluations": int(best.nfev)}
    return FitResult(
        output, fit_parameters(problem, ranges, x, stats), [names[j] for j in stats["keep"]],
        stats["correlation"], float(np.sqrt(np.mean((problem.data - model) ** 2))),
        stats["sigma"], stats["dof"], stats["condition"], problem.setup.runs,
        problem.measurement.time_s, problem.data, model, problem.weights, start_model,
        problem.measurement, params, plan, problem.window_s, pass_info, optimizer, flight,
        problem.weights_label, dict(fixed),
    )


def fit(
    data,
    output: str,
    ranges,
    *,
    start: dict | None = None,
    scenario: str = "paper",
    engine: str = "mujoco",
    pivot: str = "toe",
    timestep_s: float | None = None,
    window_s: tuple[float, float] | None = None,
    weights=None,
    starts: int = 16,
    seed: int = 0,
    max_evaluations: int = 100,
    params: Parameters | None = None,
    counter_movement: bool = False,
    column: str | None = None,
    platform: int = 1,
    lowpass_hz: float | None = None,
    flip_sign: bool = False,
    time_zero_s: float | None = None,
    **overrides,
) -> FitResult:
    """Fit the `ranges` fields so the engine's `output` column matches a measured trace.

    data: a `Measurement` or a file (.csv, .mot/.sto, .c3d; read with `column`, `platform`,
    `lowpass_hz`, `flip_sign`, `time_zero_s` as `read_measurement` does); output: a time-series
    column (``toe_reaction_force_N``, ``tendon_force_N``, ``body_height_m``, ...) of the data's
    kind; ranges: the fitted fields, {name: (low, high)} or ``NAME=LOW:HIGH`` strings; start:
    {name: value} inside the ranges (default the base value where inside, else the middle);
    scenario, engine, pivot, timestep_s, params, counter_movement, overrides: the run, as for
    `simulate` (the overrides are held fixed); window_s: (start, end) [s] of the data fitted
    (default its span); weights: a column of the data file, or one weight >= 0 per sample (the
    residual is w (model - data)); starts: Latin-hypercube points of the global pass (0: the
    start alone); seed: its seed; max_evaluations: residual evaluations per local fit before
    it counts as not converged. (`mtc_mujoco.fit` writes the fit's folder with ``out``.)

    Returns a FitResult. Raises ArgumentError for bad input (one line), RunFailure when a model
    run fails or the fit does not converge.
    """
    ranges = parse_ranges(ranges)
    _check_pass(starts, seed)
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int) \
            or max_evaluations < 1:
        raise ArgumentError(
            f"<max_evaluations> must be a whole number >= 1, got {max_evaluations!r}"
        )
    both = sorted(set(overrides) & {n for n, _, _ in ranges})
    if both:
        raise ArgumentError(f"{both[0]} is fitted; do not also set it (<fixed>)")
    measurement = read_data(data, column=column, platform=platform, lowpass_hz=lowpass_hz,
                            flip_sign=flip_sign, time_zero_s=time_zero_s, weights=weights)
    choices = {"scenario": scenario, "engine": engine, "pivot": pivot, "timestep_s": timestep_s,
               "params": params, "counter_movement": counter_movement, "overrides": overrides}
    problem = make_problem(measurement, output, ranges, start, choices, window_s, weights)
    problem.max_evaluations = max_evaluations
    check_cost(problem, starts)  # the whole fit's time and memory, before its runs
    return solve(problem, ranges, output, starts, seed, overrides)


def _check_pass(starts, seed) -> None:
    for name, value in (("starts", starts), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
            raise ArgumentError(f"<{name}> must be a whole number >= 0, got {value!r}")
    check_count("starts", int(starts), 0)  # at most MAX_COUNT: far above, numpy cannot draw them


def format_fit(result: FitResult) -> str:
    """The fit as printed: one row per parameter (value, stderr, 95 % interval, start,
    bounds), then the residual and the runs."""
    lines = [f"{'parameter':28} {'value':>12} {'stderr':>10} {'95 % interval':>27} "
             f"{'start':>10} {'range':>19}"]
    for name, p in result.parameters.items():
        if p.ci95 is None:
            middle = f"{'-':>10} {'not identifiable':>27}"
        else:
            middle = f"{p.stderr:10.3g} {f'[{p.ci95[0]:.6g}, {p.ci95[1]:.6g}]':>27}"
        bounds = f"{p.bounds[0]:g}:{p.bounds[1]:g}" + (f" (at {p.at_bound})" if p.at_bound else "")
        lines.append(f"{name:28} {p.value:12.6g} {middle} {p.start:10.4g} {bounds:>19}")
        if p.reason:
            lines.append(f"  {name}: {p.reason}")
    lines.append(
        f"{result.output} on the {result.plan.engine} engine, {result.plan.scenario} scenario: "
        f"residual RMS {result.residual_rms:.4g} {result.unit} over {result.times_s.size} samples "
        f"({result.window_s[0]:g} to {result.window_s[1]:g} s), {result.model_runs} model runs"
    )
    return "\n".join(lines)
