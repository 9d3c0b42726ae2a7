"""A fit's problem: the ranges, the start, the box, the window and the weights, checked, and
the `FitProblem` they make (the base plan at the start, the output checked on a first run)."""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.run_options import MAX_DURATION_S
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.fit import trial as trials
from mtc_mujoco.studies.fit.model import TIME_ZERO, check_output, make_setup, run_window_s
from mtc_mujoco.studies.fit.options import FitOptions
from mtc_mujoco.studies.fit.solve import FitProblem

MAX_FITTED = 12


def parse_ranges(ranges: Any) -> list[tuple[str, float, float]]:
    """`ranges` as (name, low, high): a dict name -> (low, high) or (name, low, high) items, or
    ``NAME=LOW:HIGH`` strings; numeric fields (or ``time_zero_s``), low < high, each once."""
    from mtc_mujoco.studies.sensitivity.analysis import parse_range

    items = ranges.items() if isinstance(ranges, Mapping) else ranges
    out = []
    for item in items:
        text = item if isinstance(item, str) else None
        if text is None:
            name, *bounds = item if len(item) == 3 else (item[0], *item[1])
            text = f"{name}={float(bounds[0])!r}:{float(bounds[1])!r}"
        name, _, raw = text.partition("=")
        if name.strip() == TIME_ZERO:  # the shift is not a Parameters field; the same numbers
            out.append((TIME_ZERO, *parse_range(f"body_mass_kg={raw}")[1:]))
        else:
            out.append(parse_range(text))
    names = [n for n, _, _ in out]
    if not out:
        raise ArgumentError("give at least one fitted parameter, <ranges> NAME=LOW:HIGH")
    repeated = [n for n in names if names.count(n) > 1]
    if repeated:
        raise ArgumentError(f"{repeated[0]} is fitted twice; give each range once")
    if len(out) > MAX_FITTED:
        raise ArgumentError(f"{len(out)} fitted parameters; fit at most {MAX_FITTED} at once")
    return out


def start_values(ranges: list[tuple[str, float, float]], start: Mapping[str, float],
                 base: Parameters) -> np.ndarray:
    """The start of each range: `start`'s value (within the range, else refused), else the base
    parameters' value where it lies inside, else the range's middle."""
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
                    "start or widen the range")
        else:
            own = getattr(base, name) if name != TIME_ZERO else low
            value = own if low <= own <= high else 0.5 * (low + high)
        values.append(value)
    return np.array(values)


def check_box(ranges: list[tuple[str, float, float]], plan: Any) -> None:
    """Every corner of the box must give a valid plan over its run's window (`run_window_s`;
    l2 > l1, a step within the limits, ...): the fit moves only inside it."""
    from mtc_mujoco.core.invariants import check_plan
    from mtc_mujoco.engines.registry import plan_variant

    fields = [(n, lo, hi) for n, lo, hi in ranges if n != TIME_ZERO]
    for corner in itertools.product(*[(lo, hi) for _, lo, hi in fields]):
        values = dict(zip([n for n, _, _ in fields], corner, strict=True))
        try:
            params = plan.params.replace(**values)
            check_plan(plan.engine, plan.scenario, params, plan.drive)
            window = run_window_s(params, plan.duration_s, plan.drive.is_table)
            plan_variant(dataclasses.replace(plan, duration_s=window), params)
        except ArgumentError as error:
            shown = ", ".join(f"{k}={v:g}" for k, v in values.items())
            raise ArgumentError(
                f"the corner {shown} of the fitted ranges is refused ({error.template}); narrow "
                "the ranges so that every point inside is valid") from None


def _weights(m: Measurement, weights: Any) -> tuple[np.ndarray, str | None]:
    if weights is None:
        return np.ones(m.samples), None
    if isinstance(weights, str):
        if "weight" not in m.extra:
            raise ArgumentError(f"<weights> {weights!r} names a column of a data file; give one "
                                "weight a sample with a Measurement")
        return m.extra["weight"], weights
    values = np.asarray(weights, dtype=float)
    if values.shape != (m.samples,) or not np.all(np.isfinite(values)):
        raise ArgumentError(f"<weights> must be {m.samples} finite numbers, one a sample")
    if np.any(values < 0) or not np.any(values > 0):
        raise ArgumentError("<weights> must be >= 0 and not all 0")
    return values, "array"


