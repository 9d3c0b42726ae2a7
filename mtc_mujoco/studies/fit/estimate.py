"""The paper's two readings of a force-plate trace, side by side: the Achilles tendon force
implied by a measured toe force R(t) under the ankle pivot and under the toe-pivot model.

* Ankle pivot (the paper's section 2.4, Fig. 6-8; no model): the plate balanced about the
  ankle, T = R l1 / (l2 - l1) (3 R with Table 1's levers), and the lever read the other way
  round, T = R (l2 - l1) / l1 (R / 3, the reading behind the paper's 350 N), over the data's
  own contact: from the model's t = 0 (the fit's time zero) to the data's last sample before
  its take-off;
* toe pivot (Fig. 12 and 15): the tendon force of a model fitted to R(t), a fit folder's
  (`EstimateOptions.fit_dir`) or one fitted on the way (the fit's defaults: the free scenario,
  the ranges from the data), up to the model's own take-off (its cells are empty after it).
  Its peaks carry 95 % intervals propagated from the fit's covariance (the gradient by central
  differences at the fit's steps, Student's t on the fit's degrees of freedom).

The files (written by `mtc_mujoco.studies.fit.outputs`): estimate.csv (`COLUMNS`),
estimate.json (`estimate_dict`), estimate.png.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.plate_events import plate_events
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.core.results import ankle_pivot_readings_N
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.fit import trial as trials
from mtc_mujoco.studies.fit.model import TIME_ZERO, contact_end, sample_output
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, EstimateOptions, FitOptions
from mtc_mujoco.studies.fit.result import FitResult

ESTIMATE_FILES = ["estimate.csv", "estimate.json", "estimate.png"]
COLUMNS = ("time_s", "measured_toe_force_N", "tendon_force_from_toe_force_N",
           "tendon_force_from_toe_force_inverted_lever_N", "tendon_force_N",
           "toe_reaction_force_N")
MODEL_PEAKS = ("tendon_force_peak_N", "tendon_force_at_toe_force_peak_N")


@dataclass(frozen=True, kw_only=True)
class Estimate:
    """The readings at the data's times in contact (`table`, columns `COLUMNS`; the model's
    NaN after its take-off), their peaks and the model peaks' 95 % intervals, the fit they used
    (a FitResult fitted on the way, or None with `fit_dir`), the fitted model's plan, its time
    zero in the data's clock, the measurement and the contact span [s]."""

    table: dict[str, np.ndarray]
    peaks: dict[str, float]
    intervals: dict[str, tuple[float, float] | None]
    plan: RunPlan
    measurement: Measurement
    time_zero_s: float
    contact_s: tuple[float, float]
    fit: FitResult | None = None
    fit_dir: str | None = None
    fitted: dict[str, float] = field(default_factory=dict)


def model_readings(plan: RunPlan, times_s: np.ndarray, zero_s: float,
                   measured: np.ndarray) -> dict[str, Any]:
    """The fitted model's tendon force and toe reaction at the data's `times_s` (NaN after its
    take-off) and their peaks; the model is run over the span the times need."""
    import dataclasses

    from mtc_mujoco.engines.registry import plan_variant
    from mtc_mujoco.engines.simulate import run_plan

    end = max(float(times_s[-1]) - zero_s, plan.timestep_s)
    run = plan_variant(dataclasses.replace(plan, duration_s=end + plan.timestep_s,
                                           duration_given=True), plan.params)
    result = run_plan(run)
    ts, summary = result.timeseries, result.summary
    tau = times_s - zero_s
    inside = tau <= contact_end(ts, summary)
    out: dict[str, Any] = {"run": run}
    for column in ("tendon_force_N", PLATE_OUTPUT):
        values, _ = sample_output(ts, summary, column, tau, run.params, inside)
        out[column] = np.where(inside, values, np.nan)
    tendon = out["tendon_force_N"]
    i = int(np.argmax(measured))
    out["tendon_force_peak_N"] = float(np.nanmax(tendon))
    out["tendon_force_peak_time_s"] = float(times_s[int(np.nanargmax(tendon))])
    out["tendon_force_at_toe_force_peak_N"] = float(tendon[i]) if inside[i] else math.nan
    return out


def _peaks(times: np.ndarray, toe: np.ndarray, model: dict[str, Any]) -> dict[str, float]:
    balance, inverted = map(np.asarray, ankle_pivot_readings_N(model["run"].params, toe))
    i = int(np.argmax(toe))
    peaks = {
        "measured_toe_force_peak_N": float(toe[i]),
        "toe_force_peak_time_s": float(times[i]),
        "tendon_force_from_toe_force_N": float(balance[i]),
        "tendon_force_from_toe_force_inverted_lever_N": float(inverted[i]),
        "tendon_force_at_toe_force_peak_N": model["tendon_force_at_toe_force_peak_N"],
        "tendon_force_peak_N": model["tendon_force_peak_N"],
        "tendon_force_peak_time_s": model["tendon_force_peak_time_s"],
        "toe_pivot_over_inverted_lever": model["tendon_force_peak_N"] / float(inverted[i]),
        "contact_samples": int(times.size),
        "model_contact_samples": int(np.count_nonzero(np.isfinite(model["tendon_force_N"]))),
    }
    return {k: v for k, v in peaks.items() if not (isinstance(v, float) and math.isnan(v))}


