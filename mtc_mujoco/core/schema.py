"""The summary schema: every key a run's summary can hold, with its unit and meaning.

One list, `SUMMARY_SCHEMA`, read by everything that names summary keys: the sweep CSV's columns
(`summary_keys`), the command line's table (`label`, `fmt`), the report, `Result.summary_frame`
and the documentation's file-format page. Keys are SI-named (``_N``, ``_m``, ``_mm``, ``_s``,
``_J``, ``_W``); each belongs to a group (`GROUPS`: header, common, ankle, mujoco, opensim, free,
graph_free) that says which runs report it. `COLUMN_SCHEMA` is the same for the time-series
columns; `MUSCLE_ANALYSIS_READINGS` says how each output of OpenSim's MuscleAnalysis on the
exported Hill model reads against them.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SummaryKey:
    """One summary entry: its name, SI unit ("" for names and ratios), meaning, group, and how
    the command line prints it (label and format; label "" means not in the printed table)."""

    name: str
    unit: str
    meaning: str
    group: str
    label: str = ""
    fmt: str = "{:.6g}"


def _k(name: str, unit: str, meaning: str, group: str, label: str = "",
       fmt: str = "{:.6g}") -> SummaryKey:
    return SummaryKey(name, unit, meaning, group, label, fmt)


SUMMARY_SCHEMA: tuple[SummaryKey, ...] = (
    _k("scenario", "", "paper (plate held, the paper's reading) or free (plate turns)", "header"),
    _k("engine", "", "analytic, bondgraph, mujoco or opensim", "header"),
    _k("pivot", "", "toe (the paper's model) or ankle (its first reading)", "header"),
    _k("tendon_law", "", "quadratic, linear or thelen", "header"),
    _k("timestep_s", "s", "the output sampling (MuJoCo: its integration step)", "header"),
    _k("duration_s", "s", "time covered by the samples (a free run ends at take-off)", "common"),
    _k("tendon_force_peak_N", "N", "largest tendon force", "common",
       "peak tendon force [N]", "{:.1f}"),
    _k("tendon_force_peak_time_s", "s", "time of it (parabola through the samples)", "common",
       "at time [s]", "{:.4f}"),
    _k("tendon_elongation_peak_mm", "mm", "largest tendon stretch past slack", "common",
       "peak tendon elongation [mm]", "{:.2f}"),
    _k("tendon_velocity_max_m_per_s", "m/s", "fastest lengthening", "common",
       "max tendon speed [m/s]", "{:.4f}"),
    _k("tendon_velocity_min_m_per_s", "m/s", "fastest shortening (negative)", "common",
       "min tendon speed [m/s]", "{:.4f}"),
    _k("tendon_power_max_W", "W", "largest power into the tendon", "common",
       "max tendon power [W]", "{:.2f}"),
    _k("tendon_power_min_W", "W", "largest power out of the tendon (negative)", "common",
       "min tendon power [W]", "{:.2f}"),
    _k("tendon_energy_stored_J", "J", "integral of the positive tendon power", "common",
       "energy stored [J]", "{:.3f}"),
    _k("toe_reaction_force_peak_N", "N", "largest vertical force of the plate on the toe",
       "common", "peak toe reaction [N]", "{:.1f}"),
    _k("toe_moment_peak_Nm", "N m", "largest moment about the toe (plantar-flexing +)", "common",
       "peak toe moment [N m]", "{:.2f}"),
    _k("toe_force_peak_time_s", "s", "time of the toe force's peak", "ankle"),
    _k("tendon_force_at_toe_force_peak_N", "N", "the model's tendon force then", "ankle"),
    _k("tendon_force_from_toe_force_N", "N", "T = R l1 / (l2 - l1): a rigid balance", "ankle",
       "T from toe force, 3R [N]", "{:.1f}"),
    _k("tendon_force_from_toe_force_inverted_lever_N", "N",
       "T = R (l2 - l1) / l1: the lever read the other way round", "ankle",
       "T, lever inverted, R/3 [N]", "{:.1f}"),
    _k("inverted_lever_factor", "", "(l1 / (l2 - l1))^2: the ratio of the two readings", "ankle"),
    _k("integrator", "", "the engine's integrator", "mujoco"),
    _k("integrator_accuracy", "", "OpenSim's integrator accuracy", "opensim"),
    _k("opensim_version", "", "OpenSim's version", "opensim"),
    _k("constraint_violation_max_mm", "mm", "largest gap of the tibia-plate loop closure",
       "mujoco", "loop-closure violation [mm]", "{:.2g}"),
    _k("stability_limit_timestep_s", "s", "the largest step the run accepts (1.8 / omega_max)",
       "mujoco"),
    _k("takeoff_time_s", "s", "first sample at or past take-off", "free",
       "take-off time [s]", "{:.4f}"),
    _k("takeoff_reason", "", "toe_unloaded, plantarflexion_limit or none", "free",
       "take-off reason", "{}"),
    _k("takeoff_velocity_m_per_s", "m/s", "body speed at take-off", "free",
       "take-off speed [m/s]", "{:.3f}"),
    _k("jump_height_m", "m", "v^2 / 2g from the take-off speed", "free",
       "jump height [m]", "{:.4f}"),
    _k("takeoff_body_height_m", "m", "body height at take-off, from its start", "free"),
    _k("body_rise_peak_m", "m", "highest point of the body above its start: the rise in contact "
       "plus the flight v^2 / 2g after a take-off", "free", "highest point above start [m]",
       "{:.4f}"),
    _k("contact_time_s", "s", "time from the start to take-off", "free",
       "contact time [s]", "{:.4f}"),
    _k("tendon_energy_returned_J", "J", "integral of the tendon's negative power", "free",
       "tendon energy returned [J]", "{:.3f}"),
    _k("tendon_force_at_takeoff_N", "N", "tendon force at take-off", "free",
       "tendon force at take-off [N]", "{:.1f}"),
    _k("takeoff_event_time_s", "s", "the take-off event, interpolated between samples", "free"),
    _k("tendon_energy_at_takeoff_J", "J", "elastic energy left in the tendon", "free"),
    _k("muscle_work_J", "J", "the contractile element's work in contact", "free",
       "muscle work in contact [J]", "{:.2f}"),
    _k("energy_losses_J", "J", "muscle work less the mechanical energy gained", "free"),
    _k("energy_closure_relative", "", "|energy losses| / |muscle work|", "free"),
    _k("initial_foot_angle_rad", "rad", "plate angle at t = 0 (negative: dorsiflexed)", "free"),
    _k("initial_body_velocity_m_per_s", "m/s", "body speed at t = 0 (negative: down)", "free"),
    _k("initial_tendon_force_N", "N", "tendon force at t = 0", "free"),
    _k("initial_muscle_tension_N", "N", "muscle tension at t = 0", "free"),
    _k("initial_tendon_elongation_m", "m", "tendon stretch at t = 0", "free"),
    _k("initial_tendon_rate_m_per_s", "m/s", "tendon rate at t = 0", "free"),
    _k("loop_drift_max_m", "m", "integrated stretch against the geometry, largest", "graph_free"),
)
"""Every key a run's summary (`Result.summary`, `summary.json`) can hold, as `SummaryKey`s: name,
SI unit, meaning, group (which runs report it) and the command line's label and format."""
SCHEMA: dict[str, SummaryKey] = {key.name: key for key in SUMMARY_SCHEMA}


