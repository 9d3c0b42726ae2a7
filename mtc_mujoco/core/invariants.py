"""The model's own invariants, checked on every result before it is handed out or written.

`check_result(summary, timeseries)` is the one check of a finished run (`simulate` calls it after
every engine's keys are merged, `Result.write` again on exactly what it writes; sweep rows of
the non-MuJoCo engines come from `simulate`, MuJoCo batch rows pass `check_plan` and the batch's
divergence and loop-closure checks). `check_plan(engine, scenario, params)` refuses, before any
run, the parameter sets whose result is known in advance to break an invariant. A failure names
what failed, by how much, the tolerance and why, and what to change.

The invariants: the held plate's toe reaction and moment (the closed form's, allowing MuJoCo's
foot-weight leak and a fraction of the load for its soft loop closure's sag), the ankle pivot's
lever balance, the free run's energy bookkeeping per engine, the loop closure, the foot angle's
range and a stance phase. Each tolerance is derived from a stated source, not fitted to pass;
the table of them, with what the engines give: the docs' agreement page.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Iterator

import numpy as np

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.drive import EQUATION_ONE, Drive
from mtc_mujoco.core.errors import ArgumentError, ResultRefused
from mtc_mujoco.core.parameters import MAX_INITIAL_DORSIFLEXION_RAD, Parameters

BALANCE_ALLOWANCE_FRACTION = 0.05
ENERGY_CLOSURE_TOLERANCE = {"bondgraph": 1e-3, "mujoco": 2e-2, "opensim": 1e-3}
# The tibia-plate loop closure's largest gap, by engine (defined here once): MuJoCo's closure is
# a soft equality constraint, so a gap of 0.1 mm means the "rigid" joint came apart; OpenSim's
# is projected by Simbody to 1e-10 m, so 1e-3 mm means the run broke down.
MAX_LOOP_GAP_M = {"mujoco": 1e-4, "opensim": 1e-6}
MAX_LOOP_GAP_MM = MAX_LOOP_GAP_M["mujoco"] * 1e3  # every engine's result is held to MuJoCo's


def loop_closure_text(engine: str, violation_mm: float, fix: str) -> str:
    """The one-line message of a run whose loop closure opened beyond its engine's limit."""
    limit_mm = MAX_LOOP_GAP_M[engine] * 1e3
    return (
        f"the tibia-plate loop closure opened by {violation_mm:.3f} mm (limit {limit_mm:g} mm); "
        f"{fix}"
    )
MAX_LOOP_DRIFT_OF_STRETCH = 1e-4


def foot_weight_leak_N(engine: str, params: Parameters) -> float:
    """What the force plate reads of the foot's own weight: m_f g on MuJoCo, none on a graph."""
    return params.foot_mass_kg * params.gravity_m_per_s2 if engine == "mujoco" else 0.0


def muscle_work_bound_J(params: Parameters, drive: Drive = EQUATION_ONE) -> float:
    """An upper bound [J] on the work the muscle can do on the lever in a free stance.

    The muscle-tendon unit pulls the heel, l2 from the toe; as the plate turns from its start
    angle theta_0 to the plantar-flexion limit theta_lim the heel rises by
    l2 (sin theta_lim - sin theta_0) above the toe, and the unit shortens by at most that. Its
    tension never exceeds F_max (Eq. 1's peak C + A, or the Hill muscle's maximal isometric force
    times its eccentric multiplier; a force table's largest value), so the work is at most
    F_max l2 (sin theta_lim - sin theta_0).
    """
    if params.muscle_model == "hill":
        force = params.hill_max_isometric_force_N * muscle_law.HillMuscle(
            params
        ).eccentric_multiplier
    else:
        force = drive.peak_force_N(params)
    travel = params.toe_to_heel_m * (
        math.sin(params.plantarflexion_limit_rad) - math.sin(params.initial_foot_angle_rad)
    )
    return force * travel


