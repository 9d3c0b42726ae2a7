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

from mtc_mujoco.core.errors import ArgumentError, RunFailure

__all__ = ["ArgumentError", "RunFailure", "check_count", "failures_at_run_time",
           "positive_seconds", "real_number"]

# The largest count of frames or repeats a command takes: a million of even the cheapest run
# or frame takes hours, and more only makes the command's estimate meaningless.
MAX_COUNT = 1_000_000


def real_number(name: str, value: object) -> float:
    """`value` as a float if it is a real number (int, float, numpy scalar, Fraction, ...).

    Refused with a ValueError naming `name`: booleans (True is not a length), strings, complex
    numbers, and integers too large for a float (they would overflow to inf).
    """
    if type(value) is float and math.isfinite(value):  # the common case, without the ABC checks
        return value
    import numpy as np  # (here: the command line checks its options without loading numpy)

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


def count_text(value: int) -> str:
    """A whole number as a message shows it: in full, or its size when it has many digits."""
    digits = str(abs(value))
    return str(value) if len(digits) <= 15 else f"{'-' if value < 0 else ''}1e{len(digits) - 1}+"


def check_count(name: str, value: int, low: int = 1, high: int = MAX_COUNT,
                why: str = "") -> int:
    """``value`` for ``<name>``, a whole number from `low` to `high`; ArgumentError otherwise
    (``why``: the reason for `high`, appended in parentheses)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ArgumentError(f"<{name}> must be a whole number, got {value!r}")
    if value < low:
        raise ArgumentError(f"<{name}> {count_text(value)} must be at least {low}")
    if value > high:
        reason = f" ({why})" if why else ""
        raise ArgumentError(f"<{name}> {count_text(value)} is more than {high}{reason}")
    return int(value)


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
