"""The studies' files: every key a sweep, a sensitivity analysis, a fit and an estimate write
beside the run summary's keys (`schema.SUMMARY_SCHEMA`), with its unit and meaning; the tests
hold the files to them."""

from __future__ import annotations

from dataclasses import dataclass

from mtc_mujoco.core.schema import SummaryKey


@dataclass(frozen=True)
class StudyKey:
    """One key or column a study's file holds beside the run summary's keys (a sweep's CSV
    holds those too): its name, SI unit ("" for names and ratios), meaning and file."""

    name: str
    unit: str
    meaning: str
    file: str


_SWEEP_JSON = "sweep.json"
_SENSITIVITY = "sensitivity.csv"
STUDY_SCHEMA: tuple[StudyKey, ...] = (
    StudyKey("error", "", "empty, or the one line that refused or ended the variant's run",
             "sweep.csv"),
    StudyKey("engine", "", "the engine every variant runs on", _SWEEP_JSON),
    StudyKey("scenario", "", "paper or free", _SWEEP_JSON),
    StudyKey("timestep_s", "s", "the step given for every variant (null: each its own)",
             _SWEEP_JSON),
    StudyKey("duration_s", "s", "the window given for every variant (null: each its own)",
             _SWEEP_JSON),
    StudyKey("parameters", "", "the swept Parameters fields, in the CSV's order", _SWEEP_JSON),
    StudyKey("backend", "", "MuJoCo's backend, when not cpu", _SWEEP_JSON),
    StudyKey("base", "", "the base run's Parameters fields that differ from the defaults",
             _SWEEP_JSON),
    StudyKey("drive", "", "the drive table (kind, samples, span, sha256), when not Eq. 1",
             _SWEEP_JSON),
    StudyKey("provenance", "", "the versions that started the sweep", _SWEEP_JSON),
    StudyKey("store", "", "the database holding the rows (sweep.sqlite)", _SWEEP_JSON),
    StudyKey("method", "", "a sensitivity analysis's method: sobol or morris", _SWEEP_JSON),
    StudyKey("ranges", "", "a sensitivity analysis's [low, high] of each swept field",
             _SWEEP_JSON),
    StudyKey("samples", "", "a sensitivity analysis's N (Sobol' base samples, Morris "
             "trajectories)", _SWEEP_JSON),
    StudyKey("seed", "", "a sensitivity analysis's sampling and bootstrap seed", _SWEEP_JSON),
    StudyKey("output", "", "the summary key analysed", _SENSITIVITY),
    StudyKey("parameter", "", "the Parameters field its indices are of", _SENSITIVITY),
    StudyKey("S1", "", "Sobol' first-order index", _SENSITIVITY),
    StudyKey("S1_conf", "", "its 95 % bootstrap half-width", _SENSITIVITY),
    StudyKey("ST", "", "Sobol' total index", _SENSITIVITY),
    StudyKey("ST_conf", "", "its 95 % bootstrap half-width", _SENSITIVITY),
    StudyKey("mu_star", "output's", "Morris: mean absolute elementary effect", _SENSITIVITY),
    StudyKey("mu_star_conf", "output's", "its 95 % bootstrap half-width", _SENSITIVITY),
    StudyKey("sigma", "output's", "Morris: the elementary effects' spread", _SENSITIVITY),
)
"""Every key a sweep (sweep.csv's own column, sweep.json) or a sensitivity analysis
(sweep.json's design keys, sensitivity.csv) writes beside the run summary's keys."""


def study_keys(file: str) -> tuple[str, ...]:
    """The keys `STUDY_SCHEMA` lists for one file, in its order."""
    return tuple(key.name for key in STUDY_SCHEMA if key.file == file)
# ---------------------------------------------------------------------------------------------
# The fit's files: every key fit.json and estimate.json write, by where it sits (the group:
# "fit" the top level, "fit.<key>" inside that entry, "estimate", "estimate.<key>"). A key that
# is a run summary's quantity keeps the summary's name and meaning (`SHARED_FIT_KEYS`); the
# entries "measurement", "plan", "fitted_parameters", "model" and "provenance" are the
# Measurement's provenance, the RunPlan, the Parameters and the versions, documented there.
# ---------------------------------------------------------------------------------------------
def _f(name: str, unit: str, meaning: str, group: str = "fit") -> SummaryKey:
    return SummaryKey(name, unit, meaning, group)


