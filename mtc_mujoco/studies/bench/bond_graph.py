"""(e) of `bench`: the bond-graph engine's paper run against a hand-written
`scipy.integrate.solve_ivp` of the same state equations (toe-pivot paper reading, states
q_tendon and p_plate), same method, tolerances and output grid: what a user would otherwise
write."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.bench.timing import best_interleaved


def hand_written_toe_pivot(params: Parameters, times: np.ndarray) -> dict[str, np.ndarray]:
    """The toe-pivot paper reading written out by hand: states q (tendon), p (plate momentum).

    omega = p / J; the muscle's parallel spring in series with the tendon under F(t) gives
    dq/dt = (F'(t) - k_m (l2 - l1) omega) / (g'(q) + k_m); the plate with the body tied to it
    (v_body = l1 omega) gives dp/dt = J (T (l2 - l1) - W l1) / (J + m l1^2), T = g(q).
    """
    from scipy.integrate import solve_ivp

    from mtc_mujoco.core.tendon_law import tendon_law

    law = tendon_law(params)
    l1, l2 = params.toe_to_ankle_m, params.toe_to_heel_m
    inertia, k_m = params.force_plate_inertia_kg_m2, params.muscle_stiffness_N_per_m
    weight, mass = params.body_weight_N, params.body_mass_kg
    plate = inertia / (inertia + mass * l1 * l1)

    def rates(t: float, x: np.ndarray) -> np.ndarray:
        q, p = x
        omega = p / inertia
        force = law.force(q)
        dq = (params.muscle_force_rate_N_per_s(t) - k_m * (l2 - l1) * omega) / (
            law.stiffness(q) + k_m
        )
        return np.array([dq, plate * (force * (l2 - l1) - weight * l1)], dtype=float)

    sol = solve_ivp(
        rates,
        (0.0, float(times[-1])),
        [params.initial_elongation_m, 0.0],
        method="DOP853",
        t_eval=times,
        rtol=1e-10,
        atol=1e-12,
    )
    q, p = sol.y
    force = law.force(q)
    omega = p / inertia
    speed = (params.muscle_force_rate_N_per_s(sol.t) - k_m * (l2 - l1) * omega) / (
        law.stiffness(q) + k_m
    )
    return {
        "time_s": sol.t,
        "tendon_force_N": force,
        "tendon_elongation_m": q,
        "tendon_velocity_m_per_s": speed,
        "tendon_power_W": force * speed,
    }


def bond_graph_figures(repeats: int) -> dict[str, Any]:
    """(e)'s figures: the first and the best later CPU times of the bond graph's paper and free
    runs, the hand-written solve against it (time and agreement), in ``repeats`` best-of runs."""
    from mtc_mujoco.bondgraph import codegen
    from mtc_mujoco.engines.graphs import paper_graphs
    params = Parameters()
    codegen.clear_cache()
    start = time.process_time()
    graph = simulate("paper", "bondgraph")  # derives and generates the code (first run)
    first_s = time.process_time() - start
    times = graph.timeseries["time_s"]
    hand = hand_written_toe_pivot(params, times)
    agreement = {
        c: float(
            np.max(np.abs(hand[c] - graph.timeseries[c])) / np.max(np.abs(graph.timeseries[c]))
        )
        for c in ("tendon_force_N", "tendon_elongation_m", "tendon_velocity_m_per_s")
    }
    start = time.process_time()
    simulate("free", "bondgraph")  # the free graph's derivation and code
    free_first_s = time.process_time() - start

    compiled_s, hand_s, solve_s = best_interleaved(
        repeats,
        lambda: simulate("paper", "bondgraph"),
        lambda: hand_written_toe_pivot(params, times),
        lambda: paper_graphs.solve(params, times, "toe"),
    )
    return {
        "samples": len(times),
        "bondgraph_first_s": first_s,
        "bondgraph_s": compiled_s,
        "bondgraph_solve_s": solve_s,
        "bondgraph_numeric_s": best_interleaved(
            1, lambda: paper_graphs.solve(params, times, "toe", compiled=False)
        )[0],
        "hand_s": hand_s,
        "agreement": agreement,
        "free_first_s": free_first_s,
        "free_s": best_interleaved(3, lambda: simulate("free", "bondgraph"))[0],
    }
