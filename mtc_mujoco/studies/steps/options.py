"""The step studies' options, each in one place with its defaults: the timestep study, the
integrator study, the Hill muscle's step study and the junction-bead study. The command line
builds its options from these fields (`cli.grammar`), so this module imports nothing heavy."""

from __future__ import annotations

import math
from dataclasses import dataclass

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.options import Options, option

INTEGRATOR_NAMES = ("euler", "implicitfast", "rk4")  # MuJoCo's, as `integrator.INTEGRATORS`
HILL_CASES = ("rest", "counter-movement", "dynamics", "maximal", "maximal, counter-movement")
LAYOUTS = ("world", "tibia")  # where the junction bead hangs (`hill_steps`)
# (bead mass kg, step s): each step ~0.8-0.9 of the bead's bound 1.8 / omega_max at the defaults
# (0.897, 1.268, 1.793, 2.835, 4.01 ms for 0.05, 0.1, 0.2, 0.5, 1 kg).
BEAD_CANDIDATES = (
    (0.05, 8e-4),
    (0.1, 1.2e-3),
    (0.2, 1.6e-3),
    (0.2, 1.75e-3),
    (0.5, 2.5e-3),
    (1.0, 3.5e-3),
    (2.0, 5e-3),
)
_STEPS_DOC = "MuJoCo steps to study in seconds, comma-separated"


def parse_timesteps(text: str) -> tuple[float, ...]:
    """``0.001,0.0005`` as seconds; one-line ArgumentError otherwise."""
    if not text.strip():
        raise ArgumentError("<timesteps> is empty; give e.g. <timesteps> 0.001,0.0005")
    try:
        steps = tuple(float(s) for s in text.split(","))
    except ValueError:
        raise ArgumentError(f"<timesteps> {text!r} must be comma-separated seconds") from None
    if not all(math.isfinite(s) and s > 0 for s in steps):
        raise ArgumentError(f"<timesteps> {text!r} must be positive numbers of seconds")
    return steps


@dataclass(frozen=True, kw_only=True)
class TimestepStudyOptions(Options):
    """The timestep study's steps (`timestep.run_study`)."""

    what = "timestep study's options"

    timesteps: tuple[float, ...] = option(
        (0.001, 0.0009, 0.0008, 0.0005, 0.0002, 0.0001), _STEPS_DOC)


@dataclass(frozen=True, kw_only=True)
class IntegratorStudyOptions(Options):
    """The integrator study's steps, integrators and timed repeats
    (`integrator.run_integrator_study`)."""

    what = "integrator study's options"

    timesteps: tuple[float, ...] = option((1e-3, 8e-4, 5e-4, 2e-4, 1e-4), _STEPS_DOC)
    integrators: tuple[str, ...] = option(
        INTEGRATOR_NAMES, f"MuJoCo's integrators, comma-separated: {','.join(INTEGRATOR_NAMES)}")
    repeats: int = option(3, "best of this many timed runs")


@dataclass(frozen=True, kw_only=True)
class HillStepStudyOptions(Options):
    """The Hill muscle's step study: steps, cases and bead layouts (`hill_steps`)."""

    what = "Hill step study's options"

    timesteps: tuple[float, ...] = option((8e-4, 2e-4, 2.5e-5), _STEPS_DOC)
    cases: tuple[str, ...] = option(HILL_CASES, "the starts and activations studied "
                                    "(`hill_steps.CASES`)", cli=False)
    layouts: tuple[str, ...] = option(LAYOUTS, "where the junction bead hangs: from the world "
                                      "or from the tibia", cli=False)


@dataclass(frozen=True, kw_only=True)
class BeadStudyOptions(Options):
    """The junction-bead study's candidates (bead mass [kg], step [s]) and scenarios."""

    what = "bead study's options"

    candidates: tuple[tuple[float, float], ...] = option(
        BEAD_CANDIDATES, "(bead mass in kg, step in s) pairs", cli=False)
    scenarios: tuple[str, ...] = option(("paper", "free"), "the scenarios each runs", cli=False)