def check_time_origin(m: Measurement, start_s: float, fitted_zero: bool,
                      given: bool = True) -> None:
    """The model starts at t = 0: a window before it is refused unless the time zero is fitted
    (the model is then at rest before it); ``given``: the window was the caller's, not the
    data's own span."""
    if start_s < 0.0 and not fitted_zero:
        what = "the window" if given else "the data"
        raise ArgumentError(
            f"{what} starts at {start_s:g} s, before the model's t = 0 (the start of the "
            "push); give <time_zero_s> or a <window_s> from 0")


def _window(m: Measurement, options: FitOptions, trial: trials.TrialDefaults,
            fitted_zero: bool) -> tuple[float, float]:
    given = options.window_s
    if given is not None:
        if len(given) != 2:
            raise ArgumentError(f"<window_s> must be (start, end) in s, got {given!r}")
        start, end = float(given[0]), float(given[1])
        if not start < end:
            raise ArgumentError(f"<window_s> {start:g}:{end:g} s must have start < end")
    elif trial.window_s is not None:
        start, end = trial.window_s
    else:
        start, end = float(m.time_s[0]), float(m.time_s[-1])
    check_time_origin(m, start, fitted_zero, given is not None)
    if min(end, float(m.time_s[-1])) > MAX_DURATION_S:
        what = "the data runs" if given is None else "<window_s> runs"
        raise ArgumentError(
            f"{what} to {min(end, float(m.time_s[-1])):g} s, beyond the model's "
            f"{MAX_DURATION_S:g} s (Eq. 1 is one push); give a <window_s> that ends by "
            f"{MAX_DURATION_S:g} s"
        )
    return start, end


def make_problem(m: Measurement, output: str, ranges: list[tuple[str, float, float]],
                 spec: RunSpec, options: FitOptions, trial: trials.TrialDefaults,
                 start: Mapping[str, float]) -> FitProblem:
    """The fit's fixed parts: the window cut, the base plan at the start (every choice checked
    by `make_plan`), the box's corners checked, the output checked on a first run."""
    from mtc_mujoco.engines.registry import make_plan, run_parameters
    from mtc_mujoco.studies.fit.derivatives import make_steps
    from mtc_mujoco.studies.fit.model import model_series

    names = tuple(n for n, _, _ in ranges)
    fitted_zero = TIME_ZERO in names
    weights, label = _weights(m, options.weights)
    window = _window(m, options, trial, fitted_zero)
    windowed = m.window(*window)
    keep = (m.time_s >= window[0]) & (m.time_s <= window[1])
    if np.count_nonzero(weights[keep] > 0) <= len(names):
        raise ArgumentError(f"{len(names)} parameters need more than {len(names)} samples")
    base = run_parameters(spec.scenario, spec.params, dict(spec.overrides), spec.counter_movement)
    x0 = start_values(ranges, start, base)
    earliest = min(lo for n, lo, _ in ranges if n == TIME_ZERO) if fitted_zero else 0.0
    fields: dict[str, Any] = {n: float(v) for n, v in zip(names, x0, strict=True)
                              if n != TIME_ZERO}
    start_params = run_parameters(spec.scenario, spec.params, {**spec.overrides, **fields},
                                  spec.counter_movement)
    needed = max(window[1] - earliest, 1e-3)
    plan = make_plan(spec, duration_s=run_window_s(start_params, needed), **fields)
    check_box(ranges, dataclasses.replace(plan, duration_s=needed))
    setup = make_setup(plan, names, output, windowed.time_s, earliest)
    ts, _ = model_series(setup, x0)
    check_output(ts, output, plan.engine)
    return FitProblem(setup=setup, measurement=windowed, data=windowed.value,
                      weights=weights[keep], lower=np.array([lo for _, lo, _ in ranges]),
                      upper=np.array([hi for _, _, hi in ranges]), start=x0, window_s=window,
                      steps=make_steps(setup.base, names), max_evaluations=options.max_evaluations,
                      weights_label=label)


