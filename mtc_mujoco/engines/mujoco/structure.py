"""The structure of the MuJoCo model: what a compile's array sizes, actuator types and names
depend on, as a hashable key.

Most Parameters fields are numbers written into one compiled model (`variants.apply_batch`); a few
choices change what the compiler builds: the muscle model (Eq. 1's force actuator or MuJoCo's
muscle gain and bias), the Hill muscle's activation dynamics (an actuator state, na = 1) and the
Thelen tendon (a spline of dead-band tendons; `thelen_spline.KNOTS_PER_TOE` fixes its pieces, so
it is one structure). `variants.template(key)` is compiled once per key.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any, NamedTuple

from mtc_mujoco.core.activation import EXCITATION_MODES
from mtc_mujoco.core.parameters import Parameters


class Structure(NamedTuple):
    """What a compiled model's structure depends on (its array sizes, actuator types, names)."""

    scenario: str
    muscle_model: str  # "eq1": a force actuator; "hill": MuJoCo's muscle gain and bias
    # the Hill muscle's dyntype muscle (one actuator state, na = 1): every excitation mode
    activation_dynamics: bool
    thelen_tendon: bool  # the Thelen spline's dead-band tendons (len(KNOTS_PER_TOE) pieces)


def structure(params: Parameters, scenario: str = "paper") -> Structure:
    """The structure of `spec_for(params, scenario)`'s model."""
    hill = params.muscle_model == "hill"
    dynamics = hill and params.hill_activation in EXCITATION_MODES
    return Structure(scenario, params.muscle_model, dynamics, params.tendon_law == "thelen")


@functools.lru_cache(maxsize=4)
def default_structure(scenario: str = "paper") -> Structure:
    """The structure of the default Parameters (Eq. 1, a polynomial tendon)."""
    return structure(Parameters(), scenario)


def representative(key: Structure) -> Parameters:
    """The default Parameters with the structure's choice fields set (its template's numbers)."""
    choices: dict[str, Any] = {"muscle_model": key.muscle_model}
    if key.activation_dynamics:
        choices["hill_activation"] = "dynamics"
    if key.thelen_tendon:
        choices["tendon_law"] = "thelen"
    return Parameters(**choices)


def batch_structure(params_list: Sequence[Parameters], scenario: str) -> Structure:
    """The one structure of a batch's variants (ValueError naming the first that differs)."""
    key = structure(params_list[0], scenario)
    for i, params in enumerate(params_list):
        other = structure(params, scenario)
        if other != key:
            raise ValueError(
                f"apply_batch writes variants of one model structure; variant {i} is {other}, "
                f"variant 0 {key} (batch them apart)"
            )
    return key
