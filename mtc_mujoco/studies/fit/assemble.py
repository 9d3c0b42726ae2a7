"""One fit from its trace to its `FitResult`: the fit's defaults from the trial, the problem,
the search, the three intervals and the verdict (the steps `studies.fit.fitting` states)."""

from __future__ import annotations

from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.fit import trial as trials
from mtc_mujoco.studies.fit.derivatives import STEP_RULE
from mtc_mujoco.studies.fit.intervals import (
    CONDITION_LIMIT,
    Profile,
    Wald,
    disagreement,
    profile,
    wald,
)
from mtc_mujoco.studies.fit.model import TIME_ZERO, evaluate, plan_at
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, FitOptions
from mtc_mujoco.studies.fit.problem import make_problem, parse_ranges
from mtc_mujoco.studies.fit.result import FitParameter, FitResult
from mtc_mujoco.studies.fit.solve import FitProblem, best_fit, check_cost, global_pass
from mtc_mujoco.studies.fit.verdict import verdict

AT_BOUND = 1e-6  # a value this fraction of its range from a bound is reported at that bound
HELD_RULE = ("the quiet stance's weight W is held at its mean; its standard error SD / sqrt(m) "
             "enters the Wald covariance through the fit's sensitivity to it")


def fit_one(m: Measurement, trial: trials.TrialDefaults, output: str, ranges: Any,
            spec: RunSpec, options: FitOptions) -> FitResult:
    """The fit of one trace under one engine (`fitting.fit` reads the trace and its trial)."""
    from mtc_mujoco.engines.registry import run_parameters

    given = parse_ranges(ranges) if ranges is not None else None
    fitted = {n for n, _, _ in given or []}
    base = run_parameters(spec.scenario, spec.params, dict(spec.overrides), spec.counter_movement)
    rest = trials.rest_overrides(base, trial.events, set(spec.overrides) | fitted,
                                 spec.engine) if options.rest_start else {}
    if rest:
        fields: dict[str, Any] = dict(rest)
        spec = RunSpec.of(spec, **fields)
        base = base.replace(**rest)
    start = dict(options.start)
    zero = trial.time_zero_range_s
    if given is not None and zero is not None and TIME_ZERO not in fitted:
        given = [*given, (TIME_ZERO, *zero)]  # the trace has a quiet stance: t0 is fitted
        start.setdefault(TIME_ZERO, 0.5 * (zero[0] + zero[1]))
    if given is None:
        if output != PLATE_OUTPUT:
            raise ArgumentError(f"give <ranges> of the fields to fit to {output} (the data "
                                f"suggests ranges for {PLATE_OUTPUT} only)")
        given = trials.data_ranges(base, trial)
        start = {**trials.data_start(given), **start}
    problem = make_problem(m, output, given, spec, options, trial, start)
    check_cost(problem, options.starts)  # the whole fit's time and memory, before its runs
    fixed = {k: v for k, v in spec.overrides.items() if k not in rest}
    return solve_problem(problem, given, output, options, trial, rest, fixed)