def group_keys(group: str) -> tuple[str, ...]:
    """The keys of one group, in schema order."""
    return tuple(key.name for key in SUMMARY_SCHEMA if key.group == group)


HEADER_KEYS = group_keys("header")
SUMMARY_KEYS = group_keys("common")
FREE_SUMMARY_KEYS = group_keys("free")
ANKLE_KEYS = group_keys("ankle")
MUJOCO_KEYS = ("integrator", "constraint_violation_max_mm", "stability_limit_timestep_s")
OPENSIM_KEYS = ("integrator", "integrator_accuracy", "opensim_version",
                "constraint_violation_max_mm")
STRING_KEYS = frozenset({"scenario", "engine", "pivot", "tendon_law", "integrator",
                         "takeoff_reason", "opensim_version"})


def summary_keys(engine: str, scenario: str, pivot: str = "toe") -> tuple[str, ...]:
    """Every key a summary of this engine, scenario and pivot can hold, in the order runs build
    them (the header, the common keys, then the engine's and the scenario's)."""
    keys = [*HEADER_KEYS, *SUMMARY_KEYS]
    if pivot == "ankle":
        keys += ANKLE_KEYS
    if engine == "mujoco":
        keys += MUJOCO_KEYS
    elif engine == "opensim":
        keys += OPENSIM_KEYS
    if scenario == "free":
        keys += FREE_SUMMARY_KEYS
        if engine == "bondgraph":
            keys.append("loop_drift_max_m")
    return tuple(keys)


