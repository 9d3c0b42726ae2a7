"""What the command line prints when a command stops on an exception: one line and an exit status.

- The package's own errors (`MtcError`) are rendered with the command's option names (exit 2
  for bad input, 1 for a run-time failure); an OSError is its reason and file, without [Errno].
- An exception the package raised itself (a ``raise`` statement in mtc_mujoco) keeps its
  message, which was written for the user: a ValueError is bad input (exit 2), the rest exit 1.
- Anything else is the last resort: an exception from numpy, SciPy, MuJoCo, OpenSim, GLFW or
  Python's own arithmetic (an OverflowError's "(34, 'Numerical result out of range')") is
  wrapped in one line saying which command stopped, on what, and what to do (exit 1): for a
  numeric fault (`NUMERIC`) the values set, for any other a report with the traceback; --debug
  shows the traceback instead.

Warnings of the libraries (numpy's "overflow encountered in multiply", a GLFW error) go to the
package's logger at debug level, shown with --debug: every number a command hands out is checked
finite and against the model's invariants, so such a warning adds nothing to what it reports.
"""

from __future__ import annotations

import linecache
import logging
import os
import warnings
from types import TracebackType

import mtc_mujoco
from mtc_mujoco.core.errors import ArgumentError, MtcError

PACKAGE_DIR = os.path.dirname(os.path.abspath(mtc_mujoco.__file__)) + os.sep
# Raised by Python's arithmetic, never by the package on purpose: always the last resort.
ARITHMETIC = (OverflowError, ZeroDivisionError)
MAX_DETAIL = 200  # characters of a library's message kept in the wrapped line
# What a library raises on numbers it cannot work with (an overflow, a singular matrix, a NaN
# it refuses): the last resort's advice is then about the values; for anything else (a library
# that fails to load, a file it cannot parse) it is not.
NUMERIC = (ArithmeticError, ValueError)

log = logging.getLogger("mtc_mujoco.cli")


def error_line(error: Exception, names: dict[str, str]) -> str:
    """One line for an error: argument names rendered as options, OSError without [Errno]."""
    if isinstance(error, MtcError):
        return error.render(names, only=True)
    if isinstance(error, OSError) and error.strerror:
        where = f": {error.filename}" if error.filename else ""
        return f"{error.strerror}{where}"
    return str(error)


def _innermost(error: BaseException) -> TracebackType | None:
    tb = error.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb


def raised_on_purpose(error: BaseException) -> bool:
    """Whether the package raised `error` itself: its innermost frame is a ``raise`` statement in
    a file of mtc_mujoco (not a library's code, nor arithmetic failing on a package line)."""
    tb = _innermost(error)
    if tb is None or isinstance(error, ARITHMETIC):
        return False
    filename = tb.tb_frame.f_code.co_filename
    if not os.path.abspath(filename).startswith(PACKAGE_DIR):
        return False
    return linecache.getline(filename, tb.tb_lineno).lstrip().startswith("raise")


def error_report(error: Exception, names: dict[str, str], command: str) -> tuple[int, str]:
    """The exit status and the one line (without the "mtc-mujoco: error: " prefix) for `error`,
    which stopped `command`; `names` maps the API's argument names to the command's options."""
    if isinstance(error, MtcError):
        return (2 if isinstance(error, ArgumentError) else 1), error.render(names, only=True)
    if isinstance(error, OSError) and error.strerror:
        return 1, error_line(error, names)
    if raised_on_purpose(error):
        return (2 if isinstance(error, ValueError) else 1), str(error)
    tb = _innermost(error)
    where = tb.tb_frame.f_globals.get("__name__", "?") if tb is not None else "?"
    kind = type(error).__qualname__
    module = type(error).__module__
    if module not in ("builtins", "__main__"):
        kind = f"{module.split('.')[0]}.{kind}"
    detail = " ".join(str(error).split()) or "no message"
    if len(detail) > MAX_DETAIL:
        detail = detail[: MAX_DETAIL - 3] + "..."
    if isinstance(error, NUMERIC):
        advice = ("values far from their defaults are the usual cause: bring the ones you set "
                  "nearer them, or rerun with --debug for the traceback and report it if the "
                  "inputs are sound")
    else:
        advice = ("no value you set causes that: rerun with --debug for the traceback and "
                  "report it")
    return 1, f"{command} stopped on an unexpected {kind} in {where} ({detail}); {advice}"


def log_library_warnings(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: object = None,
    line: str | None = None,
) -> None:
    """A `warnings.showwarning` that logs a library's warning as one debug line (--debug)."""
    log.debug("%s (%s:%d): %s", category.__name__, os.path.basename(filename), lineno, message)


def route_warnings() -> None:
    """Send the warnings of this process to `log_library_warnings` (call inside
    `warnings.catch_warnings()`, which puts the previous handler back)."""
    warnings.showwarning = log_library_warnings
