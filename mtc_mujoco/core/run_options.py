"""Run options shared by every engine and command: the choices, the limits and the time grid.

One place for the scenario, engine and pivot names, the duration and step limits, the time grid
t = 0, dt, ..., N dt that every engine samples on, and the estimate of a run's (and a sweep's)
time. The limits hold for the run that will be made, defaults resolved (`check_resolved_run`),
not only for what was typed.
"""

from __future__ import annotations

import importlib.util
import math
import os
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from mtc_mujoco.core.choices import (  # the choices, defined once there
    BACKENDS,
    ENGINES,
    HILL_ACTIVATIONS,
    PIVOTS,
    SCENARIOS,
    Backend,
    EngineName,
    HillActivation,
    Pivot,
    Scenario,
)
from mtc_mujoco.core.errors import ArgumentError, MissingDependency, either

__all__ = ["BACKENDS", "ENGINES", "HILL_ACTIVATIONS", "PIVOTS", "SCENARIOS", "Backend",
           "EngineName", "HillActivation", "Pivot", "Scenario"]

if TYPE_CHECKING:
    from mtc_mujoco.core.parameters import Parameters

DEFAULT_SAMPLE_S = 1e-4  # output sampling of the analytic and bond-graph engines
MAX_DURATION_S = 10.0  # Eq. 1 is one push; longer runs are refused rather than left to crawl
MAX_SAMPLES = 2_000_000
# Wall time per output sample, measured on a shared 2-core machine (`mtc-mujoco bench` gives
# the ratios): the closed form is vectorised; the bond graph runs its generated code (paper run
# ~4 ms for 5,713 samples, free run ~0.3 s for 2,241), or, for graphs with a modulated R (the
# Hill muscle), its numeric engine, which evaluates the equations in Python at each sample and
# solver step ("bondgraph-numeric"); MuJoCo steps in C; OpenSim integrates and measures each
# sample from Python (~2 s a paper run at 1e-4 s). A free run stops at take-off, so its estimate
# over the whole window is an upper bound.
SECONDS_PER_SAMPLE = {
    ("analytic", "paper"): 2e-6,
    ("bondgraph", "paper"): 5e-6,
    ("bondgraph", "free"): 3e-4,
    ("bondgraph-numeric", "paper"): 5e-4,
    ("bondgraph-numeric", "free"): 4e-3,
    # MuJoCo sweeps, CPU per sample, everything included: 10,000 paper variants (2.29 M samples)
    # took 22.9 CPU-s, 2,000 free ones 1.2-1.5e-5 s a sample (`bench`); kept a little above
    ("mujoco", "paper"): 1.2e-5,
    ("mujoco", "free"): 2e-5,
    ("opensim", "paper"): 4e-4,
    ("opensim", "free"): 5e-4,
    # the Hill muscle on OpenSim: measuring a sample costs 1e-3 to 3e-3 s (at 1e-4 and 1e-3 s
    # grids); most of the time is the integrator's (SECONDS_PER_MODEL_S)
    ("opensim-hill", "paper"): 3e-3,
    ("opensim-hill", "free"): 3e-3,
}
# Wall time per second of model time, for engines whose integrator sets the cost whatever the
# grid: OpenSim's Hill muscle, where the junction bead between the tendon and the muscle's
# force-velocity damping holds the error-controlled steps near 10 us (measured 17-30 s for
# pi/omega = 0.571 s on the shared 2-core machine).
SECONDS_PER_MODEL_S = {"opensim-hill": 55.0}


def cost_key(engine: str, params: Parameters) -> str:
    """The SECONDS_PER_SAMPLE engine key of a run: the bond graph of the Hill muscle runs on the
    numeric engine (its contractile element is a modulated R, solved numerically); OpenSim's
    Hill muscle has its own costs."""
    hill = getattr(params, "muscle_model", "eq1") == "hill"
    if engine == "bondgraph" and hill:
        return "bondgraph-numeric"
    if engine == "opensim" and hill:
        return "opensim-hill"
    return engine
