"""The Hill muscle in MuJoCo: a `<general>` actuator with MuJoCo's muscle gain and bias.

`apply_hill` edits the compiled spec from `Parameters`: the contractile_element actuator gets
gaintype and biastype "muscle" with gainprm = biasprm from `muscle_law.mujoco_muscle_prm`, gear
cos(alpha) (rigid pennation) and an explicit lengthrange that makes MuJoCo's normalised length
the fibre length over l_opt (MuJoCo's automatic length range does not converge on this model),
so MuJoCo evaluates exactly the curves of `muscle_law`. ctrl is the activation a(t), or the
excitation u(t) through MuJoCo's own activation dynamics (dyntype muscle) from the holding
activation a0. The tendon's own spring k_m is removed (the passive element is FP).
`write_hill_fields` writes the same numbers into a compiled Hill template's copies.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.activation import EXCITATION_MODES
from mtc_mujoco.core.arrays import Real
from mtc_mujoco.core.drive import EQUATION_ONE, Drive, TableDrive
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.mujoco.quiet import mujoco

if TYPE_CHECKING:
    from mtc_mujoco.engines.mujoco.variant_fields import ModelIndex

# The model arrays `write_hill_fields` writes, beyond the Eq. 1 model's (`model.WRITTEN_FIELDS`).
HILL_FIELDS = ("actuator_gainprm", "actuator_biasprm", "actuator_gear", "actuator_lengthrange")
HILL_DYNAMICS_FIELDS = ("actuator_dynprm", "key_act")  # (actearly: structure, always on)
HILL_CTRLRANGE = (0.0, 1.0)  # ctrl is an activation (or excitation), not newtons


def muscle_line_at_start_m(params: Parameters, scenario: str,
                           drive: Drive = EQUATION_ONE) -> float:
    """The muscle tendon's length at t = 0, where the fibre length is l_start: the MJCF's
    (shank - slack - x0) in the paper scenario, the free start's (a counter-movement start
    moves the knee and the heel); x0 carries the drive's start force."""
    if scenario == "free":
        from mtc_mujoco.core.geometry import free_start

        return free_start(params, drive).muscle_length_m
    return float(drive.muscle_rest_length_m(params))  # a float, typed as the laws' Real


class HillActuator(NamedTuple):
    """The numbers `apply_hill` writes (and `write_hill_fields`, the same arithmetic)."""

    prm: np.ndarray  # (10,) gainprm = biasprm
    gear: list[float]  # (6,)
    lengthrange: tuple[float, float]  # [m]
    dynprm: np.ndarray | None  # (10,) the two time constants [s]; None without dynamics
    activation: float  # a(0), the keyframe's act with dynamics (and its ctrl without)
    control: float  # the keyframe's ctrl: a(0), or the excitation u(0) with dynamics
    ctrlrange: tuple[float, float]  # HILL_CTRLRANGE, widened to an activation table's spline


def hill_actuator(params: Parameters, scenario: str,
                  drive: Drive = EQUATION_ONE) -> HillActuator:
    """The Hill actuator of `params` in this scenario under ``drive`` (see the module's
    docstring)."""
    muscle = muscle_law.HillMuscle(params)
    prm = np.zeros(10)
    prm[:9] = muscle_law.mujoco_muscle_prm(params)
    line_at_start = muscle_line_at_start_m(params, scenario, drive)
    ctrlrange = HILL_CTRLRANGE
    if isinstance(drive, TableDrive):  # a spline within its slack of [0, 1] is never clamped
        low, high = drive.value_range()
        ctrlrange = (min(HILL_CTRLRANGE[0], low), max(HILL_CTRLRANGE[1], high))
    dynprm = None
    control = float(drive.hill_control(params, 0.0))  # a(0), or the excitation u(0)
    activation = control
    if params.hill_activation in EXCITATION_MODES:
        dynprm = np.zeros(10)
        dynprm[:2] = [
            params.hill_activation_time_constant_s,
            params.hill_deactivation_time_constant_s,
        ]
        activation = muscle.holding_activation()
    return HillActuator(
        prm,
        [muscle.cos_alpha, 0, 0, 0, 0, 0],
        muscle_law.lengthrange(params, muscle.cos_alpha * line_at_start),
        dynprm,
        activation,
        control,
        ctrlrange,
    )