# The command line's table: the keys with a label, in this order (the jump's outcome before
# its energy terms).
_TABLE_ORDER = (
    "tendon_force_peak_N", "tendon_force_peak_time_s", "tendon_elongation_peak_mm",
    "tendon_velocity_max_m_per_s", "tendon_velocity_min_m_per_s", "tendon_power_max_W",
    "tendon_power_min_W", "tendon_energy_stored_J", "toe_reaction_force_peak_N",
    "toe_moment_peak_Nm", "tendon_force_from_toe_force_N",
    "tendon_force_from_toe_force_inverted_lever_N", "constraint_violation_max_mm",
    "takeoff_time_s", "takeoff_reason", "takeoff_velocity_m_per_s", "jump_height_m",
    "body_rise_peak_m", "contact_time_s", "tendon_force_at_takeoff_N", "muscle_work_J",
    "tendon_energy_returned_J",
)


def table_keys() -> tuple[SummaryKey, ...]:
    """The keys the command line prints (each with its label and format), in table order."""
    return tuple(SCHEMA[name] for name in _TABLE_ORDER)


# Which runs report each group's keys, in words (the reference's file-format page).
GROUPS: dict[str, str] = {
    "header": "every run",
    "common": "every run",
    "ankle": "ankle-pivot runs",
    "mujoco": "MuJoCo runs",
    "opensim": "OpenSim runs",
    "free": "free-scenario runs (take-off keys only with a take-off)",
    "graph_free": "free runs of the bond graph",
}


@dataclass(frozen=True)
class Column:
    """One time-series column (`timeseries.csv`, `timeseries.sto`): its name, SI unit ("" for
    ratios), meaning and the runs that write it."""

    name: str
    unit: str
    meaning: str
    written_by: str


_EVERY = "every run"
_FREE = "free runs (MuJoCo, bond graph, OpenSim)"
_HILL = "Hill-muscle runs (`muscle_model = \"hill\"`)"
COLUMN_SCHEMA: tuple[Column, ...] = (
    Column("time_s", "s", "time from the start", _EVERY),
    Column("muscle_force_N", "N", "the muscle's force: Eq. 1's F(t); with the Hill muscle its "
           "force along the line, cos(alpha) (F_CE + F_PE)", _EVERY),
    Column("tendon_force_N", "N", "Achilles tendon tension", _EVERY),
    Column("tendon_elongation_m", "m", "tendon stretch past its slack length", _EVERY),
    Column("tendon_velocity_m_per_s", "m/s", "rate of the stretch (positive: lengthening)",
           _EVERY),
    Column("tendon_power_W", "W", "power into the tendon, force times rate", _EVERY),
    Column("toe_reaction_force_N", "N", "vertical force of the plate on the toe", _EVERY),
    Column("toe_moment_Nm", "N m", "moment about the toe (plantar-flexing positive; the held "
           "plate's in the paper scenario, 0 at a free hinge)", _EVERY),
    Column("body_height_m", "m", "body (tibia) height from its start (positive up)", _EVERY),
    Column("foot_angle_rad", "rad", "plate angle (positive: heel raised, plantar flexion)",
           _EVERY),
    Column("tendon_energy_J", "J", "elastic energy in the tendon",
           "closed form, bond graph; free runs"),
    Column("body_velocity_m_per_s", "m/s", "body speed (positive up)",
           "MuJoCo, OpenSim; free bond graph"),
    Column("constraint_violation_m", "m", "gap of the tibia-plate loop closure",
           "MuJoCo, OpenSim"),
    Column("ankle_slot_x_m", "m", "the ankle pin's travel in its horizontal slot", "OpenSim"),
    Column("junction_x_m", "m", "the muscle-tendon junction bead's x", "OpenSim"),
    Column("junction_z_m", "m", "the muscle-tendon junction bead's z", "OpenSim"),
    Column("tendon_velocity_sensor_m_per_s", "m/s", "MuJoCo's tendon velocity sensor (the "
           "column above is the rate of the measured length)", "MuJoCo, free runs"),
    Column("muscle_shortening_speed_m_per_s", "m/s", "the contractile element's shortening "
           "speed", _FREE),
    Column("muscle_tension_N", "N", "muscle tension: F(t) plus the parallel spring's share",
           _FREE),
    Column("kinetic_energy_J", "J", "kinetic energy of the bodies", _FREE),
    Column("gravity_energy_J", "J", "the body's potential energy from its start", _FREE),
    Column("muscle_spring_energy_J", "J", "energy in the muscle's parallel spring", _FREE),
    Column("muscle_work_J", "J", "the contractile element's work from the start", _FREE),
    Column("tendon_geometry_error_m", "m", "integrated stretch against the geometry's",
           "free bond graph"),
    Column("fibre_length_m", "m", "muscle fibre length, along the pennate fibre (OpenSim's "
           "MuscleAnalysis FiberLength times cos(alpha))", _HILL),
    Column("fibre_velocity_m_per_s", "m/s", "fibre velocity (positive: lengthening; OpenSim's "
           "FiberVelocity times cos(alpha))", _HILL),
    Column("contractile_force_N", "N", "contractile element's force along the fibres (OpenSim's "
           "ActiveFiberForce over cos(alpha))", _HILL),
    Column("activation", "", "muscle activation a(t), 0 to 1", _HILL),
    Column("muscle_tendon_length_m", "m", "slack + elongation + the belly's length along the "
           "line", _HILL),
    Column("contractile_power_W", "W", "power delivered by the contractile element (positive "
           "while it shortens)", _HILL),
)


