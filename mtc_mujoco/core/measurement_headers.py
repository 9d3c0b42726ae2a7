"""What a recording's column header says: the quantity a column holds and its unit, and which
model output a trace can be compared with.

A header is read as ``<name>_<unit>`` (``vertical_force_kN``, the package's own),
``<name> (<unit>)`` or ``<name> [<unit>]`` (``Fz [kN]``, what force-plate software writes), or a
bare time or vertical-force name (``Time``, ``Fz``: seconds and newtons). The unit is one of
`measurement.UNITS` (or the model's compounds), case as written; the name is normalised, and the
vertical force's names (`VERTICAL_FORCE_NAMES`) all read as ``vertical_force``, the model's toe
reaction (`MEASURED_OUTPUT`).
"""

from __future__ import annotations

import re

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.measurement import COMPOUND_UNITS, UNITS, Measurement, split_unit

BRACKETED = re.compile(r"^(?P<name>.*?\S)\s*[(\[]\s*(?P<unit>[^()\[\]]*?)\s*[)\]]\s*$")
VERTICAL_FORCE_NAMES = frozenset({
    "fz", "force_z", "forcez", "f_z", "vertical_force", "grf_z", "grfz", "fz_sum", "fzsum",
    "fz_total", "total_fz",
})
# the unit of a bare name, as force-plate software writes it
BARE_UNITS = {"time": "s", "vertical_force": "N"}
# a measured quantity -> the model's time-series column it is (a force plate measures the
# ground's push on the foot: the model's toe reaction)
MEASURED_OUTPUT = {"vertical_force": "toe_reaction_force"}


def normalise(name: str) -> str:
    """A header's name part as a quantity: lower case, runs of other characters as ``_``, the
    vertical force's names as ``vertical_force``."""
    text = re.sub(r"[^0-9a-z]+", "_", name.strip().lower()).strip("_")
    return "vertical_force" if text in VERTICAL_FORCE_NAMES else text


def parse_header(label: str) -> tuple[str, str]:
    """(quantity, unit) of a column header (see the module's docstring); ArgumentError naming
    the column where it gives no unit or an unknown one."""
    match = BRACKETED.match(label)
    if match is not None:
        unit = match["unit"]
        if unit not in UNITS and unit not in COMPOUND_UNITS:
            raise ArgumentError(f"column {label!r}: unit {unit!r} is unknown; use one of "
                                f"{', '.join(UNITS)}")
        return normalise(match["name"]), unit
    parts = split_unit(label)
    if parts is not None:
        return normalise(parts[0]), parts[1]
    quantity = normalise(label)
    if quantity in BARE_UNITS:
        return quantity, BARE_UNITS[quantity]
    stem, sep, last = label.rpartition("_")
    if sep and stem:  # a last part after the quantity: the unit it was meant to be
        raise ArgumentError(
            f"column {label!r}: {last!r} is not a unit the package knows; end the name with one "
            f"of {', '.join(UNITS)} (pounds-force: lbf)")
    raise ArgumentError(
        f"column {label!r} has no unit; end its name with one (vertical_force_N) or give it in "
        f"brackets (Fz (kN)), one of {', '.join(UNITS)}")


def is_time(label: str) -> bool:
    """Whether a header names the time (in a time unit)."""
    try:
        quantity, unit = parse_header(label)
    except ArgumentError:
        return False
    return quantity == "time" and UNITS.get(unit, ("",))[0] == "time"


def measured_output(m: Measurement) -> str:
    """The model's time-series column a trace measures: a force plate's vertical force is the
    toe reaction (``toe_reaction_force_N``); any other trace is what its name says."""
    return f"{MEASURED_OUTPUT.get(m.quantity, m.quantity)}_{m.unit}"


def check_output(m: Measurement, output: str, columns: tuple[str, ...]) -> None:
    """Refuse comparing the model's ``output`` with a trace that holds another of the model's
    ``columns`` (a force plate's force is the toe reaction, not the tendon force); a trace
    whose name is none of them (``force_N``) may be compared with any output."""
    held = measured_output(m)
    if held in columns and output != held:
        what = f"{m.column or m.name}" + (" (a force plate's vertical force)"
                                         if m.quantity in MEASURED_OUTPUT else "")
        raise ArgumentError(f"<output> {output} is not what the data holds: {what} is the "
                            f"model's {held}; compare {held} with it")