def apply_hill(spec: mujoco.MjSpec, params: Parameters, scenario: str,
               drive: Drive = EQUATION_ONE) -> None:
    """Turn the force actuator of the MJCF into the Hill muscle of `params` (its start under
    ``drive``)."""
    hill = hill_actuator(params, scenario, drive)
    act = spec.actuator("contractile_element")
    act.gaintype = mujoco.mjtGain.mjGAIN_MUSCLE
    act.biastype = mujoco.mjtBias.mjBIAS_MUSCLE
    act.gainprm = hill.prm
    act.biasprm = hill.prm
    act.gear = hill.gear
    act.ctrlrange = hill.ctrlrange
    act.lengthrange = hill.lengthrange
    spec.tendon("muscle").stiffness = [0.0, 0.0, 0.0]
    if hill.dynprm is not None:
        act.dyntype = mujoco.mjtDyn.mjDYN_MUSCLE
        act.dynprm = hill.dynprm
        # The force of step k made with the activation that step ends with, act_(k+1): without
        # it an excitation acts one step late (a step onset's fibre velocity then lags by a
        # whole step at the first sample, 9 % of its peak at 0.1 ms).
        act.actearly = True
        spec.key("start").act = [hill.activation]
    spec.key("start").ctrl = [hill.control]


def write_hill_fields(fields: dict[str, np.ndarray], index: ModelIndex,
                      params_list: Sequence[Parameters], scenario: str,
                      drives: Sequence[Drive] | None = None) -> None:
    """`apply_hill`'s numbers into (B, ...) arrays of the model fields (`apply_batch`), over the
    Eq. 1 values written before: the actuator's parameters, its control range and the
    keyframe's control (and activation), the muscle tendon's spring removed. ``drives``: each
    variant's drive (default Eq. 1)."""
    u, k, t = index.actuator, index.key, index.t_muscle
    drives = drives or [EQUATION_ONE] * len(params_list)
    for i, (params, drive) in enumerate(zip(params_list, drives, strict=True)):
        hill = hill_actuator(params, scenario, drive)
        fields["actuator_gainprm"][i, u] = hill.prm
        fields["actuator_biasprm"][i, u] = hill.prm
        fields["actuator_gear"][i, u] = hill.gear
        fields["actuator_lengthrange"][i, u] = hill.lengthrange
        if hill.dynprm is not None:
            fields["actuator_dynprm"][i, u] = hill.dynprm
            fields["key_act"][i, k, 0] = hill.activation
        fields["key_ctrl"][i, k, 0] = hill.control
        fields["actuator_ctrlrange"][i, u] = hill.ctrlrange
    fields["tendon_stiffness"][:, t] = 0.0
    fields["tendon_stiffnesspoly"][:, t] = 0.0


def hill_control_sequence(params: Parameters, times_s: np.ndarray,
                          drive: Drive = EQUATION_ONE) -> np.ndarray:
    """Controls (n, 1), held over each step: the drive's activation a(t_k) (derived from Eq. 1,
    or an activation table's), or, with activation dynamics, the mode's excitation u(t_k)
    (`core.activation`; an excitation table's spline, floored at the minimum activation)."""
    values = np.asarray(drive.hill_control(params, times_s), dtype=float)
    return np.broadcast_to(values, np.shape(times_s))[:, None].copy()


def mujoco_activation(params: Parameters, times_s: np.ndarray,
                      drive: Drive = EQUATION_ONE) -> np.ndarray:
    """MuJoCo's activation state act at each sample (no sensor reads it): its explicit step
    act_(k+1) = act_k + h (u_k - act_k) / tau (`activation_rate`, mju_muscleDynamics) from the
    keyframe's a0 under the controls u_k. Where FL FV > 0 the force reads it back (with
    actearly sample k's force is made with act_(k+1)); where FV is flat the force holds no
    trace of it, so it is stepped here as MuJoCo steps it."""
    muscle = muscle_law.HillMuscle(params)
    u = np.asarray(hill_control_sequence(params, times_s, drive)[:, 0], dtype=float).tolist()
    tau_a, tau_d = params.hill_activation_time_constant_s, params.hill_deactivation_time_constant_s
    steps = np.diff(times_s).tolist()
    act = [muscle.holding_activation()]
    for k, h in enumerate(steps):
        act.append(act[k] + h * muscle_law.activation_rate(u[k], act[k], tau_a, tau_d))
    return np.asarray(act)