MAX_RUN_ESTIMATE_S = 600.0  # one run: refused above 10 minutes (use a larger step)
NOTE_RUN_ESTIMATE_S = 10.0  # the command line says how long a run will take above this
# A whole command (a sweep, a study, a fit) estimated above half an hour, or above half the
# machine's memory (`machine_memory_bytes`), is refused before any work, unless --allow-long
# where the command has it.
MAX_COMMAND_ESTIMATE_S = 1800.0
# The peak memory of a run per output sample, measured with tracemalloc (MuJoCo 592 B, the bond
# graph 489 B, the closed form 120 B, paper runs of 57,121 to 571,200 samples), kept above.
BYTES_PER_SAMPLE = 1024
# The two ways out of too many steps, each kept only where the caller has the option (`either`)
LARGER_STEP, SHORTER_WINDOW = "a larger <timestep_s>", "a shorter <duration_s>"


def time_grid(duration_s: float, timestep_s: float) -> np.ndarray:
    """t = 0, dt, ..., N dt with N dt the step multiple nearest the duration (at least 1)."""
    nstep = max(1, int(round(duration_s / timestep_s)))
    return np.arange(nstep + 1) * timestep_s


def check_choice(name: str, value: object, choices: tuple[str, ...]) -> None:
    """Refuse ``value`` for ``<name>`` unless it is in ``choices`` (ArgumentError listing them)."""
    if not isinstance(value, str) or value not in choices:
        raise ArgumentError(f"unknown <{name}> {value!r}; choose one of {', '.join(choices)}")


def exact_text(value: float) -> str:
    """``value`` as short as :g writes it where that reads back as the same number, else with
    every digit it needs (10.000001, not 10): a message comparing it with a limit stays true."""
    short = f"{value:g}"
    return short if float(short) == value else repr(float(value))


def above_text(value: float, limit: float) -> str:
    """``value``, above ``limit``, in four digits where they show it above, else in full."""
    short = f"{value:.4g}"
    return short if float(short) > limit else exact_text(value)


def check_steps(duration_s: float, timestep_s: float) -> None:
    """The step actually used against the duration actually used (also for defaults)."""
    if timestep_s > duration_s:
        raise ArgumentError(
            f"the step {exact_text(timestep_s)} s is longer than the duration "
            f"{exact_text(duration_s)} s"
            f"{either('; use ', 'a smaller <timestep_s>', 'a longer <duration_s>')}"
        )
    steps = duration_s / timestep_s  # inf for a subnormal step: more than 1.8e308 steps
    if steps > MAX_SAMPLES:
        if not math.isfinite(steps):
            count = "over 1e308"
        else:
            count = f"{steps:.0f}" if round(steps) > MAX_SAMPLES else exact_text(steps)
        raise ArgumentError(
            f"{exact_text(duration_s)} s at a {exact_text(timestep_s)} s step is {count} steps, "
            f"more than {MAX_SAMPLES}{either('; use ', LARGER_STEP, SHORTER_WINDOW)} (a stiff "
            "tendon or a light junction lowers MuJoCo's default step)"
        )


def check_duration(duration_s: float, explicit: bool, frequency_rad_per_s: float) -> None:
    """The window that will run, typed or the default pi/omega, against MAX_DURATION_S."""
    if duration_s <= MAX_DURATION_S:
        return
    if explicit:
        raise ArgumentError(
            f"<duration_s> {exact_text(duration_s)} s exceeds the limit of {MAX_DURATION_S:g} s"
        )
    raise ArgumentError(
        f"the default window pi/omega is {above_text(duration_s, MAX_DURATION_S)} s "
        "(force_frequency_rad_per_s = "
        f"{frequency_rad_per_s:g}), beyond the limit of {MAX_DURATION_S:g} s; give "
        + either("", f"<duration_s> of at most {MAX_DURATION_S:g} s",
                 f"force_frequency_rad_per_s >= {math.pi / MAX_DURATION_S:.4g}")
    )


def estimate_run_s(engine: str, scenario: str, duration_s: float, timestep_s: float) -> float:
    """Estimated wall time in seconds of one run: its samples times the engine's cost each, and
    its window times the engine's cost per second of model time (SECONDS_PER_MODEL_S)."""
    samples = duration_s / timestep_s + 1.0
    return samples * SECONDS_PER_SAMPLE.get(
        (engine, scenario), SECONDS_PER_SAMPLE[(engine, "paper")]
    ) + duration_s * SECONDS_PER_MODEL_S.get(engine, 0.0)


