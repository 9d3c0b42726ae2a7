"""The paper's two readings of a force-plate trace, side by side: the Achilles tendon force
implied by a measured toe force R(t) under the ankle pivot and under the toe-pivot model.

* Ankle pivot (the paper's section 2.4, Fig. 6-8; no fit): the plate balanced about the ankle,
  T = R l1 / (l2 - l1) (3 R with Table 1's levers), and the lever read the other way round,
  T = R (l2 - l1) / l1 (R / 3, the reading behind the paper's 350 N), as
  `core.results.ankle_pivot_estimates` reads them off the model's own toe force;
* toe pivot (Fig. 12 and 15): the tendon force of a model fitted to R(t): a fit folder's
  (`fit_dir`, written by `fit`), or one fitted on the way, of the toe reaction over Eq. 1's
  three constants (`default_ranges`) on the free scenario, whose plate turns: with the plate
  held (the paper scenario) the toe reaction is the body weight whatever the muscle does, and
  the toe force identifies nothing.

The files (written by `mtc_mujoco.studies.fit.outputs`): estimate.csv (`COLUMNS`),
estimate.json (`estimate_dict`), estimate.png. The table holds the data's times up to the
fitted model's last sample (its take-off): the toe-pivot model has no tendon force in flight.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.measurement import Measurement
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.core.results import ankle_pivot_readings_N

ESTIMATE_FILES = ["estimate.csv", "estimate.json", "estimate.png"]
COLUMNS = ("time_s", "measured_toe_force_N", "tendon_force_ankle_pivot_N",
           "tendon_force_ankle_pivot_inverted_lever_N", "tendon_force_toe_pivot_N",
           "model_toe_reaction_force_N")
EQ1 = ("force_amplitude_N", "force_offset_N", "force_frequency_rad_per_s")


@dataclass
class Estimate:
    """The readings at the data's times (`table`, columns `COLUMNS`), their peaks (`peaks`),
    the fit they used (`fit`: a FitResult fitted on the way, or None with `fit_dir`), the plan
    of the fitted model and the measurement."""

    table: dict[str, np.ndarray]
    peaks: dict[str, float]
    plan: RunPlan
    measurement: Measurement
    fit: object = None
    fit_dir: str | None = None
    fitted: dict[str, float] = field(default_factory=dict)


def default_ranges(base: Parameters) -> list[tuple[str, float, float]]:
    """Eq. 1's constants from half to twice their base values, A's range ending where C's
    begins, at their mean, so that A <= C holds over the box (the muscle never pushes)."""
    a, c, w = base.force_amplitude_N, base.force_offset_N, base.force_frequency_rad_per_s
    split = 0.5 * (a + c)
    return [("force_amplitude_N", 0.5 * a, split), ("force_offset_N", split, 2.0 * c),
            ("force_frequency_rad_per_s", 0.5 * w, 2.0 * w)]


def readings(measurement: Measurement, plan: RunPlan, ts: dict, summary: dict) -> Estimate:
    """The table and peaks of the two readings, from the trace and the fitted model's run."""
    from mtc_mujoco.studies.fit.model import sample_output

    last = float(ts["time_s"][-1])
    keep = measurement.time_s <= last * (1.0 + 1e-12)
    times, toe = measurement.time_s[keep], measurement.value[keep]
    if times.size < 2:
        raise RunFailure(f"the fitted model's run ends at {last:g} s, before the data's second "
                         "sample; fit a model that covers the recording")
    balance, inverted = ankle_pivot_readings_N(plan.params, toe)
    tendon, _ = sample_output(ts, summary, "tendon_force_N", times, plan.params)
    model_toe, _ = sample_output(ts, summary, "toe_reaction_force_N", times, plan.params)
    table = dict(zip(COLUMNS, (times, toe, balance, inverted, tendon, model_toe), strict=True))
    i, k = int(np.argmax(toe)), int(np.argmax(tendon))
    peaks = {
        "toe_force_peak_N": float(toe[i]),
        "toe_force_peak_time_s": float(times[i]),
        "tendon_force_ankle_pivot_N": float(balance[i]),
        "tendon_force_ankle_pivot_inverted_lever_N": float(inverted[i]),
        "tendon_force_toe_pivot_at_toe_force_peak_N": float(tendon[i]),
        "tendon_force_toe_pivot_peak_N": float(tendon[k]),
        "tendon_force_toe_pivot_peak_time_s": float(times[k]),
        "toe_pivot_over_inverted_lever": float(tendon[k] / inverted[i]),
        "rows": int(times.size),
        "rows_left_out_in_flight": int(np.count_nonzero(~keep)),
    }
    return Estimate(table, peaks, plan, measurement)


def _fitted_on_the_way(measurement, ranges, start, choices, window_s, starts, seed, overrides):
    from mtc_mujoco.engines.registry import run_parameters
    from mtc_mujoco.studies.fit.fitting import fit

    base = run_parameters(choices["scenario"], choices.get("params"), overrides,
                          choices.get("counter_movement", False))
    result = fit(measurement, "toe_reaction_force_N", ranges or default_ranges(base),
                 start=start, window_s=window_s, starts=starts, seed=seed, **choices,
                 **overrides)
    blind = [p for p in result.parameters.values() if not p.identifiable]
    if blind:
        raise RunFailure(
            f"the toe-pivot fit of the toe force cannot identify {blind[0].name}: "
            f"{blind[0].reason}; fit it on the free scenario, other ranges, or give <fit_dir>"
        )
    return result


