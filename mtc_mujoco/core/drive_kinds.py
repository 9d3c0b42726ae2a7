"""The kinds of drive table, and the checks of a table's samples against its kind.

`KINDS`: each kind's column name (its quantity and unit), meaning, the muscle model (and Hill
activation modes) it drives and its physical range. `check_samples` and `check_range` check a
table's samples when it is made (`core.drive.TableDrive`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.run_options import exact_text
from mtc_mujoco.core.scale import SCALE_FACTOR

# Fewest samples of a table: OpenSim's cubic GCVSpline needs 2 x 2 = 4 knots.
MIN_SAMPLES = 4
# How far the natural spline may leave a kind's physical range between samples, relative to
# the table's largest magnitude: a spline through a trace that touches its bound (a force
# falling to zero) overshoots it by about h^4 F'''' / 384, a sampling artefact far below any
# physical force (1e-6 of a 2600 N peak is 2.6 mN). Beyond this the table is refused, naming
# where. A bounded kind's PCHIP never leaves its samples' range.
SPLINE_SLACK_RELATIVE = 1e-6
# The largest muscle force a table may give: the scale rule of the parameters (`core.scale`, a
# factor 1e9) about Eq. 1's peak F(0) + A = 2600 N of Table 1. Beyond it the model's arithmetic
# leaves the doubles' range (the tendon's stretch squares the force).
MAX_TABLE_FORCE_N = 2600.0 * SCALE_FACTOR


@dataclass(frozen=True)
class DriveKind:
    """One kind of drive table: its column name (the quantity and its unit), what it means, the
    muscle model it drives (and, for the Hill muscle, the `hill_activation` modes that take it),
    and the physical range of its values (``bound``: why, as a refusal says it)."""

    name: str
    unit: str
    meaning: str
    muscle_model: str
    low: float
    high: float
    hill_activations: tuple[str, ...] = ()
    bound: str = ""
    # how every engine reads between samples (`core.drive`): "natural" (the natural cubic
    # spline) or "pchip" (shape-preserving: never outside the samples' range)
    interpolation: str = "natural"


KINDS: dict[str, DriveKind] = {
    kind.name: kind
    for kind in (
        DriveKind("muscle_force_N", "N", "the muscle's contractile force, a tension", "eq1",
                  0.0, MAX_TABLE_FORCE_N, (),
                  "a muscle cannot push, nor pull beyond a factor 1e9 of Eq. 1's 2600 N peak"),
        DriveKind("activation_1", "1", "the Hill muscle's activation", "hill", 0.0, 1.0,
                  ("derived",), "an activation lies in [0, 1]", "pchip"),
        # the excitation u(t) of the first-order activation dynamics from the holding a0
        DriveKind("excitation_1", "1", "the Hill muscle's excitation", "hill", 0.0, 1.0,
                  ("excitation",), "an excitation lies in [0, 1]", "pchip"),
    )
}


def table_role(kind: str, mode: str) -> str:
    """What a Hill table is and why activation mode ``mode`` does not take it (a refusal's
    words)."""
    if kind == "excitation_1":
        why = ("is the activation itself, not an excitation" if mode == "derived" else
               "sets the excitation u = 1 itself" if mode == "maximal" else
               "takes Eq. 1's derived activation as the excitation")
        return f"an excitation; <hill_activation> {mode!r} {why}"
    why = "sets the excitation u = 1 itself" if mode == "maximal" else (
        "would filter it as an excitation")
    return f"an activation; <hill_activation> {mode!r} {why}"


class Samples(Protocol):
    """What `check_range` reads of a table (`core.drive.TableDrive`)."""

    @property
    def time_s(self) -> np.ndarray:
        """The sample times [s]."""
        ...

    @property
    def values(self) -> np.ndarray:
        """The samples' values."""
        ...

    @property
    def label(self) -> str:
        """The table as a message names it."""
        ...

    def value_range(self) -> tuple[float, float]:
        """The interpolant's smallest and largest value."""
        ...


def check_samples(source: str, time_s: object, values: object) -> tuple[np.ndarray, np.ndarray]:
    """Read-only float64 copies of the samples, checked: one dimension, equal lengths, at
    least MIN_SAMPLES, finite, time strictly increasing."""
    try:
        t = np.array(time_s, dtype=float)
        v = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentError(
            f"the drive table {source}: time and values must be numbers"
        ) from None
    if t.ndim != 1 or v.ndim != 1 or len(t) != len(v):
        raise ArgumentError(
            f"the drive table {source}: time and values must be two 1-D arrays of one length, "
            f"got shapes {t.shape} and {v.shape}"
        )
    if len(t) < MIN_SAMPLES:
        raise ArgumentError(
            f"the drive table {source} has {len(t)} samples; a cubic spline every engine can "
            f"follow needs at least {MIN_SAMPLES}"
        )
    for name, array in (("time", t), ("values", v)):
        bad = ~np.isfinite(array)
        if bad.any():
            i = int(np.argmax(bad))
            raise ArgumentError(
                f"the drive table {source}: {name} at sample {i + 1} is {float(array[i])!r}, "
                "not a finite number; remove or fill it"
            )
    steps = np.diff(t)
    if not (steps > 0).all():
        i = int(np.argmax(~(steps > 0)))
        raise ArgumentError(
            f"the drive table {source}: time does not increase at sample {i + 2} "
            f"({exact_text(t[i])} s then {exact_text(t[i + 1])} s); sort it and drop repeats"
        )
    for array in (t, v):
        array.flags.writeable = False
    return t, v


def check_range(table: Samples, kind: DriveKind) -> None:
    """Refuse samples outside the kind's physical range, and an interpolant that leaves it
    between samples by more than SPLINE_SLACK_RELATIVE of the table's largest magnitude."""
    what = kind.bound
    v = table.values
    bad = (v < kind.low) | (v > kind.high)
    if bad.any():
        i = int(np.argmax(bad))
        raise ArgumentError(
            f"the drive table {table.label}: {kind.name} at t = {exact_text(table.time_s[i])} s "
            f"is {exact_text(v[i])}, outside [{kind.low:g}, {kind.high:g}] ({what})"
        )
    slack = SPLINE_SLACK_RELATIVE * float(np.max(np.abs(v)))
    low, high = table.value_range()
    if low < kind.low - slack or high > kind.high + slack:
        value = low if low < kind.low - slack else high
        raise ArgumentError(
            f"the drive table {table.label}: its natural cubic spline reaches {value:.6g} "
            f"between samples, outside [{kind.low:g}, {kind.high:g}] ({what}); sample it more "
            "densely where it turns near that bound"
        )