def _propagated(plan: RunPlan, record: dict[str, Any], times: np.ndarray, zero_s: float,
                toe: np.ndarray, peaks: dict[str, float]) -> dict[str, tuple[float, float] | None]:
    """The model peaks' 95 % intervals from the fit's covariance (module doc)."""
    from scipy.stats import t as student

    from mtc_mujoco.studies.fit.files import covariance

    names, cov = covariance(record)
    steps = record.get("jacobian", {}).get("steps")
    if not names or steps is None:  # no Wald interval, or a fit folder without its steps
        return dict.fromkeys(MODEL_PEAKS)
    gradient = np.zeros((len(MODEL_PEAKS), len(names)))
    for k, name in enumerate(names):
        sides = []
        for sign in (1.0, -1.0):
            h = sign * steps[name]
            shifted = zero_s + h if name == TIME_ZERO else zero_s
            moved = plan if name == TIME_ZERO else \
                _with(plan, name, record["parameters"][name]["value"] + h)
            sides.append(model_readings(moved, times, shifted, toe))
        gradient[:, k] = [(sides[0][p] - sides[1][p]) / (2 * steps[name]) for p in MODEL_PEAKS]
    quantile = float(student.ppf(0.975, record["degrees_of_freedom"]))
    out: dict[str, tuple[float, float] | None] = {}
    for row, key in zip(gradient, MODEL_PEAKS, strict=True):
        se = math.sqrt(max(float(row @ cov @ row), 0.0))
        value = peaks.get(key)
        out[key] = None if value is None or not math.isfinite(se) else \
            (value - quantile * se, value + quantile * se)
    return out


def _with(plan: RunPlan, name: str, value: float) -> RunPlan:
    import dataclasses

    return dataclasses.replace(plan, params=plan.params.replace(**{name: value}))


def _advice(spec: RunSpec, name: str) -> str:
    if spec.scenario != "free":
        return ("use <scenario> free: a held plate's toe force is the body's weight whatever "
                "the muscle does")
    return f"narrow {name}'s range, fix it with <fixed> {name}=VALUE, or give <fit_dir>"


def _fitted(m: Measurement, spec: RunSpec, options: FitOptions, ranges: Any) -> FitResult:
    from mtc_mujoco.studies.fit.fitting import fit

    result = fit(m, PLATE_OUTPUT, ranges, spec, options)
    blind = [p for p in result.parameters.values() if not p.identifiable]
    if blind:
        raise RunFailure(f"the toe-pivot fit of the toe force cannot identify {blind[0].name}: "
                         f"{blind[0].reason}; {_advice(spec, blind[0].name)}")
    return result


def estimate(data: Any, spec: RunSpec | str | None = None,
             options: EstimateOptions | None = None, ranges: Any = None,
             **fields: Any) -> Estimate:
    """The tendon force a measured toe force implies under the ankle pivot and the toe pivot.

    data: a `Measurement` of the vertical force under the toe, or a file read as `fit` reads
    it; spec: the run of the fit made on the way (the free scenario and MuJoCo unless given);
    options: an `EstimateOptions` (its `fit_dir`: a folder written by `fit` whose model gives
    the toe-pivot tendon force; without it the toe reaction is fitted here over `ranges`,
    default the data's); keyword fields as `fit` sorts them. (`mtc_mujoco.estimate` writes the
    estimate's folder with ``out``.) Returns an Estimate; RunFailure when the fit cannot
    identify one of its parameters."""
    from mtc_mujoco.studies.fit.fitting import fit_spec

    mine, rest = EstimateOptions.split(fields)
    options = EstimateOptions.make(options, **mine)
    fit_options = FitOptions(**{k: v for k, v in options.as_dict().items() if k != "fit_dir"})
    if options.fit_dir is not None and (ranges or rest or spec is not None):
        raise ArgumentError("<fit_dir> holds the fitted model; give the fit's options without it")
    raw = trials.read_data(data, fit_options)
    if raw.dimension != "force":
        raise ArgumentError(f"<data> {raw.name} is not a force; give the toe force")
    m = raw.shifted(options.time_zero_s) if options.time_zero_s is not None else raw
    if options.fit_dir is not None:
        from mtc_mujoco.studies.fit.files import load_fit

        record, plan = load_fit(options.fit_dir)
        if plan.pivot != "toe":
            raise ArgumentError(f"<fit_dir> {options.fit_dir} holds a fit of the {plan.pivot} "
                                "pivot; the toe-pivot reading needs a toe-pivot model")
        result, zero = None, float(record.get("time_zero_s", 0.0))
    else:
        result = _fitted(m, fit_spec(spec, PLATE_OUTPUT, dict(rest)), fit_options, ranges)
        plan, zero = result.plan, result.time_zero_s
        from mtc_mujoco.studies.fit.files import fit_dict

        record = fit_dict(result)
    return readings(m, plan, zero, record, result, options.fit_dir)


