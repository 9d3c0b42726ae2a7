"""Input checks shared by the API and the command line: real numbers, and argument errors that
name the caller's own names.

A message names an argument as ``<duration_s>``; ``str(error)`` writes the Python argument's
name (``duration_s``), and the command line renders the same error with its option
(``--duration``) through `ArgumentError.render`, so neither names an option the caller lacks.
"""

from __future__ import annotations

import contextlib
import math
import numbers
from collections.abc import Iterator

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure

__all__ = ["ArgumentError", "RunFailure", "failures_at_run_time", "positive_seconds",
           "real_number"]


def real_number(name: str, value: object) -> float:
    """`value` as a float if it is a real number (int, float, numpy scalar, Fraction, ...).

    Refused with a ValueError naming `name`: booleans (True is not a length), strings, complex
    numbers, and integers too large for a float (they would overflow to inf).
    """
    if type(value) is float and math.isfinite(value):  # the common case, without the ABC checks
        return value
    if isinstance(value, bool | np.bool_):
        raise ArgumentError(f"<{name}> must be a number, got the boolean {value!r}")
    if not isinstance(value, numbers.Real):
        raise ArgumentError(f"<{name}> must be a real number, got {value!r}")
    try:
        number = float(value)
    except (OverflowError, TypeError, ValueError):
        raise ArgumentError(
            f"<{name}> is too large for a float (a number of {len(str(value))} digits)"
        ) from None
    if not math.isfinite(number):
        raise ArgumentError(f"<{name}> must be finite, got {value!r}")
    return number


def positive_seconds(name: str, value: object) -> float | None:
    """An optional duration or step in seconds: None, or a finite number > 0."""
    if value is None:
        return None
    try:
        number = real_number(name, value)
    except ValueError:
        number = float("nan")
    if not number > 0:
        raise ArgumentError(f"<{name}> must be a positive number of seconds, got {value!r}")
    return number


@contextlib.contextmanager
def failures_at_run_time() -> Iterator[None]:
    """Inside the block (running, writing) a ValueError is a run-time failure, not bad input:
    re-raised as RunFailure (exit 1), except an ArgumentError, which names a bad argument."""
    try:
        yield
    except ArgumentError:
        raise
    except ValueError as error:
        raise RunFailure(str(error).replace("<", "(").replace(">", ")")) from error
