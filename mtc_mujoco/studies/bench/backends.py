"""Steps per second and variants per second of one MuJoCo sweep on every backend available here.

Backends: C MuJoCo (`mujoco.rollout` on all CPU cores, one compiled model per variant) and MuJoCo
Warp on each warp device ("cpu", "cuda:N"; with the `warp` extra installed). Every backend runs
the same variants of the paper scenario and produces the same rows (summaries by the same
`engines.warp.batch.summary_row`); the figures are

* variants/s and steps/s end to end: compile the variants, step them, measure them;
* steps/s of the stepping alone (C: the rollout call; warp: the captured-graph replays).

Warp's first call in a process (kernel load, or the one-time compile into the kernel cache, ~50 s
on a 2-core CPU) is taken outside the timing by a one-variant warm-up, and reported beside it.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import IO

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, MissingDependency
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.core.takeoff import Takeoff
from mtc_mujoco.engines.registry import make_plan, plan_variant

QUICK_VARIANTS, VARIANTS = 64, 256  # the bench's backend sweep, quick and full


def backend_bench_count(quick: bool) -> int:
    """Variants of the bench's backend sweep (`BenchOptions.quick`: fewer)."""
    return QUICK_VARIANTS if quick else VARIANTS


@dataclass(frozen=True, kw_only=True)
class BackendSpeed:
    """One backend's figures for a sweep of `variants` runs of `steps` steps in all: wall time
    [s] (compile, step, measure), stepping alone [s], warp's first call in the process (kernel
    load or compile, untimed) [s], and the rows (a summary or an error each)."""

    backend: str
    variants: int
    steps: int
    wall_s: float
    step_s: float
    warmup_s: float = 0.0
    rows: tuple[BatchRow, ...] = ()

    @property
    def variants_per_s(self) -> float:
        """Variants per second of wall time (compile, step and measure)."""
        return self.variants / self.wall_s

    @property
    def steps_per_s(self) -> float:
        """Steps per second of wall time (compile, step and measure)."""
        return self.steps / self.wall_s

    @property
    def stepping_steps_per_s(self) -> float:
        """Steps per second of stepping alone."""
        return self.steps / self.step_s


def bench_variants(count: int, seed: int = 0) -> list[Parameters]:
    """`count` distinct paper variants: body mass 30-60 kg, the quadratic tendon stiffness within
    +-20 % of the calibration, Eq. 1 amplitude 1000-1300 N (all on the default 0.8 ms step)."""
    rng = np.random.default_rng(seed)
    base = Parameters()
    k2 = base.tendon_quadratic_stiffness_N_per_m2
    return [base] + [
        base.replace(
            body_mass_kg=float(rng.uniform(30.0, 60.0)),
            tendon_quadratic_stiffness_N_per_m2=float(k2 * rng.uniform(0.8, 1.2)),
            force_amplitude_N=float(rng.uniform(1000.0, 1300.0)),
        )
        for _ in range(count - 1)
    ]


def available_backends() -> list[str]:
    """ "mujoco-c" and, with the warp extra, "warp:cpu" and "warp:cuda:N" for each GPU."""
    names = ["mujoco-c"]
    try:
        from mtc_mujoco.engines.warp.support import warp_devices

        names += [f"warp:{device}" for device in warp_devices()]
    except MissingDependency:  # the extra is not installed
        pass
    return names


def bench_plans(variants: list[Parameters]) -> list[RunPlan]:
    """Each variant's MuJoCo paper plan (its own default step)."""
    base = make_plan("paper", "mujoco")
    return [plan_variant(base, p) for p in variants]