def check_resolved_run(engine: str, scenario: str, duration_s: float, timestep_s: float) -> float:
    """The resolved run's steps and estimated time; returns the estimate in seconds."""
    check_steps(duration_s, timestep_s)
    estimate = estimate_run_s(engine, scenario, duration_s, timestep_s)
    if estimate > MAX_RUN_ESTIMATE_S:
        raise ArgumentError(
            f"{duration_s:g} s at a {timestep_s:g} s step on the {engine.split('-')[0]} engine "
            "would take "
            f"about {estimate / 60:.0f} min (limit {MAX_RUN_ESTIMATE_S / 60:.0f} min)"
            + either("; use ", LARGER_STEP, SHORTER_WINDOW)
        )
    return estimate


def estimate_sweep_s(engine: str, scenario: str, runs: Iterable[tuple[float, float]],
                     threads: int = 1) -> float:
    """Estimated wall time of a sweep: the sum of its variants' run estimates.

    `runs` is an iterable of (duration_s, timestep_s) per variant, defaults resolved. MuJoCo
    variants run `threads` at a time (mujoco.rollout); bond-graph and closed-form ones one by one.
    """
    total = sum(estimate_run_s(engine, scenario, d, dt) for d, dt in runs)
    return total / max(1, threads) if engine == "mujoco" else total


def check_sweep_time(estimate_s: float, variants: int, allow_long: bool,
                     memory_bytes: float = 0.0) -> str:
    """A line stating a sweep's estimated time; refused above the command limits unless
    allow_long."""
    return check_command_time(
        estimate_s, f"{variants} variants", allow_long, "sweep fewer values", memory_bytes
    )


def machine_memory_bytes() -> float | None:
    """The memory this process may use: the machine's, or its control group's limit where
    lower (a container's); None where neither can be read."""
    try:
        total = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (OSError, ValueError, AttributeError):
        return None
    try:
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as handle:
            text = handle.read().strip()
        if text.isdigit():
            total = min(total, float(text))
    except OSError:
        pass
    return total


def check_command_time(estimate_s: float, what: str, allow_long: bool, fewer: str,
                       memory_bytes: float = 0.0) -> str:
    """A line stating a whole command's estimated time (``what``: its runs, e.g. "12 runs"),
    made from its plans before any work; refused above MAX_COMMAND_ESTIMATE_S, or with an
    estimated peak memory (``memory_bytes``) above half the machine's, unless allow_long, the
    message stating the estimate and ending with ``fewer`` (how to ask for less)."""
    line = f"{what}, estimated {format_seconds(estimate_s)}"
    if estimate_s > MAX_COMMAND_ESTIMATE_S and not allow_long:
        raise ArgumentError(
            f"{line}, more than {format_seconds(MAX_COMMAND_ESTIMATE_S)}; {fewer}"
            f"{either(', or pass ', '<allow_long> to run it anyway')}"
        )
    memory = machine_memory_bytes()
    if memory is not None and memory_bytes > memory / 2 and not allow_long:
        raise ArgumentError(
            f"{what} would need about {memory_bytes / 2**30:.3g} GiB of memory, more than half "
            f"of this machine's {memory / 2**30:.3g} GiB; {fewer}"
            f"{either(', or pass ', '<allow_long> to run it anyway')}"
        )
    return line


def format_seconds(seconds: float) -> str:
    """1.5 s, 12 min, 43 h: the unit that reads best."""
    if seconds < 120:
        return f"{seconds:.1f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 3.6e7:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 3600:.3g} h"  # 2.78e+296 h, not its 297 digits


def module_available(name: str) -> bool:
    """Whether the package ``name`` is installed (found without importing it)."""
    return importlib.util.find_spec(name) is not None


def opensim_available() -> bool:
    """Whether the optional `opensim` package is installed (found without importing it)."""
    return module_available("opensim")


def require_opensim(what: str = "<engine> opensim") -> None:
    """Refuse, in one line naming the extra, when OpenSim is needed but not installed."""
    if not opensim_available():
        raise MissingDependency(
            f"{what} needs the optional OpenSim package; install it with "
            "pip install 'mtc_mujoco[opensim]'"
        )