def estimate(
    data,
    *,
    fit_dir: str | os.PathLike | None = None,
    ranges=None,
    start: dict | None = None,
    scenario: str = "free",
    engine: str = "mujoco",
    timestep_s: float | None = None,
    params: Parameters | None = None,
    counter_movement: bool = False,
    window_s: tuple[float, float] | None = None,
    starts: int = 16,
    seed: int = 0,
    max_evaluations: int = 100,
    column: str | None = None,
    platform: int = 1,
    lowpass_hz: float | None = None,
    flip_sign: bool = False,
    time_zero_s: float | None = None,
    **overrides,
) -> Estimate:
    """The tendon force a measured toe force implies under the ankle pivot and the toe pivot.

    data: a `Measurement` of the vertical force under the toe, or a file read as `fit` reads
    it (column, platform, lowpass_hz, flip_sign, time_zero_s); fit_dir: a folder written by
    `fit` whose model gives the toe-pivot tendon force; without it the toe reaction is fitted
    here over `ranges` (default `default_ranges`: Eq. 1's three constants) with `start`,
    `window_s`, `starts`, `seed`, `max_evaluations` and the run choices (scenario, engine,
    timestep_s, params, counter_movement, overrides) as `fit` takes them. (`mtc_mujoco.estimate`
    writes the estimate's folder with ``out``.) Returns an Estimate; RunFailure when the fit
    cannot identify one of its parameters."""
    from mtc_mujoco.studies.fit.fitting import check_time_origin, read_data

    if fit_dir is not None and (ranges or start or overrides or params is not None or window_s):
        raise ArgumentError("<fit_dir> holds the fitted model; give the fit's options without it")
    measurement = read_data(data, column=column, platform=platform, lowpass_hz=lowpass_hz,
                            flip_sign=flip_sign, time_zero_s=time_zero_s)
    if measurement.dimension != "force":
        raise ArgumentError(f"<data> {measurement.name} is not a force; give the toe force")
    check_time_origin(measurement)
    choices = {"scenario": scenario, "engine": engine, "timestep_s": timestep_s,
               "params": params, "counter_movement": counter_movement,
               "max_evaluations": max_evaluations}
    result, plan = _model(measurement, fit_dir, ranges, start, window_s, starts, seed, overrides,
                          choices)
    out_estimate = _run_readings(measurement, plan)
    out_estimate.fit = result
    out_estimate.fit_dir = None if fit_dir is None else str(fit_dir)
    out_estimate.fitted = result.values if result is not None else {}
    return out_estimate


def _model(measurement, fit_dir, ranges, start, window_s, starts, seed, overrides, choices):
    if fit_dir is not None:
        from mtc_mujoco.studies.fit.files import load_fit

        _, plan = load_fit(fit_dir)
        if plan.pivot != "toe":
            raise ArgumentError(
                f"<fit_dir> {fit_dir} holds a fit of the {plan.pivot} pivot; the toe-pivot "
                "reading needs a toe-pivot model"
            )
        return None, plan
    result = _fitted_on_the_way(measurement, ranges, start, choices, window_s, starts, seed,
                                overrides)
    return result, result.plan


def _run_readings(measurement: Measurement, plan: RunPlan) -> Estimate:
    """The fitted model over the recording (one run, its grid reaching the last sample) and
    the readings."""
    import dataclasses

    from mtc_mujoco.engines.registry import plan_variant
    from mtc_mujoco.engines.simulate import run_plan

    end = max(float(measurement.time_s[-1]), plan.timestep_s)
    base = dataclasses.replace(plan, duration_s=end, duration_given=True)
    run = plan_variant(base, plan.params)
    if run.times[-1] < end * (1.0 - 1e-9):
        run = plan_variant(dataclasses.replace(base, duration_s=end + run.timestep_s),
                           plan.params)
    result = run_plan(run)
    return readings(measurement, run, result.timeseries, result.summary)


def estimate_dict(e: Estimate) -> dict:
    """estimate.json's content: the peaks, the levers, the fitted values, the model and the
    measurement's provenance."""
    p = e.plan.params
    return {
        "peaks": e.peaks,
        "toe_to_ankle_m": p.toe_to_ankle_m,
        "toe_to_heel_m": p.toe_to_heel_m,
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
    """estimate.csv."""
    rows = np.column_stack([e.table[c] for c in COLUMNS])
    lines = [",".join(COLUMNS)] + [",".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def format_estimate(e: Estimate) -> str:
    """The readings side by side, as printed."""
    k = e.peaks
    l1, l2 = e.plan.params.toe_to_ankle_m, e.plan.params.toe_to_heel_m
    head = (f"{'':34} {'ankle pivot':>14} {'lever inverted':>15} {'toe pivot':>12}\n"
            f"{'':34} {'R l1/(l2-l1)':>14} {'R (l2-l1)/l1':>15} {'fitted model':>12}")
    rows = [
        head,
        f"{'tendon force at the peak of R [N]':34} {k['tendon_force_ankle_pivot_N']:14.1f} "
        f"{k['tendon_force_ankle_pivot_inverted_lever_N']:15.1f} "
        f"{k['tendon_force_toe_pivot_at_toe_force_peak_N']:12.1f}",
        f"{'peak tendon force [N]':34} {'':>14} {'':>15} "
        f"{k['tendon_force_toe_pivot_peak_N']:12.1f}",
        f"peak toe force R = {k['toe_force_peak_N']:.1f} N at {k['toe_force_peak_time_s']:.4f} s; "
        f"l1 = {l1:g} m, l2 = {l2:g} m; toe-pivot peak / lever-inverted reading = "
        f"{k['toe_pivot_over_inverted_lever']:.2f}",
    ]
    return "\n".join(rows)