def _jacobians(problem: FitProblem, x: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
    """The central-difference Jacobian at the fit and what fit.json says of it (its steps, the
    engine's error they follow, how much it moves when the steps are halved)."""
    jac = problem.jacobian(x, central=True)
    half = problem.jacobian(x, central=True, scale=0.5)
    norms = np.maximum(np.linalg.norm(jac, axis=0), 1e-300)
    change = float(np.max(np.linalg.norm(jac - half, axis=0) / norms))
    names = problem.setup.names
    steps = problem.steps
    info = {"method": "central differences of the model in contact (the take-off held at the "
            "fit's); one-sided at a bound", "output_relative_error": steps.eps,
            "error_source": steps.source, "step_rule": STEP_RULE,
            "steps": dict(zip(names, map(float, steps.central(x, problem.lower, problem.upper)),
                              strict=True)),
            "optimiser_steps": dict(zip(names, map(float, steps.forward(
                x, problem.lower, problem.upper)), strict=True)),
            "step_halving_change": change}
    return jac, info


def _held_weight(problem: FitProblem, x: np.ndarray, trial: trials.TrialDefaults,
                 rest: dict[str, float]) -> tuple[np.ndarray, float] | None:
    """(d residual / d W, var W) of the quiet stance's weight W the rest start holds (its
    standard error SD / sqrt(m)), by central differences of the rest fields at the fit."""
    import dataclasses

    events = trial.events
    if not rest or events.noise_N is None or trial.quiet_samples < 2:
        return None
    base = problem.setup.base.params
    weight = base.body_mass_kg * base.gravity_m_per_s2
    h = (3.0 * problem.steps.eps) ** (1.0 / 3.0) * weight
    lever = base.toe_to_ankle_m / (base.toe_to_heel_m - base.toe_to_ankle_m)
    rows = []
    for sign in (1.0, -1.0):
        moved = {"body_mass_kg": (weight + sign * h) / base.gravity_m_per_s2,
                 "force_offset_N": (weight + sign * h) * lever}
        params = base.replace(**{k: v for k, v in moved.items() if k in rest})
        setup = dataclasses.replace(problem.setup, base=dataclasses.replace(
            problem.setup.base, params=params), cache={}, runs=0)
        moved_problem = dataclasses.replace(problem, setup=setup, cache={})
        rows.append(moved_problem.residuals(x[None, :], problem.contact_at(x))[0])
        problem.setup.runs += setup.runs
    column = (rows[0] - rows[1]) / (2.0 * h)
    if not np.all(np.isfinite(column)):
        return None
    return column, events.noise_N**2 / trial.quiet_samples


def _noise(output: str, trial: trials.TrialDefaults) -> tuple[float, str, int] | None:
    events = trial.events
    if output == PLATE_OUTPUT and events.noise_N is not None and trial.quiet_samples > 1:
        return events.noise_N, "the quiet stance's SD", trial.quiet_samples
    return None


def solve_problem(problem: FitProblem, ranges: list[tuple[str, float, float]], output: str,
                  options: FitOptions, trial: trials.TrialDefaults, rest: dict[str, float],
                  fixed: dict[str, Any]) -> FitResult:
    """The global pass, the local fits, the intervals and the verdict: a FitResult."""
    from mtc_mujoco.studies.fit.bootstrap import bootstrap

    setup = problem.setup
    candidates, pass_info = global_pass(problem, options.starts, options.seed)
    best = best_fit(problem, candidates)
    x = np.asarray(best.x, dtype=float)
    r = problem.residual(x)
    model, flight = problem.cache["model"], setup.flight_samples[0]
    jac, jacobian = _jacobians(problem, x)
    names = list(setup.names)
    held = _held_weight(problem, x, trial, rest)
    w = wald(problem, x, r, jac, names, held)
    if held is not None:
        jacobian["held_weight_N"] = {"standard_error": float(np.sqrt(held[1])),
                                     "rule": HELD_RULE}
    profiles = {j: profile(problem, x, float(r @ r), w, j) for j in range(len(x))} \
        if options.profile else {}
    boot = bootstrap(problem, x, model, w.dof, options.bootstrap, options.seed,
                     options.workers) if options.bootstrap else None
    used = problem.weights > 0
    residual = (problem.data - model)[used]
    unit = output.rpartition("_")[2]
    v = verdict(residual, len(w.keep), unit, _noise(output, trial))
    parameters = _parameters(problem, ranges, x, w, profiles, boot.intervals if boot else {})
    optimizer = {"method": "scipy.optimize.least_squares, trf", "status": int(best.status),
                 "message": str(best.message), "cost": float(best.cost),
                 "evaluations": int(best.nfev)}
    return FitResult(
        output=output, parameters=parameters, correlation_names=[names[j] for j in w.keep],
        correlation=w.correlation, residual_rms=float(np.sqrt(np.mean((problem.data - model)
                                                                     ** 2))),
        sigma=w.sigma, degrees_of_freedom=w.dof, condition_number=w.condition,
        model_runs=setup.runs + (boot.runs if boot else 0), times_s=problem.measurement.time_s,
        data=problem.data, model=model, weights=problem.weights,
        start_model=evaluate(setup, problem.start[None, :])[0], measurement=problem.measurement,
        params=setup.params_at(x), plan=plan_at(setup, x), window_s=problem.window_s,
        time_zero_s=setup.shift_at(x), global_pass=pass_info, optimizer=optimizer,
        jacobian={**jacobian, "condition_limit": CONDITION_LIMIT}, verdict=v,
        events=trial.events, rest=rest, failures=setup.failures.as_dict(),
        flight_samples=flight, weights_label=problem.weights_label, fixed=dict(fixed),
        bootstrap=boot.as_dict() if boot else None)


def _parameters(problem: FitProblem, ranges: list[tuple[str, float, float]], x: np.ndarray,
                w: Wald, profiles: dict[int, Profile],
                boot: dict[int, tuple[float, float]]) -> dict[str, FitParameter]:
    """The `FitParameter` of each range, with its three intervals and their disagreements."""
    out = {}
    for j, (name, low, high) in enumerate(ranges):
        width = high - low
        bound = ("lower" if x[j] - low <= AT_BOUND * width else
                 "upper" if high - x[j] <= AT_BOUND * width else None)
        prof = profiles.get(j)
        wald_ci = w.ci.get(j)
        reference, kind = (wald_ci, "Wald") if wald_ci is not None else (
            prof.interval if prof else None, "profile")
        notes = [disagreement(name, float(x[j]), reference, other, label)
                 for other, label in ((prof.interval if prof and wald_ci else None, "profile"),
                                      (boot.get(j), "bootstrap"))]
        notes = [n.replace("the Wald's", f"the {kind}'s") for n in notes if n]
        out[name] = FitParameter(
            name=name, value=float(x[j]), start=float(problem.start[j]), bounds=(low, high),
            stderr=w.stderr.get(j), ci95=wald_ci,
            identifiable=j in w.keep and (j not in w.reasons or j in w.withheld),
            reason=w.reasons.get(j, ""), at_bound=bound,
            profile_ci95=prof.interval if prof else None, profile_note=prof.note if prof else "",
            bootstrap_ci95=boot.get(j), disagreement=tuple(notes))
    return out
