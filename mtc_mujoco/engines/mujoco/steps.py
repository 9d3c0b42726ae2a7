"""The MuJoCo engine's step rule: its default step per scenario, muscle and activation, and the
stability bound that lowers or refuses a step. No mujoco import: plans are made before MuJoCo
loads.

The defaults are the largest steps that keep the MuJoCo-vs-bond-graph tolerances, as the timestep,
bead and Hill-step studies find them: the free scenario's 0.05 kg bead at 0.8 ms, the paper
scenario's 0.5 kg bead (`Parameters.paper_junction_mass_kg`) at 2.5 ms, the Hill muscle at
0.8 ms and the jumps of its excitation modes at `HILL_JUMP_TIMESTEP_S`. The bound: MuJoCo treats
spring stiffness explicitly, so the junction bead (mass m_j) between the tendon (stiffness g'(x))
and the muscle bounds the step at 2 / omega, omega = sqrt(g'(x_max) / m_j) at the largest force
the run can reach. The Hill muscle's damping widens that range (`damped_bead_stable`) but can
vanish, so the bound does not count on it and a run is checked afterwards at every sample
(`engines.mujoco.hill.check_bead_mode`). The studies' figures: the docs' MuJoCo model page and
the Hill-muscle tutorial's step rule.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from mtc_mujoco.core.drive import EQUATION_ONE, Drive, TableDrive
from mtc_mujoco.core.parameters import Parameters, junction_field
from mtc_mujoco.core.tendon_law import tendon_law

DEFAULT_TIMESTEP_S = 8e-4
SCENARIO_TIMESTEP_S = {"paper": 2.5e-3, "free": DEFAULT_TIMESTEP_S}
HILL_TIMESTEP_S = {"paper": DEFAULT_TIMESTEP_S, "free": DEFAULT_TIMESTEP_S}
# The free scenario's jumps of the excitation modes (docs/tutorials/hill.md, the step study).
HILL_JUMP_TIMESTEP_S = 1e-4
JUMP_ACTIVATIONS = ("excitation", "maximal")
# 10 % inside the explicit limit 2 / omega.
BOUND_FRACTION = 0.9


def default_timestep_s(scenario: str, params: Parameters | None = None) -> float:
    """The scenario's default MuJoCo step [s] for these parameters' muscle model and
    activation (a plan lowers it to the stability bound if needed)."""
    if params is not None and params.muscle_model == "hill":
        if scenario == "free" and params.hill_activation in JUMP_ACTIVATIONS:
            return HILL_JUMP_TIMESTEP_S
        return HILL_TIMESTEP_S[scenario]
    return SCENARIO_TIMESTEP_S[scenario]


def junction_mass_kg(params: Parameters, scenario: str) -> float:
    """The junction bead's mass [kg] in this scenario's model (`junction_field`)."""
    return getattr(params, junction_field(scenario, params.muscle_model))


def bound_force_N(params: Parameters, drive: Drive = EQUATION_ONE) -> float:
    """The largest tendon force the bound is taken at [N]: the drive's (`Drive.peak_force_N`:
    Eq. 1's C + A, or a force table's largest value), or the Hill muscle's largest line force
    (`HillMuscle.peak_line_force_N`; under an excitation table at its largest excitation, or
    at a0 where that is larger: the dynamics start there)."""
    if params.muscle_model == "hill":
        from mtc_mujoco.core.activation import floored_excitation
        from mtc_mujoco.core.muscle_law import HillMuscle

        muscle, a_peak = HillMuscle(params), None
        if isinstance(drive, TableDrive) and drive.kind == "excitation_1":
            a_peak = max(float(floored_excitation(params, drive.value_range()[1])),
                         muscle.holding_activation())
        return muscle.peak_line_force_N(a_peak)
    return drive.peak_force_N(params)


def bead_stiffness_N_per_m(params: Parameters, force_N: npt.ArrayLike) -> np.ndarray:
    """The bead's spring stiffness [N/m] at tendon force ``force_N``: the tendon's g'(x(F)), and
    Eq. 1's muscle spring k_m (the Hill muscle's passive element is added by the caller, at its
    fibre length)."""
    law = tendon_law(params)
    stiffness = np.asarray(law.stiffness(law.elongation(np.asarray(force_N, dtype=float))))
    return stiffness + (0.0 if params.muscle_model == "hill" else params.muscle_stiffness_N_per_m)


def stability_limit_s(params: Parameters, scenario: str = "paper",
                      drive: Drive = EQUATION_ONE) -> float:
    """Largest step accepted [s]: BOUND_FRACTION of the undamped bead's explicit limit
    2 / omega_max, omega_max = sqrt(stiffness(F_bound) / m_j) (`bound_force_N`).

    For the free scenario's 0.05 kg bead under Eq. 1 (2600 N) 2 / omega_max = 0.996 ms (a 1 ms
    step does diverge); for the paper scenario's 0.5 kg bead 3.15 ms; for the Hill muscle under
    maximal effort (14.5 kN) 0.65 ms (bound 0.58 ms).
    """
    stiffness = float(bead_stiffness_N_per_m(params, bound_force_N(params, drive)))
    return 2.0 * BOUND_FRACTION / math.sqrt(stiffness / junction_mass_kg(params, scenario))


def damped_bead_stable(timestep_s: float, bead_kg: float, stiffness_N_per_m: npt.ArrayLike,
                       damping_N_s_per_m: npt.ArrayLike) -> np.ndarray:
    """Whether implicitfast's step is stable for the bead between a spring (explicit) and a
    damper (implicit): h^2 k < 4 m + 2 h c (the Jury condition of the scheme's 2x2 update,
    v' = (m v - h k x) / (m + h c), x' = x + h v'); with c = 0 it is h < 2 sqrt(m / k)."""
    h = float(timestep_s)
    return h * h * np.asarray(stiffness_N_per_m) < 4.0 * bead_kg + 2.0 * h * np.asarray(
        damping_N_s_per_m)