def _run_c(variants: list[Parameters], threads: int) -> BackendSpeed:
    """C MuJoCo: build each variant's model, one `mujoco.rollout` over all of them on
    `threads`, each measured by the engine's own functions."""
    from mujoco import rollout

    from mtc_mujoco.engines.mujoco.quiet import mujoco
    from mtc_mujoco.engines.warp.batch import WarpWorld, summary_row

    start = time.perf_counter()
    worlds = [WarpWorld.of(plan) for plan in bench_plans(variants)]
    if len({len(w.times) for w in worlds}) != 1:
        raise ArgumentError("the bench's variants must share one time grid (the default step)")
    datas = [mujoco.MjData(worlds[0].model) for _ in range(threads)]
    initial = np.stack([w.state for w in worlds])
    controls = np.stack([w.controls for w in worlds])
    with rollout.Rollout(nthread=threads if threads > 1 else 0) as runner:
        step_start = time.perf_counter()
        _, sensordata = runner.rollout([w.model for w in worlds], datas, initial, controls)
        step_s = time.perf_counter() - step_start
    none = Takeoff(float("nan"), "none")
    rows = [summary_row(w, sensordata[i], none) for i, w in enumerate(worlds)]
    wall_s = time.perf_counter() - start
    steps = sum(len(w.times) for w in worlds)
    return BackendSpeed(backend=f"mujoco-c ({threads} threads)", variants=len(variants),
                        steps=steps, wall_s=wall_s, step_s=step_s, rows=tuple(rows))


def _run_warp(variants: list[Parameters], device: str) -> BackendSpeed:
    """MuJoCo Warp: the variants as one batch on `device`, after a one-variant warm-up."""
    from mtc_mujoco.engines.warp.batch import run_warp_batch

    start = time.perf_counter()
    run_warp_batch(bench_plans([Parameters(body_mass_kg=41.0)]), device=device)
    warmup_s = time.perf_counter() - start
    timings: dict[str, float] = {}
    plans = bench_plans(variants)
    start = time.perf_counter()
    rows = run_warp_batch(plans, device=device, timings=timings)
    wall_s = time.perf_counter() - start
    steps = sum(p.samples for p in plans)
    return BackendSpeed(backend=f"warp {device}", variants=len(variants), steps=steps,
                        wall_s=wall_s, step_s=timings["step_s"], warmup_s=warmup_s,
                        rows=tuple(rows))


def measure_backends(
    variants: list[Parameters], backends: list[str] | None = None, threads: int | None = None
) -> list[BackendSpeed]:
    """Run the same paper-scenario variants on each backend (default: all available here)."""
    backends = backends or available_backends()
    out = []
    for name in backends:
        if name == "mujoco-c":
            out.append(_run_c(variants, threads or os.cpu_count() or 1))
        elif name.startswith("warp:"):
            out.append(_run_warp(variants, name.removeprefix("warp:")))
        else:
            raise ArgumentError(
                f"unknown backend {name!r}; choose from {', '.join(available_backends())}"
            )
    return out


def largest_peak_difference(results: Sequence[BackendSpeed],
                            key: str = "tendon_force_peak_N") -> float:
    """Largest relative difference of a summary value between the first backend and the others."""
    ref = results[0].rows
    worst = 0.0
    for other in results[1:]:
        for a, b in zip(ref, other.rows, strict=True):
            if a.summary is not None and b.summary is not None:
                worst = max(worst, abs(b.summary[key] - a.summary[key]) / abs(a.summary[key]))
    return worst


def format_backend_table(results: Sequence[BackendSpeed]) -> str:
    """The figures as a text table, one line per backend."""
    lines = [
        f"{'backend':<26} {'variants':>8} {'variants/s':>11} {'steps/s':>11} "
        f"{'stepping steps/s':>17} {'first call s':>13}"
    ]
    for r in results:
        lines.append(
            f"{r.backend:<26} {r.variants:>8} {r.variants_per_s:>11,.0f} {r.steps_per_s:>11,.0f} "
            f"{r.stepping_steps_per_s:>17,.0f} {r.warmup_s:>13.1f}"
        )
    if len(results) > 1:
        lines.append(
            f"largest tendon-force-peak difference from {results[0].backend}: "
            f"{largest_peak_difference(results):.1e} relative (warp computes in float32)"
        )
    return "\n".join(lines)


def print_backend_bench(count: int = VARIANTS, backends: list[str] | None = None,
                        stream: IO[str] | None = None) -> list[BackendSpeed]:
    """Measure `count` variants on every available backend and print the table (for `bench`)."""
    results = measure_backends(bench_variants(count), backends)
    print(format_backend_table(results), file=stream or sys.stdout)
    return results
