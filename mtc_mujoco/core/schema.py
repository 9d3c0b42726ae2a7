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


def _o(name: str, unit: str, meaning: str) -> SummaryKey:
    return SummaryKey(name, unit, meaning, "optimal")


# optimal.json (`studies.optimal`): the keys beyond the free runs' (jump_height_m,
# body_rise_peak_m, takeoff_time_s, ... mean what they mean there; "parameters" holds every
# Parameters field)
OPTIMAL_SCHEMA: tuple[SummaryKey, ...] = (
    _o("statement", "", "the problem stated: its name, rule, the rule every problem holds, "
       "the start and the contact bound"),
    _o("problem", "", "squat, counter-movement, any-path (or track: a recording)"),
    _o("rule", "", "the problem's rule on the path, in words"),
    _o("common_rule", "", "what every problem holds, in words"),
    _o("initial_state", "", "the start, in words: quiet standing"),
    _o("max_contact_s", "s", "the longest contact allowed, from the start to take-off"),
    _o("jump", "", "the optimum: its goal value, take-off, flight, rise, path and energies"),
    _o("goal", "", "rise, flight, takeoff_speed, effort or track"),
    _o("goal_value", "", "the goal's value: m (rise, flight), m/s (takeoff_speed), s "
       "(effort: the integral of u^2 dt) or the tracking goal (dimensionless)"),
    _o("takeoff_foot_angle_rad", "rad", "the plate's angle at take-off"),
    _o("lowest_body_height_m", "m", "the body's lowest point in contact, from its start"),
    _o("lowest_foot_angle_rad", "rad", "the plate's lowest angle in contact"),
    _o("least_toe_reaction_N", "N", "the toe's smallest reaction in contact"),
    _o("peak_tendon_force_N", "N", "the largest tendon force in contact"),
    _o("fibre_work_J", "J", "the contractile element's work, the integral of -F_CE v_f dt"),
    _o("effort_u2_s", "s", "the integral of u^2 dt over the contact"),
    _o("hill_curves", "", "the Hill muscle's curves (mujoco or degroote2016)"),
    _o("activation_switch_width", "", "the collocation's smoothed switch of the activation's "
       "time constants (MuJoCo's tausmooth)"),
    _o("solver_stats", "", "one NLP solve: its solver, transcription, mesh, start, take-off "
       "condition, status, iterations, wall time, infeasibility"),
    _o("nlp_solver", "", "the NLP solver (ipopt, MocoCasADiSolver/ipopt)"),
    _o("transcription", "", "trapezoidal (the package), hermite-simpson (Moco)"),
    _o("mesh_intervals", "", "the mesh's intervals"),
    _o("start", "", "a start guess of IPOPT: the forward run it came from"),
    _o("takeoff_condition", "", "what ends the contact in that solve: plantarflexion_limit, "
       "toe_reaction_zero, or fixed (a recording's window)"),
    _o("status", "", "the solver's return status, in its words"),
    _o("iterations", "", "the solver's iterations"),
    _o("wall_time_s", "s", "the wall time of a solve or a start"),
    _o("constraint_violation", "", "IPOPT's last primal infeasibility (normalised variables)"),
    _o("certificate", "", "what shows the optimum found: the search, the starts, the mesh "
       "check, the replays"),
    _o("search_engine", "", "the search's engine: model (the collocation's equations forward) "
       "or mujoco"),
    _o("search_runs", "", "the search's forward runs"),
    _o("search_feasible_runs", "", "of them, those that take off within the contact bound "
       "and keep the problem's rule"),
    _o("best_search_value", "", "the goal value of the search's best run (its unit is the "
       "goal's; for effort the negative effort)"),
    _o("best_search_start", "", "that run's schedule, in words"),
    _o("best_counter_movement_family_value", "", "the best run of u = a_min until an onset, "
       "then 1 (onsets on a 5 ms grid) that keeps the rule"),
    _o("best_constant_excitation_value", "", "the best constant excitation that keeps the rule"),
    _o("starts_tried", "", "IPOPT's starts"),
    _o("starts_converged", "", "of them, those IPOPT converged from"),
    _o("starts_at_best", "", "of them, those that reached the optimum within 0.1 %"),
    _o("start_outcomes", "", "each start: its label, its run's value, converged, goal, "
       "iterations, wall time"),
    _o("search_value", "", "a start's forward-run goal value"),
    _o("converged", "", "whether IPOPT converged from the start"),
    _o("mesh_check", "", "the goal on half the mesh from the optimum"),
    _o("coarse_mesh_intervals", "", "the mesh check's intervals"),
    _o("coarse_goal_value", "", "the goal on them"),
    _o("relative_change", "", "|coarse - fine| / |fine|"),
    _o("coarse_takeoff_time_s", "s", "the mesh check's take-off"),
    _o("replays", "", "the optimal activation run forward by the engines"),
    _o("replay_engine", "", "the engine of a replay: model, bondgraph or mujoco"),
    _o("takeoff_time_s_relative", "", "(replay - predicted) / predicted, the take-off time"),
    _o("jump_height_m_relative", "", "(replay - predicted) / predicted, the flight"),
    _o("body_rise_peak_m_relative", "", "(replay - predicted) / predicted, the rise"),
    _o("takeoff_velocity_m_per_s_relative", "", "(replay - predicted) / predicted, the "
       "take-off speed"),
    _o("path_rule_holds", "", "whether the replay's path keeps the problem's rule"),
    _o("failure", "", "why an engine refused the replay (null: it ran)"),
    _o("replay_against_search_relative", "", "the optimum's replay on the search's engine "
       "against the search's best run, relative"),
    _o("search_wall_time_s", "s", "the search's wall time"),
    _o("solve_wall_time_s", "s", "the IPOPT solves' wall time"),
    _o("options", "", "the optimal jump's options (`OptimalOptions`)"),
    _o("parameters", "", "every Parameters field the jump ran with"),
    _o("target_jump_height_m", "m", "goal effort: the flight to reach"),
    _o("max_iterations", "", "IPOPT's iteration limit per solve"),
    _o("starts", "", "how many of the search's best distinct runs start IPOPT"),
    _o("solver", "", "own (CasADi + IPOPT) or moco (OpenSim Moco)"),
    _o("replay", "", "whether the replays ran"),
    _o("clip", "", "whether optimal.mp4 is written (null: the default)"),
    _o("track", "", "the recording tracked (null: none)"),
    _o("moco", "", "OpenSim Moco's solution against the package's (null: not asked)"),
    _o("moco_transcription", "", "Moco's transcription"),
    _o("own_mesh_intervals", "", "the package's mesh in the comparison"),
    _o("moco_mesh_intervals", "", "solver moco: Moco's Hermite-Simpson intervals (an option)"),
    _o("moco_takeoff_velocity_m_per_s", "m/s", "Moco's take-off speed"),
    _o("own_takeoff_velocity_m_per_s", "m/s", "the package's take-off speed"),
    _o("moco_takeoff_time_s", "s", "Moco's take-off"),
    _o("own_takeoff_time_s", "s", "the package's take-off"),
    _o("moco_peak_tendon_force_N", "N", "Moco's peak tendon force"),
    _o("own_peak_tendon_force_N", "N", "the package's peak tendon force"),
    _o("moco_least_toe_reaction_N", "N", "Moco's least toe reaction"),
    _o("own_least_toe_reaction_N", "N", "the package's least toe reaction"),
    _o("peak_tendon_force_N_relative", "", "Moco's against the package's, relative"),
    _o("objective", "", "Moco's objective"),
    _o("kinematic_constraint_method", "", "Moco's loop-closure method"),
    _o("multibody_dynamics_mode", "", "Moco's multibody dynamics mode"),
    _o("files_left", "", "files Moco left in its working folder"),
    _o("recording", "", "the tracked recording's file"),
    _o("recorded_weight_N", "N", "the recording's quiet-stance mean force: the body's weight"),
    _o("onset_s", "s", "the recording's movement onset, in its own time"),
    _o("takeoff_s", "s", "the recording's take-off, in its own time"),
    _o("window_start_s", "s", "the recording's time the model's t = 0 is"),
    _o("force_residual_rms_N", "N", "the tracked toe reaction's RMS residual against the "
       "recording"),
    _o("stance_noise_sd_N", "N", "the recording's quiet-stance standard deviation"),
    _o("effort_weight", "", "the tracking goal's effort weight"),
)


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
    _k("jump_height_m", "m", "the flight v^2 / 2g from the take-off speed, what force-plate "
       "tools call jump height (the body's highest point is body_rise_peak_m)", "free",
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
    *OPTIMAL_SCHEMA,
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
    "optimal": "optimal.json (`mtc-mujoco optimize`)",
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
