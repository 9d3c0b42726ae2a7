"""The package's exceptions: one root, `MtcError`, and the few kinds the command line maps to an
exit status.

    MtcError
    ├── ArgumentError (also a ValueError)    bad input: exit 2
    │   └── UnsupportedRun                   a choice the engine does not offer (capabilities)
    └── RunFailure (also a RuntimeError)     the run failed or its result was refused: exit 1
        ├── MissingDependency                an optional package the run needs is absent
        ├── SimulationDiverged               an engine's run went unstable
        └── ResultRefused                    a finished run broke one of the model's invariants

A message names an argument as ``<duration_s>``; ``str(error)`` writes the Python argument's
name (``duration_s``) and the command line renders the same error with its own option
(``--duration``) through `render`, so neither names an option the caller lacks.
"""

from __future__ import annotations

import re

_NAME = re.compile(r"<([a-z_]+)>")


class MtcError(Exception):
    """Root of every error the package raises on purpose."""

    template: str

    def __init__(self, template: str = ""):
        self.template = template
        super().__init__(self.render())

    def render(self, names: dict[str, str] | None = None) -> str:
        """The message with each ``<name>`` replaced by names[name], else by the name itself."""
        names = names or {}
        return _NAME.sub(lambda m: names.get(m.group(1), m.group(1)), self.template)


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
