"""Kawakami et al. (2002)'s protocol in the model, and what a run of it reads: the sledge's load
at a fraction of the model's maximal force at the foot, maximal effort without (NoCM) and with
(CM) a counter-movement; the plantar-flexion phase's peak Achilles force, power and work, and
the fascicle's length changes before and in it.

Experiment (Kawakami, Muraoka, Ito, Kanehisa, Fukunaga 2002, J Physiol 540:635-646): six men,
supine, maximal plantar flexion against a sliding table loaded to 40 % of maximal voluntary
force; its abstract's findings are quoted in `KAWAKAMI_2002_FINDINGS`, its measured values as
the paper quotes them in `studies.kawakami.measured`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import Result
from mtc_mujoco.studies.kawakami.options import KawakamiOptions

KAWAKAMI_2002 = "Kawakami et al. (2002), J Physiol 540:635-646"
KAWAKAMI_2002_FINDINGS = {
    "cm_fascicle": (
        'CM: fascicle length "initially increased with little electromyographic activity, then '
        "remained constant while the whole muscle-tendon unit lengthened, before decreasing in "
        'the final plantar flexion phase"'
    ),
    "nocm_fascicle": (
        'NoCM: "fascicle length decreased throughout the movement and the fascicle length at the '
        'onset of movement was longer than that of the corresponding phase in CM"'
    ),
    "cm_greater": (
        "\"The estimated peak force, average power, and work at the Achilles' tendon during the "
        'plantar flexion phase in CM were significantly greater than those in NoCM"'
    ),
}
MOVEMENTS = ("nocm", "cm")
MOVEMENT_LABELS = {"nocm": "NoCM", "cm": "CM"}


@dataclass(frozen=True, kw_only=True)
class PlantarFlexionPhase:
    """The phase from the foot angle's minimum (plantar flexion starts) to its maximum or the
    run's end: its span [s], peak Achilles force and tendon elongation, the work and average
    power of the whole unit (T times its shortening speed) and of the tendon into the foot,
    and the fascicle's, tendon's and unit's length changes before and in it [mm]."""

    phase_start_s: float
    phase_end_s: float
    duration_s: float
    peak_achilles_force_N: float
    peak_tendon_elongation_mm: float
    mtu_work_J: float
    mtu_average_power_W: float
    foot_work_J: float
    foot_average_power_W: float
    fascicle_change_before_phase_mm: float
    mtu_change_before_phase_mm: float
    tendon_change_before_phase_mm: float
    fascicle_change_in_phase_mm: float
    fascicle_length_at_onset_mm: float


@dataclass(frozen=True, kw_only=True)
class DorsiflexionPhases:
    """CM before plantar flexion [mm]: the fascicle's and the unit's change while the
    excitation is low (to the onset) and from the onset to plantar flexion; the lowest foot
    angle [deg]."""

    fascicle_change_low_excitation_mm: float
    mtu_change_low_excitation_mm: float
    fascicle_change_onset_to_plantar_flexion_mm: float
    mtu_change_onset_to_plantar_flexion_mm: float
    lowest_foot_angle_deg: float


def run_pair(engine: str = "mujoco", **overrides: Any) -> dict[str, Result]:
    """The Hill muscle's free jump from rest (NoCM) and from the counter-movement start (CM),
    activation derived from Eq. 1 (the Hill section's pair, not Kawakami's protocol)."""
    from mtc_mujoco.engines.simulate import simulate

    base = {"muscle_model": "hill", **overrides}
    return {
        "nocm": simulate("free", engine, **base),
        "cm": simulate("free", engine, **{**COUNTER_MOVEMENT_START, **base}),
    }