FIT_SCHEMA: tuple[SummaryKey, ...] = (
    _f("output", "", "the model's time-series column fitted"),
    _f("unit", "", "its SI unit (the unit of the residual, sigma and the noise)"),
    _f("window_s", "s", "[start, end] of the data fitted, in the data's clock"),
    _f("time_zero_s", "s", "the data's time of the model's t = 0 (fitted, given, or 0)"),
    _f("samples", "", "samples in the window"),
    _f("degrees_of_freedom", "", "samples of non-zero weight less the identifiable parameters"),
    _f("parameters", "", "each fitted name's value and intervals (group fit.parameters)"),
    _f("correlation", "", "names: the identifiable parameters; matrix: their correlation"),
    _f("adequate", "", "whether the model reproduces the trace to its noise (fit.verdict)"),
    _f("verdict", "", "the noise, the residual against it, the serial-correlation tests"),
    _f("residual_rms", "", "RMS of data - model over the window, in the output's unit"),
    _f("sigma", "", "s = sqrt(weighted RSS / (n - p)), the noise the intervals assume"),
    _f("condition_number", "", "of the Jacobian with unit-norm columns (null: infinite)"),
    _f("jacobian", "", "how the Jacobian was taken (group fit.jacobian)"),
    _f("bootstrap", "", "the residual bootstrap (group fit.bootstrap; null without one)"),
    _f("engines", "", "the values under each engine and their spread (null for one engine)"),
    _f("model_runs", "", "every model run of the fit, the global pass, Jacobians, profiles "
       "and bootstrap included"),
    _f("failures", "", "trial points whose run failed (group fit.failures)"),
    _f("global_pass", "", "kind, points, seed, refined (how many went on), best_cost"),
    _f("optimizer", "", "least_squares' method, status, message, cost (1/2 sum r^2) and "
       "evaluations at the fit"),
    _f("events", "", "the trace's quiet stance, onset and take-off (group fit.events)"),
    _f("rest_start", "", "the fields the quiet stance set: body_mass_kg [kg], force_offset_N "
       "[N]"),
    _f("weights", "", "the weights column, \"array\", or null"),
    _f("fixed", "", "the Parameters fields set for the fit"),
    _f("flight_rule", "", "how the model's output is read before its start and after take-off"),
    _f("flight_samples", "", "data times of the fitted run after its take-off"),
    _f("measurement", "", "the trace's source, column, units, samples, span, rate, history"),
    _f("plan", "", "the fitted model's run plan (what estimate --fit reruns)"),
    _f("fitted_parameters", "", "every Parameters field at the fit"),
    _f("provenance", "", "the versions that made the file"),
    _f("value", "", "the fitted value, in the unit its name ends with", "fit.parameters"),
    _f("stderr", "", "the Wald standard error (null without a Wald interval)", "fit.parameters"),
    _f("ci95", "", "the Wald 95 % interval [low, high]", "fit.parameters"),
    _f("profile_ci95", "", "the profile-likelihood 95 % interval", "fit.parameters"),
    _f("profile_note", "", "what bounded the profile (a range's bound, a failed refit)",
       "fit.parameters"),
    _f("bootstrap_ci95", "", "the residual bootstrap's 2.5 and 97.5 percentiles",
       "fit.parameters"),
    _f("disagreement", "", "where an interval's end differs from the Wald's by more than a "
       "fifth of its half-width", "fit.parameters"),
    _f("start", "", "the local fits' start", "fit.parameters"),
    _f("bounds", "", "the range [low, high]", "fit.parameters"),
    _f("identifiable", "", "false where the data cannot identify it", "fit.parameters"),
    _f("reason", "", "why it has no Wald interval", "fit.parameters"),
    _f("at_bound", "", "lower or upper where it ended within 1e-6 of its range of a bound",
       "fit.parameters"),
    _f("noise", "", "the trace's noise SD, in the output's unit", "fit.verdict"),
    _f("noise_source", "", "the quiet stance's SD, or the residual's high-frequency part",
       "fit.verdict"),
    _f("noise_samples", "", "the samples the noise came from", "fit.verdict"),
    _f("residual_rms_over_noise", "", "residual RMS / noise (null for a noise of 0)",
       "fit.verdict"),
    _f("variance_test_p", "", "F test of (RSS / (n - p)) / noise^2", "fit.verdict"),
    _f("ljung_box_q", "", "the Ljung-Box statistic of the residual", "fit.verdict"),
    _f("ljung_box_lags", "", "its lags", "fit.verdict"),
    _f("ljung_box_p", "", "its p-value (chi^2 with that many degrees of freedom)",
       "fit.verdict"),
    _f("durbin_watson", "", "the Durbin-Watson statistic (about 2: independent)",
       "fit.verdict"),
    _f("level", "", "the tests' level: adequate where neither rejects at it", "fit.verdict"),
    _f("method", "", "the difference scheme", "fit.jacobian"),
    _f("output_relative_error", "", "the engine's relative error the steps follow",
       "fit.jacobian"),
    _f("error_source", "", "where that error comes from", "fit.jacobian"),
    _f("step_rule", "", "how the steps follow from it", "fit.jacobian"),
    _f("steps", "", "each name's central step, in its unit", "fit.jacobian"),
    _f("optimiser_steps", "", "each name's forward step during the search", "fit.jacobian"),
    _f("step_halving_change", "", "largest relative change of a column when the steps are "
       "halved", "fit.jacobian"),
    _f("condition_limit", "", "above it a parameter is set aside (1e4)", "fit.jacobian"),
    _f("held_weight_N", "N", "the quiet stance's weight held in the fit: its standard_error "
       "and the rule by which it enters the Wald covariance", "fit.jacobian"),
    _f("kind", "", "the bootstrap's kind", "fit.bootstrap"),
    _f("replicates", "", "refits asked for", "fit.bootstrap"),
    _f("converged", "", "refits that converged (the percentiles' samples)", "fit.bootstrap"),
    _f("seed", "", "the seed of the draws", "fit.bootstrap"),
    _f("percentiles", "", "the interval's percentiles", "fit.bootstrap"),
    _f("workers", "", "worker processes the refits ran on", "fit.bootstrap"),
    _f("retried_at_half_step", "", "trial points whose run failed and was run again at half "
       "the step", "fit.failures"),
    _f("failed_evaluations", "", "trial points that failed twice or were refused (failed "
       "steps of the optimiser)", "fit.failures"),
    _f("failed_points", "", "the first of them, name=value and why", "fit.failures"),
    _f("noise_N", "N", "the quiet stance's SD", "fit.events"),
    _f("quiet_span_s", "s", "the quiet stance [start, end] (null: none)", "fit.events"),
    _f("onset_s", "s", "the movement's onset", "fit.events"),
    _f("takeoff_s", "s", "the first sample of flight", "fit.events"),
    _f("last_contact_s", "s", "the last sample before it", "fit.events"),
    _f("rule", "", "how the events are found", "fit.events"),
    _f("values", "", "each engine's fitted values", "fit.engines"),
    _f("spread", "", "each name's least and largest value over the engines", "fit.engines"),
    _f("interval", "", "the union of the engines' Wald intervals and values", "fit.engines"),
    _f("engines", "", "the engines, the first the reported fit", "fit.engines"),
    _f("ci95", "", "each engine's Wald 95 % intervals", "fit.engines"),
    _f("model_runs", "", "the refits' model runs", "fit.bootstrap"),
    _f("adequate", "", "neither test rejects at the level", "fit.verdict"),
    _f("residual_rms", "", "RMS of data - model over the window", "fit.verdict"),
    _f("ci95", "", "the model peaks' 95 % intervals, propagated from the fit", "estimate"),
    _f("time_zero_s", "s", "the data's time of the model's t = 0", "estimate"),
    _f("measurement", "", "the trace's source, column, units, samples, span, history",
       "estimate"),
    _f("provenance", "", "the versions that made the file", "estimate"),
    _f("peaks", "", "the readings' peaks (group estimate.peaks)", "estimate"),
    _f("contact_s", "s", "the data's contact read: from the model's t = 0 to the last sample "
       "before take-off", "estimate"),
    _f("fit_dir", "", "the fit folder used (null: fitted on the way)", "estimate"),
    _f("fitted", "", "the fitted values", "estimate"),
    _f("model", "", "the fitted model's engine, scenario, step and parameters", "estimate"),
    _f("measured_toe_force_peak_N", "N", "the largest measured toe force R", "estimate.peaks"),
    _f("toe_pivot_over_inverted_lever", "", "the toe-pivot tendon peak over the lever-inverted "
       "reading at R's peak", "estimate.peaks"),
    _f("contact_samples", "", "samples of the data's contact", "estimate.peaks"),
    _f("model_contact_samples", "", "of those, before the model's take-off", "estimate.peaks"),
)
"""Every key of fit.json and estimate.json not in `SUMMARY_SCHEMA` (its meaning; the unit where
one is fixed, else the output's), by group; a name in several groups is one quantity."""
# The run summary's quantities and the Parameters fields the fit's files write, by group, under
# those names and meanings.
SHARED_FIT_KEYS: dict[str, tuple[str, ...]] = {
    "fit": ("engine", "scenario", "pivot", "timestep_s"),
    "fit.events": ("body_weight_N",),
    "estimate": ("toe_to_ankle_m", "toe_to_heel_m"),
    "estimate.peaks": ("toe_force_peak_time_s", "tendon_force_from_toe_force_N",
                       "tendon_force_from_toe_force_inverted_lever_N",
                       "tendon_force_at_toe_force_peak_N", "tendon_force_peak_N",
                       "tendon_force_peak_time_s"),
}


def fit_keys(group: str) -> tuple[str, ...]:
    """The keys a fit or estimate file may write in ``group`` ("fit", "fit.parameters", ...)."""
    return tuple(k.name for k in FIT_SCHEMA if k.group == group) + SHARED_FIT_KEYS.get(group, ())