@dataclass(frozen=True)
class MuscleAnalysisReading:
    """How one output of OpenSim's MuscleAnalysis reads against the package's time series, on
    the exported Hill model (`export-osim --muscle hill`, a DeGrooteFregly2016Muscle without
    pennation standing for the package's rigidly pennate muscle) and a run's coordinates.mot:
    ``column`` = OpenSim's value times ``factor``, a `core.muscle_law.HillMuscle` attribute
    (cos_alpha, l_opt_m, v_max_m_per_s; "1/" before it divides, "1" is none). ``column`` is ""
    where the package has no such column."""

    output: str
    column: str
    factor: str
    meaning: str


MUSCLE_ANALYSIS_READINGS: tuple[MuscleAnalysisReading, ...] = (
    MuscleAnalysisReading("TendonForce", "muscle_force_N", "1", "the force along the muscle's "
                          "line (its own tendon is rigid); the Achilles tension tendon_force_N "
                          "differs from it by the junction bead's inertia"),
    MuscleAnalysisReading("FiberForce", "muscle_force_N", "1", "active plus passive fibre force, "
                          "the same line force: the export's fibre lies along the line"),
    MuscleAnalysisReading("ActiveFiberForce", "contractile_force_N", "1/cos_alpha",
                          "cos(alpha) F_CE: the package's contractile force acts along the "
                          "pennate fibres, OpenSim's along the line"),
    MuscleAnalysisReading("ActiveFiberForceAlongTendon", "contractile_force_N", "1/cos_alpha",
                          "the same as ActiveFiberForce (no pennation)"),
    MuscleAnalysisReading("PassiveFiberForce", "", "", "cos(alpha) F_PE: muscle_force_N less "
                          "cos(alpha) contractile_force_N; PassiveFiberForceAlongTendon the same"),
    MuscleAnalysisReading("FiberLength", "fibre_length_m", "cos_alpha", "the export's "
                          "zero-pennation fibre, the package's fibre over cos(alpha): longer "
                          "by that factor"),
    MuscleAnalysisReading("NormalizedFiberLength", "fibre_length_m", "l_opt_m", "the package's "
                          "own normalised length l_f / l_opt (OpenSim's optimal fibre length is "
                          "l_opt / cos(alpha), its fibre as much longer)"),
    MuscleAnalysisReading("FiberVelocity", "fibre_velocity_m_per_s", "cos_alpha",
                          "the export's fibre's rate, the package's over cos(alpha)"),
    MuscleAnalysisReading("NormFiberVelocity", "fibre_velocity_m_per_s", "v_max_m_per_s",
                          "the package's own normalised velocity v_f / v_max"),
    MuscleAnalysisReading("FiberActivePower", "contractile_power_W", "1", "the contractile "
                          "element's power, positive while it shortens, the same in both"),
    MuscleAnalysisReading("FiberPassivePower", "", "", "the passive element's power"),
    MuscleAnalysisReading("PennationAngle", "", "", "0: the export has no pennation, the "
                          "package's hill_pennation_rad is folded into its properties; "
                          "PennationAngularVelocity 0 too"),
    MuscleAnalysisReading("TendonLength", "", "", "constant: the export's rigid "
                          "tendon_slack_length, the line beyond the fibre; the Achilles tendon is "
                          "the model's force `achilles`, and TendonPower is 0"),
    MuscleAnalysisReading("Length", "", "", "the junction-knee line, the export's muscle path; "
                          "MuscleActuatorPower its force times its shortening rate"),
)


def muscle_analysis_factor(factor: str, muscle: object) -> float:
    """The number a `MuscleAnalysisReading.factor` names, from a `muscle_law.HillMuscle`."""
    if factor == "1":
        return 1.0
    if factor.startswith("1/"):
        return 1.0 / float(getattr(muscle, factor[2:]))
    return float(getattr(muscle, factor))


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