def foot_power_W(result: Result) -> np.ndarray:
    """The power the Achilles tendon delivers into the foot [W]: T u . v_heel, u the unit
    vector from the heel to the knee and v_heel = l2 omega (sin theta, cos theta) the heel's
    velocity as the plate turns about the toe (omega from the foot angle). The unit's own
    power, T times its shortening rate, is this less what it takes from the body at the knee
    (it pulls the knee down while the body rises): about (l2 - l1) / l2 of it."""
    ts, p = result.timeseries, result.summary["parameters"]
    l1, l2, shank = p["toe_to_ankle_m"], p["toe_to_heel_m"], p["shank_length_m"]
    theta = ts["foot_angle_rad"]
    omega = np.gradient(theta, ts["time_s"])
    line = np.stack([-l2 + l2 * np.cos(theta), shank + l1 * np.sin(theta) - l2 * np.sin(theta)])
    unit = line / np.hypot(*line)
    heel_velocity = l2 * omega * np.stack([np.sin(theta), np.cos(theta)])
    return np.asarray(ts["tendon_force_N"] * np.sum(unit * heel_velocity, axis=0))


def _phase_span(result: Result) -> tuple[int, int]:
    """The samples where plantar flexion starts (the foot angle's minimum before its maximum)
    and ends (its maximum); RunFailure where the foot never rises."""
    angle = result.timeseries["foot_angle_rad"]
    end = int(np.argmax(angle))
    start = int(np.argmin(angle[: end + 1]))
    if end <= start:
        raise RunFailure("the run has no plantar-flexion phase (the foot angle never rises)")
    return start, end


def plantar_flexion_phase(result: Result) -> PlantarFlexionPhase:
    """The plantar-flexion phase of a free run (`PlantarFlexionPhase`)."""
    ts = result.timeseries
    t = ts["time_s"]
    start, end = _phase_span(result)
    span = slice(start, end + 1)
    force = ts["tendon_force_N"][span]
    shortening = -np.gradient(ts["muscle_tendon_length_m"], t)[span]
    work = float(np.trapezoid(force * shortening, t[span]))
    foot_work = float(np.trapezoid(foot_power_W(result)[span], t[span]))
    duration = float(t[end] - t[start])

    def change_mm(column: str, first: int, last: int) -> float:
        return float((ts[column][last] - ts[column][first]) * 1e3)

    return PlantarFlexionPhase(
        phase_start_s=float(t[start]), phase_end_s=float(t[end]), duration_s=duration,
        peak_achilles_force_N=float(np.max(force)),
        peak_tendon_elongation_mm=float(np.max(ts["tendon_elongation_m"][span]) * 1e3),
        mtu_work_J=work, mtu_average_power_W=work / duration,
        foot_work_J=foot_work, foot_average_power_W=foot_work / duration,
        fascicle_change_before_phase_mm=change_mm("fibre_length_m", 0, start),
        mtu_change_before_phase_mm=change_mm("muscle_tendon_length_m", 0, start),
        tendon_change_before_phase_mm=change_mm("tendon_elongation_m", 0, start),
        fascicle_change_in_phase_mm=change_mm("fibre_length_m", start, end),
        fascicle_length_at_onset_mm=float(ts["fibre_length_m"][start] * 1e3),
    )


