"""One entry point for every engine: parameters -> run -> Result (summary + time series)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from mtc_mujoco.parameters import Parameters
from mtc_mujoco.results import Result, summarize

ENGINES = ("analytic", "bondgraph", "mujoco")
SCENARIOS = ("paper", "free")
PIVOTS = ("toe", "ankle")
DEFAULT_SAMPLE_S = 1e-4  # output sampling of the analytic and bond-graph engines
MAX_DURATION_S = 10.0  # Eq. 1 is one push; longer runs are refused rather than left to crawl
MAX_SAMPLES = 2_000_000


def time_grid(duration_s: float, timestep_s: float) -> np.ndarray:
    """t = 0, dt, ..., N dt with N dt the step multiple nearest the duration (at least 1)."""
    nstep = max(1, int(round(duration_s / timestep_s)))
    return np.arange(nstep + 1) * timestep_s


def check_choice(name: str, value: str, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"unknown {name} {value!r}; choose one of {', '.join(choices)}")


def check_steps(duration_s: float, timestep_s: float) -> None:
    """The step actually used against the duration actually used (also for defaults)."""
    if timestep_s > duration_s:
        raise ValueError(
            f"the step {timestep_s:g} s is longer than the duration {duration_s:g} s; "
            "use a smaller --timestep or a longer --duration"
        )
    if duration_s / timestep_s > MAX_SAMPLES:
        raise ValueError(
            f"{duration_s:g} s at a {timestep_s:g} s step is {duration_s / timestep_s:.0f} steps, "
            f"more than {MAX_SAMPLES}; use a larger --timestep or a shorter --duration (a stiff "
            "tendon or a light junction lowers MuJoCo's default step)"
        )


def check_run_options(engine, scenario, pivot, duration_s, timestep_s) -> None:
    check_choice("engine", engine, ENGINES)
    check_choice("scenario", scenario, SCENARIOS)
    check_choice("pivot", pivot, PIVOTS)
    for name, value in (("duration", duration_s), ("timestep", timestep_s)):
        if value is not None and (not math.isfinite(value) or value <= 0):
            raise ValueError(f"--{name} must be a positive number of seconds, got {value!r}")
    if duration_s is not None and duration_s > MAX_DURATION_S:
        raise ValueError(f"--duration {duration_s:g} s exceeds the limit of {MAX_DURATION_S:g} s")
    if duration_s and timestep_s:
        check_steps(duration_s, timestep_s)
    if engine == "mujoco" and pivot != "toe":
        raise ValueError(
            "the MuJoCo model is the toe-pivot mechanism; --pivot ankle is a reading of the "
            "paper's graph, available with --engine bondgraph or analytic"
        )
    if scenario == "free" and engine == "analytic":
        raise ValueError(
            "the free scenario runs on --engine mujoco or bondgraph (the free graph with the "
            "real geometry); the closed form is the paper reading (--scenario paper)"
        )
    if scenario == "free" and pivot != "toe":
        raise ValueError("the free scenario turns the plate about the toe; use --pivot toe")


def simulate(
    scenario: str = "paper",
    engine: str = "bondgraph",
    pivot: str = "toe",
    duration_s: float | None = None,
    timestep_s: float | None = None,
    params: Parameters | None = None,
    **overrides,
) -> Result:
    """Run one engine. Keyword overrides are `Parameters` fields, e.g. ``body_mass_kg=60``.

    Starts from the equilibrium at F(0) with its rate (tendon stretched to carry F(0), moving
    at F'(0)/(g' + k_m)), and runs to duration_s (default pi/omega). The free scenario stops at
    take-off (`mtc_mujoco.takeoff`) and may start from a counter-movement
    (``initial_foot_angle_rad=-0.17, initial_body_velocity_m_per_s=-0.3``).
    """
    check_run_options(engine, scenario, pivot, duration_s, timestep_s)
    params = (params or Parameters()).replace(**overrides)
    duration = duration_s or params.half_period_s
    extras: dict = {}
    engine_summary: dict = {}
    if engine == "mujoco":
        from mtc_mujoco.mujoco_engine import simulate_mujoco

        ts, engine_summary, arrays = simulate_mujoco(params, scenario, duration, timestep_s)
        extras.update(arrays)
        step = float(ts["time_s"][1] - ts["time_s"][0])
    else:
        step = timestep_s or DEFAULT_SAMPLE_S
        check_steps(duration, step)
        times = time_grid(duration, step)
        if engine == "analytic":
            from mtc_mujoco import closed_form

            ts = closed_form.solve(params, times, pivot)
        elif scenario == "free":
            from mtc_mujoco import free_graph

            ts, engine_summary, graph = free_graph.run(params, times)
            extras["graph"] = graph
        else:
            from mtc_mujoco import paper_graphs

            ts, graph = paper_graphs.solve(params, times, pivot)
            extras["graph"] = graph
    header = {
        "scenario": scenario,
        "engine": engine,
        "pivot": pivot,
        "tendon_law": params.tendon_law,
        "timestep_s": step,
    }
    summary = summarize(ts, **header)
    if pivot == "ankle":
        summary.update(ankle_pivot_estimates(params, ts))
    summary.update(engine_summary)
    summary["parameters"] = dataclasses.asdict(params)
    return Result(summary=summary, timeseries=ts, extras=extras)


def ankle_pivot_estimates(params: Parameters, ts: dict[str, np.ndarray]) -> dict:
    """The tendon force read off the toe force at its peak, as the paper's section 2.4 does.

    A rigid plate balanced about the ankle gives T = R l1 / (l2 - l1) = 3 R. Reading the lever the
    other way round, T = R (l2 - l1) / l1 = R / 3, is nine times smaller: (l1 / (l2 - l1))^2 = 9,
    close to the paper's factor of 8.5 between its 350 N and the experiment's 3081 N.
    """
    i = int(np.argmax(ts["toe_reaction_force_N"]))
    toe_force = float(ts["toe_reaction_force_N"][i])
    l1, heel_arm = params.toe_to_ankle_m, params.heel_arm_about_ankle_m
    return {
        "toe_force_peak_time_s": float(ts["time_s"][i]),
        "tendon_force_at_toe_force_peak_N": float(ts["tendon_force_N"][i]),
        "tendon_force_from_toe_force_N": toe_force * l1 / heel_arm,
        "tendon_force_from_toe_force_inverted_lever_N": toe_force * heel_arm / l1,
        "inverted_lever_factor": (l1 / heel_arm) ** 2,
    }
