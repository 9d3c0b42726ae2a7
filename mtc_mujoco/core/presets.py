"""Named parameter sets: `Parameters.preset(NAME)` and the command line's ``--preset NAME``.

- ``paper``: the defaults, Table 1 and Eq. 1 of the paper (the Hill muscle, where chosen, the
  lumped triceps surae of Rajagopal et al. 2016).
- ``in-vivo``: the Hill muscle scaled so that, fully active at its start fibre length, it pulls
  the tendon with the maximal Achilles tendon force measured in vivo by Peltonen et al. (2010):
  3.5 kN. Every other value is the paper's; the tendon keeps the paper's quadratic law, whose
  tangent stiffness at 3.5 kN (234 N/mm) lies within Peltonen's 430 +- 200 N/mm.

Each value a preset sets names its source (`PresetValue.source`); the docs' parameter table is
made from them. A preset is derived from its sources alone, never from a result it is compared
with. Fields given with a preset (``--set``) apply after it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Hashable
from dataclasses import dataclass
from typing import Protocol

from mtc_mujoco.core.choices import PRESET_NAMES  # the names, defined there
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.muscle_law import HillFields

# Peltonen, Cronin, Stenroth, Finni, Avela (2010), "Achilles tendon stiffness is unchanged one
# hour after a marathon", J Exp Biol 213:1259-1265: maximal Achilles tendon force and tendon
# stiffness, mean +- SD.
PELTONEN_2010 = "Peltonen et al. (2010), J Exp Biol 213:1259"
PELTONEN_MAX_TENDON_FORCE_N = 3500.0
PELTONEN_MAX_TENDON_FORCE_SD_N = 600.0
PELTONEN_STIFFNESS_N_PER_M = 430e3
PELTONEN_STIFFNESS_SD_N_PER_M = 200e3


@dataclass(frozen=True, kw_only=True)
class PresetValue:
    """One field of a preset: its value and where the value comes from."""

    field: str
    value: float | str
    source: str


@dataclass(frozen=True, kw_only=True)
class Preset:
    """A named parameter set: what it is for, the fields it sets (each with its source) and
    the fields it keeps at the paper's values on purpose (named, with theirs)."""

    name: str
    summary: str
    values: tuple[PresetValue, ...] = ()
    kept: tuple[PresetValue, ...] = ()

    def assignments(self) -> dict[str, float | str]:
        """The fields the preset sets and their values (`Parameters.preset` applies them to the
        defaults)."""
        return {v.field: v.value for v in self.values}

    def fields(self) -> frozenset[str]:
        """The names of the fields the preset sets."""
        return frozenset(v.field for v in self.values)


class PresetBase(HillFields, Hashable, Protocol):
    """The fields of the defaults a preset is derived from (a protocol: `Parameters` passes
    itself, so this module does not import it; frozen, so the presets are made once)."""

    @property
    def tendon_quadratic_stiffness_N_per_m2(self) -> float:
        """k2 of the paper's tendon law [N/m^2]."""


def isometric_line_force_per_newton(params: HillFields) -> float:
    """The line force [N] per newton of F_max of the fully active muscle held at its start
    fibre length, cos(alpha) (FL + FP) there (dimensionless): the factor between a muscle's
    maximal isometric force and the force it pulls the tendon with."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    muscle = HillMuscle(params)
    line = float(muscle.line_force_N(1.0, muscle.start_fibre_length_m, 0.0))
    return line / params.hill_max_isometric_force_N


def paper_tangent_stiffness_N_per_m(params: PresetBase, force_N: float) -> float:
    """The paper's quadratic tendon law's tangent stiffness at ``force_N`` [N]: d(k2 x^2)/dx at
    x = sqrt(F / k2), 2 sqrt(k2 F) [N/m]."""
    return 2.0 * math.sqrt(params.tendon_quadratic_stiffness_N_per_m2 * force_N)


@functools.cache
def presets(paper: PresetBase) -> dict[str, Preset]:
    """Every preset by name, derived from the defaults ``paper`` (`Parameters()`; made once)."""
    factor = isometric_line_force_per_newton(paper)
    f_max = PELTONEN_MAX_TENDON_FORCE_N / factor
    k_paper = paper_tangent_stiffness_N_per_m(paper, PELTONEN_MAX_TENDON_FORCE_N)
    pennation = math.degrees(paper.hill_pennation_rad)
    in_vivo = Preset(
        name="in-vivo",
        summary="the Hill muscle scaled to pull the tendon with the in-vivo maximal Achilles "
        "tendon force, 3.5 kN",
        values=(
            PresetValue(field="muscle_model", value="hill", source=(
                f"the 3.5 kN of {PELTONEN_2010} is a muscle's maximum, which the Hill muscle "
                "has (Eq. 1 prescribes its force)")),
            PresetValue(field="hill_max_isometric_force_N", value=f_max, source=(
                f"{PELTONEN_2010}: maximal Achilles tendon force 3.5 +- 0.6 kN, divided by "
                f"cos(alpha) (FL + FP) = {factor:.4f} of the lumped muscle (pennation "
                f"{pennation:.1f} deg, Rajagopal et al. 2016) at its start fibre length")),
            PresetValue(field="thelen_max_force_N", value=f_max, source=(
                "Thelen (2003): the tendon's force is normalised by its muscle's maximal "
                "isometric force (read with tendon_law thelen only)")),
        ),
        kept=(
            PresetValue(field="tendon_quadratic_stiffness_N_per_m2",
                        value=paper.tendon_quadratic_stiffness_N_per_m2, source=(
                "the paper's law, calibrated on its 2600 N at 25.8 mm: tangent stiffness "
                f"{paper_tangent_stiffness_N_per_m(paper, 2600.0) / 1e3:.0f} N/mm at 2600 N, "
                f"{k_paper / 1e3:.0f} N/mm at 3.5 kN, inside the 430 +- 200 N/mm of "
                f"{PELTONEN_2010}")),
            PresetValue(field="hill_optimal_fibre_length_m",
                        value=paper.hill_optimal_fibre_length_m, source=(
                "Rajagopal et al. (2016), lumped: a maximal force does not set a fibre length")),
        ),
    )
    return {
        "paper": Preset(name="paper", summary="the paper's Table 1 and Eq. 1 (the defaults)"),
        "in-vivo": in_vivo,
    }


def check_preset(name: object) -> str:
    """``name`` if it names a preset; else ArgumentError in one line listing the presets."""
    if name not in PRESET_NAMES:
        raise ArgumentError(f"unknown <preset> {name!r}; the presets: {', '.join(PRESET_NAMES)}")
    return str(name)


def get_preset(name: str, paper: PresetBase) -> Preset:
    """The preset called ``name``, derived from the defaults ``paper`` (ArgumentError listing
    the presets for an unknown name)."""
    return presets(paper)[check_preset(name)]


def overlap_lines(preset: Preset, given: dict[str, object], flags: dict[str, str]) -> list[str]:
    """One line for each field of ``given`` that ``preset`` also sets, saying that the given
    value wins (it applies after the preset); ``flags`` names the option that gave each."""
    own = preset.assignments()
    lines = []
    for field in sorted(set(given) & set(own)):
        flag = flags.get(field)
        option = f"{flag} {_text(given[field])}" if flag else f"--set {field}={_text(given[field])}"
        lines.append(f"{option} wins over the {preset.name} preset's {field} = "
                     f"{_text(own[field])} (it applies after the preset)")
    return lines


def _text(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