def check_start(params: Parameters, drive: Drive = EQUATION_ONE) -> None:
    """Refuse a free start whose kinetic energy 1/2 m v0^2 exceeds the muscle's work bound
    (`muscle_work_bound_J`): such a body is not moved by the muscle but by its start (a 100 m/s
    start would report a 500 m jump), so no result of the model describes it."""
    speed = params.initial_body_velocity_m_per_s
    # v * v, not v**2: a float product overflows to inf, a float power raises OverflowError
    energy = 0.5 * params.body_mass_kg * (speed * speed)
    bound = muscle_work_bound_J(params, drive)
    if energy > bound:
        energy_text = f"{energy:.4g} J" if math.isfinite(energy) else "beyond 1e308 J"
        raise ArgumentError(
            f"the start's kinetic energy 1/2 m v0^2 = {energy_text} "
            f"(initial_body_velocity_m_per_s = {speed:g}) exceeds all the work the muscle can "
            f"do in the stance, at most F_max l2 (sin theta_lim - sin theta_0) = {bound:.4g} J; "
            f"start slower (|v0| at most {math.sqrt(2.0 * bound / params.body_mass_kg):.3g} m/s)"
        )


def check_activation_window(params: Parameters, duration_s: float) -> None:
    """Refuse a Hill run whose Eq. 1 falls below the passive force at the start fibre length
    within its window [s] (the derived activation would be negative there). De Groote's passive
    curve already pulls at l_opt (1.8 % of F_max at the default strain), so a window reaching
    Eq. 1's trough at 3 pi / (2 omega) has no activation to give."""
    if params.muscle_model != "hill" or params.hill_activation in ("excitation", "maximal"):
        return  # (the excitation modes take only Eq. 1's start force)
    lowest = muscle_law.HillMuscle(params).lowest_derived_activation(duration_s)
    if lowest < 0.0:
        raise ArgumentError(
            f"Eq. 1 falls below the Hill muscle's passive force at its start fibre length within "
            f"the {duration_s:g} s window (activation {lowest:.3g} < 0); use a shorter "
            "<duration_s>, or lower hill_start_fibre_length_per_optimal"
        )


def check_muscle_force_window(params: Parameters, duration_s: float) -> None:
    """Refuse an Eq. 1 run whose muscle force F = C + A sin(omega t) turns compressive within
    its window [0, duration_s] (a muscle cannot push). Within [0, pi/omega] F >= C whatever
    A; past it F falls to C - A at 3 pi / (2 omega)."""
    if params.muscle_model == "hill":
        return  # the Hill muscle's own window check (`check_activation_window`)
    c, a = params.force_offset_N, params.force_amplitude_N
    phase = params.force_frequency_rad_per_s * duration_s
    lowest = c - a if phase >= 1.5 * math.pi else c + a * min(0.0, math.sin(phase))
    if lowest < 0.0:
        raise ArgumentError(
            f"Eq. 1's muscle force falls to {lowest:.4g} N within the {duration_s:g} s window "
            f"(force_amplitude_N {a:g} above force_offset_N {c:g}, the window past pi/omega = "
            f"{math.pi / params.force_frequency_rad_per_s:.4g} s): a muscle cannot push; use a "
            "shorter <duration_s> or an amplitude of at most the offset"
        )


def check_plan(engine: str, scenario: str, params: Parameters,
               drive: Drive = EQUATION_ONE) -> None:
    """Refuse, before the run, parameter sets whose result would break an invariant for sure,
    and a free start the muscle (under its ``drive``) could not have given the body
    (`check_start`)."""
    if scenario == "free":
        check_start(params, drive)
    # On MuJoCo the leak shifts the toe reaction of both scenarios (the free one's take-off is
    # R reaching 0), so it is held to the same bound in both.
    if engine == "mujoco":
        leak = foot_weight_leak_N(engine, params)
        allowance = BALANCE_ALLOWANCE_FRACTION * params.body_weight_N
        if leak > allowance:
            raise ArgumentError(
                f"the foot's own weight m_f g = {leak:.4g} N (g = "
                f"{params.gravity_m_per_s2:.4g} m/s^2) would register on the force plate, more "
                f"than {BALANCE_ALLOWANCE_FRACTION:.0%} of the body weight "
                f"{params.body_weight_N:g} N; raise body_mass_kg or lower foot_mass_kg (the "
                "ratio is m_f / m whatever the gravity)"
            )


