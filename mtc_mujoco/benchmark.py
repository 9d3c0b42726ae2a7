"""Speed of the MuJoCo paper run against MuJoCo's bare stepping of the same model, one process."""

from __future__ import annotations

import time

import mujoco
import numpy as np
from mujoco import rollout

from mtc_mujoco.controller import control_sequence
from mtc_mujoco.mujoco_model import build_model
from mtc_mujoco.parameters import Parameters
from mtc_mujoco.simulate import simulate


def _best_of(repeats: int, fn) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def run_bench(repeats: int = 5) -> dict:
    params = Parameters()
    result = simulate("paper", "mujoco")
    steps = len(result.timeseries["time_s"])
    model = build_model("paper", params=params, timestep_s=result.summary["timestep_s"])
    data = mujoco.MjData(model)
    controls = control_sequence(params, result.timeseries["time_s"])

    def bare_mj_step():
        mujoco.mj_resetDataKeyframe(model, data, 0)
        for k in range(steps):
            data.ctrl[0] = controls[k, 0]
            mujoco.mj_step(model, data)

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    mujoco.mj_resetDataKeyframe(model, data, 0)
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)

    def bare_rollout():
        rollout.rollout(model, data, state[None], controls[None])

    full = _best_of(repeats, lambda: simulate("paper", "mujoco"))
    loop = _best_of(repeats, bare_mj_step)
    roll = _best_of(repeats, bare_rollout)
    return {"steps": steps, "full_run_s": full, "mj_step_loop_s": loop, "rollout_s": roll}


def format_bench(b: dict) -> str:
    return "\n".join(
        [
            f"paper scenario, {b['steps']} steps (best of several runs, one process)",
            f"  mtc_mujoco simulate (build, rollout, measure): {b['full_run_s'] * 1e3:8.2f} ms",
            f"  bare mujoco.rollout, same model and controls:  {b['rollout_s'] * 1e3:8.2f} ms",
            f"  bare Python loop of mj_step:                   {b['mj_step_loop_s'] * 1e3:8.2f} ms",
            f"  ratio full run / bare rollout: {b['full_run_s'] / b['rollout_s']:.2f}",
            f"  ratio full run / mj_step loop: {b['full_run_s'] / b['mj_step_loop_s']:.2f}",
        ]
    )
