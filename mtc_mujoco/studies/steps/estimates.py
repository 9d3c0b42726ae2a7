"""Whole-command time estimates of the studies that can run long, made before any work.

Each is the sum of the command's own runs, each at its own samples times its engine's cost per
sample (`core.run_options.SECONDS_PER_SAMPLE`), and is checked against one limit per command
(`check_command_time`: above half an hour, or half the memory, only with ``--allow-long``).
The sweep and the sensitivity study estimate their variants' plans
(`registry.estimate_plans_s`); the step studies below.
"""

from __future__ import annotations

from collections.abc import Sequence

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.run_options import BYTES_PER_SAMPLE, check_command_time, estimate_run_s

# MuJoCo's cost per step relative to Euler's, measured on the paper model with the 0.05 kg bead
# (1,000 mj_step at 0.5 ms, best of 7, on a 2-core machine: euler 4.6 ms, implicitfast 1.09 x,
# rk4 3.43 x: RK4 evaluates the dynamics four times a step), rounded up so the estimate stays
# an upper bound.
INTEGRATOR_COST = {"euler": 1.0, "implicitfast": 1.2, "rk4": 3.6}
# One rendered frame, bare or through the clip pipeline, per backend: 0.12-0.17 s at 640x480 on a
# shared 2-core machine without a GPU (EGL and OSMesa alike), kept a little above.
RENDER_FRAME_S = 0.2
# Starting one backend's process and model (imports, context, the paper run).
RENDER_START_S = 5.0


# MuJoCo's cost per sample of a run on its own (`simulate`, as the step studies run them)
# against one in a batch (`mujoco.rollout`, what SECONDS_PER_SAMPLE states), measured in one
# process on the paper model (285,600 samples alone, 10 runs of 28,561 in a batch): 1.27 and
# 1.38 times, rounded up so the estimate stays an upper bound.
SINGLE_RUN_COST = 1.4


def _single_mujoco_s(params: Parameters, step_s: float) -> float:
    """One MuJoCo paper run of the studies, at ``step_s``, on its own."""
    return SINGLE_RUN_COST * estimate_run_s("mujoco", "paper", params.half_period_s, step_s)


def study_memory_bytes(params: Parameters, timesteps: Sequence[float]) -> float:
    """The step studies' peak memory: the reference run and the finest step's run, held at
    once (the rows keep numbers only)."""
    from mtc_mujoco.studies.steps.timestep import REFERENCE_SAMPLE_S

    samples = params.half_period_s / REFERENCE_SAMPLE_S + params.half_period_s / min(timesteps)
    return (samples + 2) * BYTES_PER_SAMPLE


def _reference_s(params: Parameters, longest_step_s: float) -> float:
    """The bond-graph reference run of the step studies (`timestep_study.reference_run`)."""
    from mtc_mujoco.studies.steps.timestep import REFERENCE_SAMPLE_S

    duration = params.half_period_s + longest_step_s
    return estimate_run_s("bondgraph", "paper", duration, REFERENCE_SAMPLE_S)


def timestep_study_s(timesteps: Sequence[float]) -> tuple[float, int]:
    """(estimated seconds, runs) of `timestep_study.run_study`: the reference and one MuJoCo
    paper run per step."""
    from mtc_mujoco.studies.steps.timestep import STUDIED_BEAD, check_study_steps

    params = Parameters().replace(**STUDIED_BEAD)
    check_study_steps(timesteps, params.half_period_s)
    total = _reference_s(params, max(timesteps))
    total += sum(_single_mujoco_s(params, dt) for dt in timesteps)
    return total, 1 + len(timesteps)


def integrator_study_s(timesteps: Sequence[float], integrators: Sequence[str],
                       repeats: int) -> tuple[float, int]:
    """(estimated seconds, runs) of `integrator_study.run_integrator_study`: the reference, and
    per step and integrator one measured run and ``repeats`` timed ones."""
    from mtc_mujoco.studies.steps.integrator import STUDIED_BEAD_KG, check_study_counts
    from mtc_mujoco.studies.steps.timestep import check_study_steps

    params = Parameters(paper_junction_mass_kg=STUDIED_BEAD_KG)
    check_study_steps(timesteps, params.half_period_s)
    check_study_counts(integrators, repeats)
    total = _reference_s(params, max(timesteps))
    runs = 1
    for dt in timesteps:
        one = _single_mujoco_s(params, dt)
        for name in integrators:
            total += (1 + repeats) * one * INTEGRATOR_COST.get(name, max(INTEGRATOR_COST.values()))
            runs += 1 + repeats
    return total, runs


def render_bench_s(frames: int, repeats: int, backends: int) -> float:
    """Estimated seconds of `render-bench`: per backend its start, and each repeat's frames
    drawn bare and through the clip pipeline."""
    return backends * (RENDER_START_S + 2 * frames * repeats * RENDER_FRAME_S)


def check_study_time(estimate_s: float, runs: int, allow_long: bool, fewer: str,
                     memory_bytes: float = 0.0) -> str:
    """`check_command_time` for a study of ``runs`` runs."""
    return check_command_time(estimate_s, f"{runs} runs", allow_long, fewer, memory_bytes)