def check_result(summary: dict, timeseries: dict, params: Parameters | None = None,
                 drive: Drive = EQUATION_ONE) -> None:
    """Every number finite, no key filled with None, and the invariants of the run's scenario.

    `params` defaults to the summary's own "parameters"; `drive` is the run's (its start
    stretch scales the free graph's drift limit). Raises ResultRefused naming the key or the
    invariant, the value, the tolerance and the fix.
    """
    _check_finite(summary, timeseries)
    if params is None:
        params = Parameters(**summary["parameters"])
    engine, scenario = summary["engine"], summary["scenario"]
    # The foot's range first: a plate driven past it meets MuJoCo's hinge limit, whose work
    # then also shows as an energy loss; the range is the cause to name.
    _check_foot_angle(params, timeseries["foot_angle_rad"])
    if scenario == "paper":
        _check_held_plate(engine, summary.get("pivot", "toe"), params, timeseries)
    else:
        _check_free(engine, params, summary, timeseries, drive)


def _walk(value: object, path: str) -> Iterator[tuple[str, object]]:
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _walk(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            yield from _walk(item, f"{path}[{i}]")
    else:
        yield path, value


def _all_finite_floats(mapping: dict) -> bool:
    """True if every value of ``mapping`` (nested dicts included) is a finite float or a
    string: the common summary, checked without building a path per entry (the floats summed
    at once: a sum is finite only if every term is, barring an overflow, which goes on to the
    walk)."""
    floats = []
    for value in mapping.values():
        kind = type(value)
        if kind is float:
            floats.append(value)
        elif kind is dict:
            if not _all_finite_floats(value):
                return False
        elif kind is not str:
            return False
    return math.isfinite(sum(floats))


def _check_finite(summary: dict, timeseries: dict) -> None:
    # The walk below names the first offending entry; it runs only when the quick pass fails.
    for path, value in () if _all_finite_floats(summary) else _walk(summary, ""):
        if value is None:
            raise ResultRefused(
                f"summary key {path} has no value; a key that does not apply must be absent"
            )
        if isinstance(value, bool | str):
            continue
        if not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ResultRefused(
                f"summary key {path} is {value!r}, not a finite number; the run diverged or the "
                "parameters are degenerate: use a smaller <timestep_s> or other parameters"
            )
    # A sum is finite only if every term is (or it overflowed: the exact test follows): all the
    # columns' values at once, then column by column to name the first bad one.
    if _sum_is_finite(timeseries.values()):
        return
    for name, column in timeseries.items():
        column = np.asarray(column, dtype=float)
        if math.isfinite(np.add.reduce(column, axis=None)):
            continue
        bad = ~np.isfinite(column)
        if np.any(bad):
            raise ResultRefused(
                f"non-finite values in {name} (first at sample {int(np.argmax(bad))}); the run "
                "diverged: use a smaller <timestep_s>"
            )


def _sum_is_finite(columns: Iterable[object]) -> bool:
    """Whether the sum of every value of the 1-D ``columns`` is a finite real number (False
    where they do not join into one array of real numbers: the caller checks them one by
    one)."""
    try:
        total = np.add.reduce(np.concatenate(list(columns)))
        return isinstance(total, float | np.floating | int | np.integer) and math.isfinite(total)
    except (TypeError, ValueError, OverflowError):
        return False


def _check_held_plate(engine: str, pivot: str, params: Parameters, ts: dict) -> None:
    weight, l1, l2 = params.body_weight_N, params.toe_to_ankle_m, params.toe_to_heel_m
    reaction, moment, tension = (
        ts["toe_reaction_force_N"],
        ts["toe_moment_Nm"],
        ts["tendon_force_N"],
    )
    allowance = BALANCE_ALLOWANCE_FRACTION * (weight + float(np.maximum.reduce(tension)))
    leak = foot_weight_leak_N(engine, params)
    if pivot == "toe":
        expected_r = weight
        expected_m = tension * (l2 - l1) - weight * l1
        tol_r, tol_m = leak + allowance, leak * l2 / 2.0 + allowance * l1
        what = "R = W", "M = T (l2 - l1) - W l1"
    else:
        expected_r = tension * (l2 - l1) / l1
        expected_m = reaction * l1
        tol_r, tol_m = allowance, allowance * l1
        what = "R = T (l2 - l1) / l1", "M = R l1"
    for name, got, expected, tol, rule, unit in (
        ("toe reaction", reaction, expected_r, tol_r, what[0], "N"),
        ("toe moment", moment, expected_m, tol_m, what[1], "N m"),
    ):
        # A constant is held at the series' extremes (the rounded difference from it is
        # monotone in the value, so this is the same test); np.max / np.min without their
        # wrappers; NaN compares false and falls through to the test sample by sample.
        if isinstance(expected, float) and (np.maximum.reduce(got) - expected <= tol
                                            and expected - np.minimum.reduce(got) <= tol):
            continue
        off = np.abs(got - expected)
        if np.maximum.reduce(off) <= tol:
            continue
        i = int(np.argmax(off))
        if not off[i] <= tol:
            raise ResultRefused(
                f"the held plate is out of balance: {name} off {rule} by {off[i]:.4g} {unit} at "
                f"t = {ts['time_s'][i]:.4f} s (tolerance {tol:.4g} {unit}: the foot's weight leak "
                f"{leak:.3g} N plus {BALANCE_ALLOWANCE_FRACTION:.0%} of W + T_max for the loop "
                "closure's ringing); use a smaller <timestep_s> or a heavier body_mass_kg"
            )


def _check_free(engine: str, params: Parameters, summary: dict, ts: dict,
                drive: Drive = EQUATION_ONE) -> None:
    if len(ts["time_s"]) < 2 or summary.get("contact_time_s", 1.0) <= 0.0:
        raise ResultRefused(
            "the foot leaves the ground at t = 0 (toe reaction <= 0 from the start): no stance "
            "phase; the lever is near-degenerate, so make toe_to_heel_m clearly longer than "
            "toe_to_ankle_m or lower force_offset_N"
        )
    closure = summary.get("energy_closure_relative")
    tolerance = ENERGY_CLOSURE_TOLERANCE.get(engine)
    if closure is not None and tolerance is not None and closure > tolerance:
        raise ResultRefused(
            f"the energy bookkeeping does not close: losses are {closure:.3g} of the muscle work "
            f"(tolerance {tolerance:g} for {engine}); use a smaller <timestep_s>"
        )
    gap = summary.get("constraint_violation_max_mm")
    if gap is not None and gap > MAX_LOOP_GAP_MM:
        raise ResultRefused(
            f"the tibia-plate loop closure opened by {gap:.3g} mm (limit {MAX_LOOP_GAP_MM:g} mm); "
            "use a smaller <timestep_s>"
        )
    drift = summary.get("loop_drift_max_m")
    limit = MAX_LOOP_DRIFT_OF_STRETCH * drive.start_elongation_m(params)
    if drift is not None and drift > limit:
        raise ResultRefused(
            f"the free graph's tendon drifted {drift:.3g} m from its geometry (limit {limit:.3g} "
            f"m, {MAX_LOOP_DRIFT_OF_STRETCH:g} of the initial stretch); use a smaller <timestep_s>"
        )


def _check_foot_angle(params: Parameters, angle: np.ndarray) -> None:
    angle = np.asarray(angle, dtype=float)
    low, limit = -MAX_INITIAL_DORSIFLEXION_RAD, params.plantarflexion_limit_rad
    lowest, highest = np.minimum.reduce(angle), np.maximum.reduce(angle)
    if low <= lowest and highest <= limit:
        return  # within the limit itself, whatever the step's travel (NaN compares false)
    steps = np.abs(angle[1:] - angle[:-1])  # np.diff's own operation
    travel = float(np.maximum.reduce(steps)) if len(angle) > 1 else 0.0
    high = limit + travel
    if low <= lowest and highest <= high:
        return  # (NaN compares false, so it goes on to the message below)
    i = int(np.argmax((angle < low) | (angle > high)))
    if not low <= angle[i] <= high:
        raise ResultRefused(
            f"the foot angle reached {math.degrees(angle[i]):.1f} deg at sample {i}, outside its "
            f"range [{math.degrees(low):.0f}, {math.degrees(params.plantarflexion_limit_rad):.0f}]"
            " deg (past it the levers l1 cos theta and l2 cos theta degenerate); choose a start "
            "less dorsiflexed or slower, or levers further from degenerate"
        )
