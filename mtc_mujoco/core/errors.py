"""The package's exceptions: one root, `MtcError`, and the few kinds the command line maps to an
exit status.

    MtcError
    ├── ArgumentError (also a ValueError)    bad input: exit 2
    │   └── UnsupportedRun                   a choice the engine does not offer (capabilities)
    └── RunFailure (also a RuntimeError)     the run failed or its result was refused: exit 1
        ├── MissingDependency                an optional package the run needs is absent
        ├── SimulationDiverged               an engine's run went unstable
        └── ResultRefused                    a finished run broke one of the model's invariants

A message names an argument as ``<duration_s>``: ``str(error)`` writes the Python name and the
command line its own option (``--duration``) through `render`; advice written with `either`
gives a caller only the alternatives it has.
"""

from __future__ import annotations

import re

_NAME = re.compile(r"<([A-Za-z_][A-Za-z0-9_]*)>")
# `either`'s clause: START prefix SEP alternative SEP alternative ... END (control characters,
# which no message text holds)
_START, _SEP, _END = "\x02", "\x1f", "\x03"
_CLAUSE = re.compile(f"{_START}([^{_END}]*){_END}")


def either(prefix: str, *alternatives: str) -> str:
    """A clause of a message template: ``prefix`` and the alternatives joined by " or ", of
    which a caller rendering with ``only=True`` keeps those whose ``<name>`` marks it has
    (an alternative without marks is always kept); nothing at all if none is kept.

    ``f"...; {either('use ', 'a larger <timestep_s>', 'a shorter <duration_s>')}"``"""
    return _START + _SEP.join((prefix, *alternatives)) + _END


class MtcError(Exception):
    """Root of every error the package raises on purpose."""

    template: str

    def __init__(self, template: str = ""):
        self.template = template
        super().__init__(self.render())

    def render(self, names: dict[str, str] | None = None, only: bool = False) -> str:
        """The message with each ``<name>`` replaced by names[name], else by the name itself;
        with `only`, `either` clauses keep only the alternatives whose names are all in
        `names` (the caller has no other options)."""
        names = names or {}

        def clause(match: re.Match) -> str:
            prefix, *alternatives = match.group(1).split(_SEP)
            if only:
                alternatives = [a for a in alternatives
                                if all(n in names for n in _NAME.findall(a))]
            return prefix + " or ".join(alternatives) if alternatives else ""

        text = _CLAUSE.sub(clause, self.template)
        return _NAME.sub(lambda m: names.get(m.group(1), m.group(1)), text)


class ArgumentError(MtcError, ValueError):
    """A bad argument: a usage error (exit 2 on the command line)."""


class UnsupportedRun(ArgumentError):
    """A run plan asks an engine for a scenario, pivot, muscle, tendon or backend it lacks."""


class RunFailure(MtcError, RuntimeError):
    """A run that failed or whose results were refused: a run-time failure (exit 1)."""


class MissingDependency(RunFailure):
    """An optional dependency the run needs is not installed."""


class SimulationDiverged(RunFailure):
    """An engine's run went unstable; the message says what to change."""


class ResultRefused(RunFailure):
    """A finished run broke one of the model's invariants; nothing is written."""