def hill_measurements(params: Parameters, ts: dict[str, np.ndarray], length: np.ndarray,
                      velocity: np.ndarray, actuator_force: np.ndarray, free: bool,
                      drive: Drive = EQUATION_ONE,
                      grid_s: np.ndarray | None = None) -> dict[str, np.ndarray]:
    # (the free flag also picks the start's muscle length, see muscle_line_at_start_m)
    """The Hill columns from MuJoCo's sensors, and the muscle's entries of the free scenario's
    energy bookkeeping, replacing Eq. 1's.

    Fibre length and velocity from the muscle tendon's length L and rate (l_f = l_start +
    cos(alpha) (L - L(0)), v_f = cos(alpha) dL/dt); contractile force from the actuator force
    less the passive curve (actuator force = -(a F_max FL FV + F_max FP), along the fibres);
    activation the ctrl a(t_k), or, with MuJoCo's activation dynamics, that same force over
    F_max FL FV (the state act, read back through the curves).
    """
    from mtc_mujoco.engines.graphs.hill_graphs import hill_columns

    muscle = muscle_law.HillMuscle(params)
    c = muscle.cos_alpha
    line0 = muscle_line_at_start_m(params, "free" if free else "paper", drive)
    fibre = muscle.start_fibre_length_m + c * (length - line0)
    fibre_velocity = c * velocity
    ce = -actuator_force - muscle.passive_force_N(fibre)
    # A table is read where its controls were, on the plan's grid k dt: MuJoCo's clock gathers
    # rounding over the steps (9e-15 s after 750), past the table's end at its last sample.
    times = ts["time_s"] if grid_s is None else grid_s[: len(ts["time_s"])]
    if params.hill_activation in EXCITATION_MODES:
        activation: Real = mujoco_activation(params, times, drive)
    else:
        activation = drive.hill_control(params, times)
    out = hill_columns(
        params,
        muscle,
        lambda t: activation,
        ts["time_s"],
        fibre,
        fibre_velocity,
        ce,
        ts["tendon_elongation_m"],
    )
    out["muscle_force_N"] = -c * actuator_force  # the muscle's force along the line
    if free:
        energy = np.asarray(  # an array over the samples (asarray only says so: no copy)
            muscle.F_max_N
            * muscle.l_opt_m
            * muscle_law.passive_energy(fibre / muscle.l_opt_m, muscle.lmax, muscle.fpmax)
        )
        out["muscle_tension_N"] = out["muscle_force_N"]
        out["muscle_spring_energy_J"] = energy
        # the contractile element's work, force held over each step (zero-order hold)
        out["muscle_work_J"] = np.concatenate([[0.0], np.cumsum(-ce[:-1] * np.diff(fibre))])
        # The start's tendon rate is the keyframe's (the isometric start: the unit's whole
        # rate), read by the sensor before any step; the length's one-sided difference there
        # would carry the first step's onset of the excitation (a 9 % jump at a step onset).
        if len(ts["time_s"]) > 1 and "tendon_velocity_sensor_m_per_s" in ts:
            speed = ts["tendon_velocity_m_per_s"].copy()
            speed[0] = ts["tendon_velocity_sensor_m_per_s"][0]
            out["tendon_velocity_m_per_s"] = speed
            out["tendon_power_W"] = ts["tendon_force_N"] * speed
    return out


def check_bead_mode(params: Parameters, ts: dict, timestep_s: float, bead_kg: float) -> None:
    """Refuse a Hill run whose step left the junction bead's stable range at some sample:
    h^2 k < 4 m + 2 h c (`steps.damped_bead_stable`), k the tendon's stiffness at the measured
    force plus the passive element's at the measured fibre length, c the muscle's damping at
    the measured activation, fibre length and speed. The plan's bound holds it without damping
    at the muscle's largest force; this catches a force above that (SimulationDiverged naming
    the time and the step that would hold)."""
    from mtc_mujoco.core.errors import SimulationDiverged
    from mtc_mujoco.engines.mujoco.steps import bead_stiffness_N_per_m, damped_bead_stable

    muscle = muscle_law.HillMuscle(params)
    fibre = ts["fibre_length_m"]
    stiffness = bead_stiffness_N_per_m(params, np.maximum(ts["tendon_force_N"], 0.0))
    stiffness = stiffness + muscle.passive_stiffness_N_per_m(fibre)
    damping = np.asarray(  # over the samples (asarray only says so: no copy)
        muscle.damping_N_s_per_m(ts["activation"], fibre, ts["fibre_velocity_m_per_s"]))
    stable = damped_bead_stable(timestep_s, bead_kg, stiffness, damping)
    if np.all(stable):
        return
    i = int(np.argmin(stable))
    limit = 2.0 * np.sqrt(bead_kg / stiffness[i])  # the undamped limit there
    raise SimulationDiverged(
        f"the junction bead's mode is unstable at t = {ts['time_s'][i]:.4f} s: tendon force "
        f"{ts['tendon_force_N'][i]:.4g} N with the muscle's damping down to "
        f"{damping[i]:.3g} N s/m, beyond what a {timestep_s:g} s step integrates; use a "
        f"<timestep_s> below {limit:.3g} s"
    )