def readings(m: Measurement, plan: RunPlan, zero_s: float, record: dict[str, Any],
             result: FitResult | None, fit_dir: Any) -> Estimate:
    """The readings over the data's contact (module doc): the table, peaks and intervals."""
    events = plate_events(m.time_s, m.value)
    end = events.last_contact_s if events.last_contact_s is not None else float(m.time_s[-1])
    keep = (m.time_s >= zero_s) & (m.time_s <= end)
    times, toe = m.time_s[keep], m.value[keep]
    if times.size < 2:
        raise RunFailure(f"the data holds fewer than 2 samples in contact ({zero_s:g} to "
                         f"{end:g} s); give the recording of a push")
    model = model_readings(plan, times, zero_s, toe)
    balance, inverted = ankle_pivot_readings_N(model["run"].params, toe)
    table = dict(zip(COLUMNS, (times, toe, balance, inverted, model["tendon_force_N"],
                               model[PLATE_OUTPUT]), strict=True))
    peaks = _peaks(times, toe, model)
    intervals = _propagated(model["run"], record, times, zero_s, toe, peaks)
    fitted = {n: p["value"] for n, p in record["parameters"].items()}
    return Estimate(table=table, peaks=peaks, intervals=intervals, plan=model["run"],
                    measurement=m, time_zero_s=zero_s, contact_s=(float(times[0]), end),
                    fit=result, fit_dir=None if fit_dir is None else str(fit_dir),
                    fitted=fitted)


def estimate_dict(e: Estimate) -> dict[str, Any]:
    """estimate.json's content: the peaks and their intervals, the levers, the contact, the
    fitted values, the model and the measurement's provenance."""
    p = e.plan.params
    return {
        "peaks": e.peaks,
        "ci95": {k: (list(v) if v else None) for k, v in e.intervals.items()},
        "toe_to_ankle_m": p.toe_to_ankle_m,
        "toe_to_heel_m": p.toe_to_heel_m,
        "contact_s": list(e.contact_s),
        "time_zero_s": e.time_zero_s,
        "fit_dir": e.fit_dir,
        "fitted": e.fitted,
        "model": {"engine": e.plan.engine, "scenario": e.plan.scenario,
                  "timestep_s": e.plan.timestep_s, "parameters": p.as_dict()},
        "measurement": e.measurement.provenance(),
        "provenance": provenance(),
    }


def estimate_json_text(e: Estimate) -> str:
    """estimate.json as text."""
    return json_text(estimate_dict(e))


def table_text(e: Estimate) -> str:
    """estimate.csv (the model's cells empty after its take-off)."""
    rows = np.column_stack([e.table[c] for c in COLUMNS])
    cell = lambda v: "" if not math.isfinite(v) else repr(float(v))  # noqa: E731
    lines = [",".join(COLUMNS)] + [",".join(cell(v) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def format_estimate(e: Estimate) -> str:
    """The readings side by side, as printed."""
    k, ci = e.peaks, e.intervals
    l1, l2 = e.plan.params.toe_to_ankle_m, e.plan.params.toe_to_heel_m

    def shown(key: str) -> str:
        interval = ci.get(key)
        text = f"{k[key]:.1f}" if key in k else "-"
        return text + (f" [{interval[0]:.1f}, {interval[1]:.1f}]" if interval else "")

    head = (f"{'':34} {'ankle pivot':>14} {'lever inverted':>15} {'toe pivot (95 %)':>26}\n"
            f"{'':34} {'R l1/(l2-l1)':>14} {'R (l2-l1)/l1':>15} {'fitted model':>26}")
    return "\n".join([
        head,
        f"{'tendon force at the peak of R [N]':34} {k['tendon_force_from_toe_force_N']:14.1f} "
        f"{k['tendon_force_from_toe_force_inverted_lever_N']:15.1f} "
        f"{shown('tendon_force_at_toe_force_peak_N'):>26}",
        f"{'peak tendon force [N]':34} {'':>14} {'':>15} {shown('tendon_force_peak_N'):>26}",
        f"peak toe force R = {k['measured_toe_force_peak_N']:.1f} N at "
        f"{k['toe_force_peak_time_s']:.4f} s; contact {e.contact_s[0]:.4f} to "
        f"{e.contact_s[1]:.4f} s; l1 = {l1:g} m, l2 = {l2:g} m; toe-pivot peak / "
        f"lever-inverted reading = {k['toe_pivot_over_inverted_lever']:.2f}",
    ])
