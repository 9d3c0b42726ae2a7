"""The names of every run choice, defined once: scenario, engine, pivot, backend, muscle model,
tendon law, the Hill muscle's activation and curves, and the kinds of drive table.

This module imports nothing beyond the standard library, so that the command line builds its
options (and answers ``--help`` and ``--version``) without loading numpy; the modules that give
the choices their meaning (`run_options`, `parameters`, `activation`, `muscle_law`,
`drive_kinds`) re-export them from here.
"""

from __future__ import annotations

from typing import Literal, get_args

Scenario = Literal["paper", "free"]
EngineName = Literal["analytic", "bondgraph", "mujoco", "opensim"]
Pivot = Literal["toe", "ankle"]
# How the MuJoCo engine steps: "cpu" (C MuJoCo, mujoco.rollout) or "warp" (MuJoCo Warp, on a
# CPU or CUDA device). MuJoCo Warp is a backend of the MuJoCo engine, not an engine of its own:
# the same model, controls and measurements, stepped elsewhere.
Backend = Literal["cpu", "warp"]
SCENARIOS: tuple[str, ...] = get_args(Scenario)
ENGINES: tuple[str, ...] = get_args(EngineName)
PIVOTS: tuple[str, ...] = get_args(Pivot)
BACKENDS: tuple[str, ...] = get_args(Backend)

TENDON_LAWS = ("quadratic", "linear", "thelen")
MUSCLE_MODELS = ("eq1", "hill")
# How the Hill muscle is activated (`core.activation`): Eq. 1's derived activation itself, or
# an excitation through first-order activation dynamics (Eq. 1's derived activation as the
# excitation, a step excitation, or u = 1, a maximal effort). The choices of every engine's
# `Capabilities.hill_activations`.
HillActivation = Literal["derived", "dynamics", "excitation", "maximal"]
HILL_ACTIVATIONS: tuple[str, ...] = get_args(HillActivation)
# The Hill muscle's curve sets (`hill_curves`): MuJoCo's (the default) and De Groote's.
HILL_CURVES = ("mujoco", "degroote2016")
# The kinds of drive table (`core.drive_kinds.KINDS`, in this order): the muscle force for the
# Eq. 1 muscle, the Hill muscle's activation or excitation.
DRIVE_KINDS = ("muscle_force_N", "activation_1", "excitation_1")
# The named parameter sets (`core.presets`): the paper's Table 1 and Eq. 1, and the in-vivo one.
PRESET_NAMES = ("paper", "in-vivo")