def maximal_foot_force_N(params: Parameters) -> float:
    """The model's largest isometric plantar-flexion force at the foot [N]: the toe's reaction
    when the muscle, fully active at its start fibre length, holds the plate flat, T_max
    (l2 - l1) / l1 (moments about the ankle), T_max = cos(alpha) F_max (FL + FP)."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    muscle = HillMuscle(params)
    t_max = float(muscle.line_force_N(1.0, muscle.start_fibre_length_m, 0.0))
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    return t_max * (l2 - l1) / l1


def protocol_overrides(params: Parameters, counter_movement: bool,
                       options: KawakamiOptions | None = None) -> dict[str, float | str]:
    """The Parameters of Kawakami's protocol: the body's weight (the sledge's load, its mass
    W / g) at the options' load fraction of `maximal_foot_force_N`, the start force F(0) that
    holds it still, T = W l1 / (l2 - l1); NoCM the maximal effort from there, CM the low
    excitation first (the load dorsiflexes the foot) and the maximal effort from the onset."""
    options = options or KawakamiOptions()
    load = options.load_fraction * maximal_foot_force_N(params)
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    start_N = load * l1 / (l2 - l1)
    out: dict[str, float | str] = {
        "muscle_model": "hill", "body_mass_kg": load / params.gravity_m_per_s2,
        "force_offset_N": start_N}
    if start_N < params.force_amplitude_N:
        # Eq. 1's amplitude, which the maximal and step excitations do not read, lowered to
        # the start force so that the parameters stay Eq. 1's valid ones (F(t) >= 0)
        out["force_amplitude_N"] = start_N
    if counter_movement:
        return out | {"hill_activation": "excitation",
                      "hill_excitation_initial": options.cm_low_excitation,
                      "hill_excitation": 1.0, "hill_excitation_onset_s": options.cm_onset_s}
    return out | {"hill_activation": "maximal"}


def preset_muscle(preset: str) -> Parameters:
    """The preset's parameters with the Hill muscle (the protocol's muscle)."""
    return Parameters.preset(preset).replace(muscle_model="hill")


def protocol_plan(preset: str, movement: str, engine: str = "mujoco",
                  options: KawakamiOptions | None = None, timestep_s: float | None = None,
                  duration_s: float | None = None, **fields: float) -> RunPlan:
    """The plan of one movement ("nocm" or "cm") of the protocol on ``preset``'s muscle, with
    Parameters ``fields`` changed first (the band's draws), over the window ``duration_s``
    (default pi/omega); the plan records the preset."""
    from mtc_mujoco.engines.registry import make_plan

    params = preset_muscle(preset).replace(**fields) if fields else preset_muscle(preset)
    overrides = protocol_overrides(params, movement == "cm", options)
    # every field set is read, but the amplitude a weak draw lowers (`protocol_overrides`)
    return make_plan("free", engine, preset=preset, timestep_s=timestep_s,
                     duration_s=duration_s, check_reads="force_amplitude_N" not in overrides,
                     **{**fields, **overrides})


def run_protocol(engine: str = "mujoco", timestep_s: float | None = None,
                 keys: tuple[str, ...] = MOVEMENTS, *, preset: str = "paper",
                 options: KawakamiOptions | None = None) -> dict[str, Result]:
    """The movements ``keys`` (NoCM, CM) under Kawakami's protocol on ``preset``'s muscle and
    one engine, at its default step or ``timestep_s`` [s]."""
    from mtc_mujoco.engines.simulate import run_plan

    return {key: run_plan(protocol_plan(preset, key, engine, options, timestep_s))
            for key in keys}


def dorsiflexion_phases(result: Result) -> DorsiflexionPhases:
    """CM's phases before plantar flexion (`DorsiflexionPhases`)."""
    ts = result.timeseries
    t = ts["time_s"]
    onset = int(np.searchsorted(t, result.summary["parameters"]["hill_excitation_onset_s"]))
    start, _ = _phase_span(result)
    fibre, mtu = ts["fibre_length_m"] * 1e3, ts["muscle_tendon_length_m"] * 1e3
    return DorsiflexionPhases(
        fascicle_change_low_excitation_mm=float(fibre[onset] - fibre[0]),
        mtu_change_low_excitation_mm=float(mtu[onset] - mtu[0]),
        fascicle_change_onset_to_plantar_flexion_mm=float(fibre[start] - fibre[onset]),
        mtu_change_onset_to_plantar_flexion_mm=float(mtu[start] - mtu[onset]),
        lowest_foot_angle_deg=float(np.degrees(np.min(ts["foot_angle_rad"]))),
    )


def plateau_span_s(result: Result) -> tuple[float, float] | None:
    """The first and last time [s] at which the contractile element carries at least fvmax
    times its isometric force (MuJoCo's eccentric plateau, where the bond graph's fibres give
    way), or None if the run never reaches it (De Groote's curves have no plateau)."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    muscle = HillMuscle(result.plan.params) if result.plan is not None else None
    if muscle is None or muscle.degroote:
        return None
    ts = result.timeseries
    isometric = ts["activation"] * muscle.F_max_N * muscle.fl(ts["fibre_length_m"])
    # 1e-9: the plateau's force itself, reached to round-off
    at = np.flatnonzero(ts["contractile_force_N"] >= muscle.fvmax * isometric * (1 - 1e-9))
    return (float(ts["time_s"][at[0]]), float(ts["time_s"][at[-1]])) if len(at) else None
