"""One entry point for every engine: parameters -> run -> Result (summary + time series)."""

from __future__ import annotations

import functools

import numpy as np

from mtc_mujoco.core.invariants import check_plan, check_result
from mtc_mujoco.core.parameters import Parameters, check_scenario_fields
from mtc_mujoco.core.results import Result, summarize
from mtc_mujoco.core.run_options import (
    DEFAULT_SAMPLE_S,
    ENGINES,
    SCENARIOS,
    check_choice,
    check_duration,
    check_resolved_run,
    check_run_options,
    cost_key,
    estimate_sweep_s,
    require_opensim,
    time_grid,
)
from mtc_mujoco.core.validation import ArgumentError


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
    take-off (`mtc_mujoco.core.takeoff`) and may start from a counter-movement
    (``initial_foot_angle_rad=-0.17, initial_body_velocity_m_per_s=-0.3``). engine "opensim"
    needs the optional extra (`pip install 'mtc_mujoco[opensim]'`; refused with
    `core.run_options.MissingDependency` without it); its timestep_s is the output grid.
    """
    duration_s, timestep_s = check_run_options(engine, scenario, pivot, duration_s, timestep_s)
    params = _run_parameters(engine, scenario, params, overrides)
    duration = duration_s or params.half_period_s
    check_duration(duration, duration_s is not None, params.force_frequency_rad_per_s)
    check_plan(engine, scenario, params)
    ts, engine_summary, extras, step = _run_engine(
        engine, scenario, pivot, params, duration, timestep_s
    )
    summary = _summary(engine, scenario, pivot, params, ts, step, engine_summary)
    # The one check of what will be handed out and written, every engine's keys merged.
    check_result(summary, ts, params)
    return Result(summary=summary, timeseries=ts, extras=extras)


def _run_parameters(
    engine: str, scenario: str, params: Parameters | None, overrides: dict
) -> Parameters:
    """The run's Parameters: ``params`` (or the defaults) with ``overrides``, checked."""
    if params is not None and not isinstance(params, Parameters):
        raise ArgumentError(f"<params> must be a Parameters, got {type(params).__name__}")
    params = params or _default_parameters()
    if overrides:
        params = params.replace(**overrides)
    check_scenario_fields(scenario, overrides, params.muscle_model)
    if params.muscle_model == "hill" and engine == "analytic":
        raise ValueError(
            "the closed form has no Hill muscle (its fibre length is a differential equation); "
            "use --engine bondgraph or mujoco with --muscle hill"
        )
    return params


def _run_engine(
    engine: str,
    scenario: str,
    pivot: str,
    params: Parameters,
    duration: float,
    timestep_s: float | None,
) -> tuple[dict, dict, dict, float]:
    """Run ``engine`` for ``duration`` [s]; returns (timeseries, engine summary, extras, step)."""
    extras: dict = {}
    engine_summary: dict = {}
    if engine == "mujoco":
        from mtc_mujoco.engines.mujoco.batch import simulate_mujoco

        ts, engine_summary, arrays = simulate_mujoco(params, scenario, duration, timestep_s)
        extras.update(arrays)
        step = float(ts["time_s"][1] - ts["time_s"][0])
    elif engine == "opensim":
        require_opensim()
        from mtc_mujoco.engines.opensim.engine import simulate_opensim

        step = timestep_s or DEFAULT_SAMPLE_S
        ts, engine_summary, opensim_extras = simulate_opensim(params, scenario, duration, step)
        extras.update(opensim_extras)
    else:
        step = timestep_s or DEFAULT_SAMPLE_S
        check_resolved_run(cost_key(engine, params), scenario, duration, step)
        ts, engine_summary, graph = _run_own_engine(
            engine, scenario, pivot, params, time_grid(duration, step)
        )
        if graph is not None:
            extras["graph"] = graph
    return ts, engine_summary, extras, step


def _run_own_engine(engine: str, scenario: str, pivot: str, params: Parameters, times):
    """The closed form or the bond graph at ``times`` [s]; returns (timeseries, engine summary,
    graph or None)."""
    engine_summary: dict = {}
    if engine == "analytic":
        from mtc_mujoco.engines import closed_form
        return closed_form.solve(params, times, pivot), engine_summary, None
    if params.muscle_model == "hill":
        from mtc_mujoco.engines.graphs import hill_graphs
        if scenario == "free":
            return hill_graphs.solve_free(params, times)
        ts, graph = hill_graphs.solve_paper(params, times, pivot)
        return ts, engine_summary, graph
    if scenario == "free":
        from mtc_mujoco.engines.graphs import free_graph
        return free_graph.run(params, times)
    from mtc_mujoco.engines.graphs import paper_graphs
    ts, graph = paper_graphs.solve(params, times, pivot)
    return ts, engine_summary, graph


def _summary(
    engine: str,
    scenario: str,
    pivot: str,
    params: Parameters,
    ts: dict,
    step: float,
    engine_summary: dict,
) -> dict:
    """The run's summary: header, the engine's quantities and the parameters (SI units)."""
    header = {
        "scenario": scenario,
        "engine": engine,
        "pivot": pivot,
        "tendon_law": params.tendon_law,
        "timestep_s": step,
    }
    if engine == "mujoco":
        # The batch path's summary (header included), so a sweep row is this run bit for bit.
        summary = dict(engine_summary)
        engine_summary = {}
    else:
        summary = summarize(ts, **header)
    if pivot == "ankle":
        summary.update(ankle_pivot_estimates(params, ts))
    summary.update(engine_summary)
    # (flat fields of numbers and names, in declaration order: the same dict as
    # dataclasses.asdict, without its deep copy and per-field lookups, nor private attributes)
    summary["parameters"] = params.as_dict()
    return summary


@functools.cache
def _default_parameters() -> Parameters:
    return Parameters()  # frozen, so one instance serves every call


def estimate_variants_s(
    engine: str,
    scenario: str,
    variants: list[Parameters],
    duration_s: float | None = None,
    timestep_s: float | None = None,
    threads: int = 1,
) -> float:
    """Estimated wall time in seconds of running every variant (a sweep), before any run.

    Each variant's window is duration_s or its own pi/omega, its step timestep_s or the engine's
    default (MuJoCo's stability bound can only lower it, so this is a lower bound there);
    `mtc_mujoco.core.run_options.estimate_sweep_s` adds them up per engine.
    """
    check_choice("engine", engine, ENGINES)
    check_choice("scenario", scenario, SCENARIOS)
    runs = []
    for p in variants:
        if engine == "mujoco":
            from mtc_mujoco.engines.mujoco.model import default_timestep_s

            step = timestep_s or default_timestep_s(scenario, p)
        else:
            step = timestep_s or DEFAULT_SAMPLE_S
        runs.append((duration_s or p.half_period_s, step))
    key = cost_key(engine, variants[0]) if variants else engine
    return estimate_sweep_s(key, scenario, runs, threads)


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
