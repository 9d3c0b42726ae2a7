"""The Hill muscle in the OpenSim model: a DeGrooteFregly2016Muscle from the junction to the knee.

The package's lumped triceps surae with De Groote's curves (`hill_curves` "degroote2016",
`core.muscle_law`), mapped onto OpenSim's class so that it pulls exactly as the bond graph's Hill
muscle does: no pennation in OpenSim, with max_isometric_force = cos(alpha) F_max,
optimal_fiber_length = l_opt / cos(alpha) and tendon_slack_length = L(0) - l_start / cos(alpha)
(the package's pennation is rigid, so these give its normalised length, velocity and line force
term by term). The muscle's own tendon is rigid: De Groote's one-parameter tendon curve cannot
follow the package's tendon laws, so the Achilles tendon stays the model's own force. The control
is the activation (`ignore_activation_dynamics`): Eq. 1's derived activation as a `Sine`, or the
package's activation dynamics solved once and prescribed as a `SimmSpline`. The mapping, the
tendon's misfit and why OpenSim's own activation dynamics are not used: the OpenSim tutorial's
Hill-muscle section.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from mtc_mujoco.core import muscle_law
from mtc_mujoco.core.geometry import free_start
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.tendon_law import tendon_law
from mtc_mujoco.engines.opensim.quiet import osim

MUSCLE_NAME = "triceps_surae"
CONTROLLER_NAME = "activation"
# The spacing [s] of the samples of the activation dynamics' solution that the spline
# through them holds: measured 1e-7 of the peak activation between samples (3.8e-7 at 1 ms).
ACTIVATION_SAMPLE_S = 5e-4


class DeGrooteProperties(NamedTuple):
    """The DeGrooteFregly2016Muscle properties of a `Parameters` (SI units; see the module)."""

    max_isometric_force_N: float
    optimal_fiber_length_m: float
    tendon_slack_length_m: float
    max_contraction_velocity_per_s: float
    passive_fiber_strain: float
    activation_offset: float  # a(t) = offset + amplitude sin(omega t)
    activation_amplitude: float


def muscle_line_at_start_m(params: Parameters, scenario: str) -> float:
    """The junction-knee line at t = 0 [m]: the paper scenario's rest length, the free start's
    (a counter-movement start moves the knee and the heel)."""
    if scenario == "free":
        return free_start(params).muscle_length_m
    return float(params.muscle_rest_length_m)


def degroote_properties(params: Parameters, scenario: str) -> DeGrooteProperties:
    """OpenSim's zero-pennation muscle equal to the package's rigidly pennate one."""
    muscle = muscle_law.HillMuscle(params)
    c = muscle.cos_alpha
    isometric = muscle.F_max_N * float(muscle.fl(muscle.start_fibre_length_m))
    return DeGrooteProperties(
        max_isometric_force_N=c * muscle.F_max_N,
        optimal_fiber_length_m=muscle.l_opt_m / c,
        tendon_slack_length_m=muscle_line_at_start_m(params, scenario)
        - muscle.start_fibre_length_m / c,
        max_contraction_velocity_per_s=params.hill_max_contraction_velocity_per_s,
        passive_fiber_strain=params.hill_passive_strain,
        activation_offset=float(muscle.derived_activation(0.0)),
        activation_amplitude=params.force_amplitude_N / (c * isometric),
    )


def activation_function(params: Parameters, duration_s: float) -> osim.Function:
    """The activation a(t) on [0, duration_s] as an OpenSim Function of time (see the module):
    a Sine for "derived", a SimmSpline through the dynamics' solution for "dynamics"."""
    props = degroote_properties(params, "paper")
    if params.hill_activation == "derived":
        # a(t) = offset + amplitude sin(omega t); Sine(amplitude, omega, phase, offset)
        return osim.Sine(
            props.activation_amplitude,
            params.force_frequency_rad_per_s,
            0.0,
            props.activation_offset,
        )
    activation = muscle_law.HillMuscle(params).activation_function(duration_s)
    times = np.arange(int(np.ceil(duration_s / ACTIVATION_SAMPLE_S)) + 1) * ACTIVATION_SAMPLE_S
    spline = osim.SimmSpline()
    for t, a in zip(times, np.asarray(activation(times), dtype=float), strict=True):
        spline.addPoint(float(t), float(a))
    return spline


def add_muscle(model: osim.Model, params: Parameters, scenario: str, knee: osim.Vec3,
               duration_s: float) -> None:
    """The DeGrooteFregly2016Muscle `triceps_surae` from the junction to the knee, and the
    PrescribedController `activation` that drives it over [0, duration_s]."""
    props = degroote_properties(params, scenario)
    muscle = osim.DeGrooteFregly2016Muscle()
    muscle.setName(MUSCLE_NAME)
    muscle.set_max_isometric_force(props.max_isometric_force_N)
    muscle.set_optimal_fiber_length(props.optimal_fiber_length_m)
    muscle.set_tendon_slack_length(props.tendon_slack_length_m)
    muscle.set_pennation_angle_at_optimal(0.0)
    muscle.set_max_contraction_velocity(props.max_contraction_velocity_per_s)
    muscle.set_passive_fiber_strain_at_one_norm_force(props.passive_fiber_strain)
    muscle.set_active_force_width_scale(1.0)
    muscle.set_fiber_damping(0.0)
    muscle.set_ignore_tendon_compliance(True)
    muscle.set_ignore_activation_dynamics(True)
    muscle.addNewPathPoint("junction", model.getBodySet().get("junction"), osim.Vec3(0, 0, 0))
    muscle.addNewPathPoint("knee", model.getBodySet().get("tibia"), knee)
    model.addForce(muscle)
    controller = osim.PrescribedController()
    controller.setName(CONTROLLER_NAME)
    controller.addActuator(muscle)
    controller.prescribeControlForActuator(MUSCLE_NAME, activation_function(params, duration_s))
    model.addController(controller)


class TendonFit(NamedTuple):
    """De Groote's tendon curve fitted to the package's tendon law (`degroote_tendon_fit`)."""

    strain_at_one_norm_force: float
    max_error_N: float  # over elongations from 0 to the one at Eq. 1's peak force
    max_error_of_peak: float  # max_error_N over Eq. 1's peak force


def degroote_tendon_fit(params: Parameters) -> TendonFit:
    """The strain at one normalised force (normalised by the muscle's cos(alpha) F_max, over
    the tendon's slack length) for which De Groote's tendon curve is nearest, in the largest
    force error, to the package's tendon law from slack to Eq. 1's peak force; and that error.

    This is the construction the OpenSim muscle does not use (see the module): it shows what a
    compliant De Groote tendon would miss.
    """
    from scipy.optimize import minimize_scalar

    law = tendon_law(params)
    norm_force = degroote_properties(params, "paper").max_isometric_force_N
    slack = params.tendon_slack_length_m
    peak = params.force_offset_N + params.force_amplitude_N
    x = np.linspace(0.0, float(law.elongation(peak)), 401)
    target = law.force(x)

    def error(strain: float) -> float:
        curve = muscle_law.degroote_tendon_force(1.0 + x / slack, strain) * norm_force
        return float(np.max(np.abs(curve - target)))

    best = minimize_scalar(error, bounds=(1e-3, 1.0), method="bounded", options={"xatol": 1e-9})
    return TendonFit(float(best.x), float(best.fun), float(best.fun) / peak)
