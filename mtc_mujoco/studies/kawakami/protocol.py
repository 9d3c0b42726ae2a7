"""Kawakami et al. (2002) in the model: the Hill muscle's free jump without (NoCM) and with (CM)
a counter-movement, and the plantar-flexion phase's peak Achilles force, average power and work.

Experiment (Kawakami, Muraoka, Ito, Kanehisa, Fukunaga 2002, "In vivo muscle fibre behaviour
and tendon elasticity of human gastrocnemius during the counter-movement and non-counter-movement
plantar flexions", J Physiol 540:635-646; only its abstract was available to us): six men, supine,
maximal plantar flexion against a sliding table loaded to 40 % of maximal voluntary force. The
abstract's findings are quoted in `KAWAKAMI_2002_FINDINGS`; it gives no numbers for the phase's
force, power or work, so none are tabled here.
"""

from __future__ import annotations

import numpy as np

from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START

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


def run_pair(engine: str = "mujoco", **overrides) -> dict:
    """The Hill muscle's free jump from rest (NoCM) and from the counter-movement start (CM)."""
    from mtc_mujoco.engines.simulate import simulate

    base = {"muscle_model": "hill", **overrides}
    return {
        "nocm": simulate("free", engine, **base),
        "cm": simulate("free", engine, **{**COUNTER_MOVEMENT_START, **base}),
    }


def foot_power_W(result) -> np.ndarray:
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
    return ts["tendon_force_N"] * np.sum(unit * heel_velocity, axis=0)


def plantar_flexion_phase(result) -> dict:
    """The phase from the foot angle's minimum (plantar flexion starts) to its maximum or the
    series' end (take-off): duration, peak Achilles force, the work and average power of the
    whole muscle-tendon unit (T times its shortening speed, -dL_MTU/dt: what it delivers at
    both ends, heel and knee) and of the tendon into the foot (`foot_power_W`)."""
    ts = result.timeseries
    t, angle = ts["time_s"], ts["foot_angle_rad"]
    start = int(np.argmin(angle[: int(np.argmax(angle)) + 1]))
    end = int(np.argmax(angle))
    if end <= start:
        raise ValueError("the run has no plantar-flexion phase (the foot angle never rises)")
    span = slice(start, end + 1)
    force = ts["tendon_force_N"][span]
    shortening = -np.gradient(ts["muscle_tendon_length_m"], t)[span]
    work = float(np.trapezoid(force * shortening, t[span]))
    foot_work = float(np.trapezoid(foot_power_W(result)[span], t[span]))
    duration = float(t[end] - t[start])
    return {
        "phase_start_s": float(t[start]),
        "phase_end_s": float(t[end]),
        "duration_s": duration,
        "peak_achilles_force_N": float(np.max(force)),
        "mtu_work_J": work,
        "mtu_average_power_W": work / duration,
        "foot_work_J": foot_work,
        "foot_average_power_W": foot_work / duration,
        "fascicle_change_before_phase_mm": float(
            (ts["fibre_length_m"][start] - ts["fibre_length_m"][0]) * 1e3
        ),
        "mtu_change_before_phase_mm": float(
            (ts["muscle_tendon_length_m"][start] - ts["muscle_tendon_length_m"][0]) * 1e3
        ),
        "tendon_change_before_phase_mm": float(
            (ts["tendon_elongation_m"][start] - ts["tendon_elongation_m"][0]) * 1e3
        ),
        "fascicle_change_in_phase_mm": float(
            (ts["fibre_length_m"][end] - ts["fibre_length_m"][start]) * 1e3
        ),
        "fascicle_length_at_onset_mm": float(ts["fibre_length_m"][start] * 1e3),
    }


# --- their protocol in the model ---------------------------------------------------------------
# The sledge's load: 40 % of the maximal voluntary force (Kawakami et al. 2002, abstract), here
# of the model's largest isometric force at the foot.
LOAD_FRACTION = 0.40
# CM: the load dorsiflexes the foot while the excitation is low ("little electromyographic
# activity"), then the maximal effort. The level and the onset are this model's choices (the
# abstract gives neither): 0.05 and 80 ms, a dorsiflexion of about 9 deg.
CM_LOW_EXCITATION = 0.05
CM_ONSET_S = 0.08


def maximal_foot_force_N(params) -> float:
    """The model's largest isometric plantar-flexion force at the foot [N]: the toe's reaction
    when the muscle, fully active at its start fibre length, holds the plate flat, T_max
    (l2 - l1) / l1 (moments about the ankle), T_max = cos(alpha) F_max (FL + FP)."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    muscle = HillMuscle(params)
    t_max = float(muscle.line_force_N(1.0, muscle.start_fibre_length_m, 0.0))
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    return t_max * (l2 - l1) / l1


def protocol_overrides(params, counter_movement: bool) -> dict:
    """The Parameters of Kawakami's protocol: the body's weight (the sledge's load, its mass
    W / g) at LOAD_FRACTION of `maximal_foot_force_N`, the start force F(0) that holds it
    still, T = W l1 / (l2 - l1); NoCM the maximal effort from there, CM the low excitation
    first (the load dorsiflexes the foot) and the maximal effort from CM_ONSET_S."""
    load = LOAD_FRACTION * maximal_foot_force_N(params)
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    out = {"muscle_model": "hill", "body_mass_kg": load / params.gravity_m_per_s2,
           "force_offset_N": load * l1 / (l2 - l1)}
    if counter_movement:
        return out | {"hill_activation": "excitation", "hill_excitation_initial": CM_LOW_EXCITATION,
                      "hill_excitation": 1.0, "hill_excitation_onset_s": CM_ONSET_S}
    return out | {"hill_activation": "maximal"}


def run_protocol(engine: str = "mujoco", timestep_s: float | None = None,
                 keys: tuple[str, ...] = ("nocm", "cm")) -> dict:
    """NoCM and CM (``keys``) under Kawakami's protocol (`protocol_overrides`) on one engine,
    at its default step or ``timestep_s`` [s]."""
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.engines.simulate import simulate

    params = Parameters(muscle_model="hill")
    return {key: simulate("free", engine, timestep_s=timestep_s,
                          **protocol_overrides(params, key == "cm")) for key in keys}


def dorsiflexion_phases(result) -> dict:
    """CM's phases before plantar flexion [mm]: the fascicle's change while the excitation is
    low (to the onset), and from the onset to the start of plantar flexion, with the MTU's."""
    ts = result.timeseries
    t = ts["time_s"]
    onset = int(np.searchsorted(t, result.summary["parameters"]["hill_excitation_onset_s"]))
    start = int(plantar_flexion_phase(result)["phase_start_s"] / (t[1] - t[0]) + 0.5)
    fibre, mtu = ts["fibre_length_m"] * 1e3, ts["muscle_tendon_length_m"] * 1e3
    return {
        "fascicle_change_low_excitation_mm": float(fibre[onset] - fibre[0]),
        "mtu_change_low_excitation_mm": float(mtu[onset] - mtu[0]),
        "fascicle_change_onset_to_plantar_flexion_mm": float(fibre[start] - fibre[onset]),
        "mtu_change_onset_to_plantar_flexion_mm": float(mtu[start] - mtu[onset]),
        "lowest_foot_angle_deg": float(np.degrees(np.min(ts["foot_angle_rad"]))),
    }
