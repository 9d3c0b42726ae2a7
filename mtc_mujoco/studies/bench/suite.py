"""Speed figures, each a ratio of two timings taken in one process (best of several runs).

(a) one MuJoCo paper run (`simulate("paper", "mujoco")`: plan, write the model, roll out, measure,
    summarise, check) against bare `mujoco.mj_step(model, data, nstep=N)` of the same model and
    steps, best CPU times of the two alternating; target <= 1.2x.
(b) sweeps of thousands of variants, everything included, in steps/s against cores x the
    single-thread bare `mj_step` rate of the same variants' models (each stepped from its
    keyframe, again and again for 1 s); targets >= 0.8x (paper), >= 0.7x (free). The paper
    sweep is 10,000 variants (20 x 20 x 25 grid of body mass, heel lever, force amplitude;
    1,000 with --quick) all in from the command line: `python -m mtc_mujoco sweep` in a
    process of its own, timed from its start to its exit (the interpreter and imports, the
    plans, the workers, stepping, measurement, database and CSV); the free sweep runs through
    `run_sweep` in this process. Beside each, the bare rate of as many processes at once as
    the sweep has workers, measured right after it: what the cores delivered at the time.
(c) the 10,000 paper variants of (b), wall time; target <= 20 s on the 2-core reference
    machine.
(d) a Sobol' analysis of 6 parameters with N = 512 (7,168 runs) of the paper scenario through
    `run_sensitivity`, wall time; target <= 30 s.
(e) the bond-graph engine's paper run against a hand-written `scipy.integrate.solve_ivp` of the
    same state equations (toe-pivot paper reading, states q_tendon and p_plate), same method,
    tolerances and output grid: what a user would otherwise write.
The machine's load average is printed beside the figures: other work on it slows the timings.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mtc_mujoco.core import progress
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.run_options import DEFAULT_SAMPLE_S
from mtc_mujoco.core.validation import check_count
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.bench.bond_graph import bond_graph_figures
from mtc_mujoco.studies.bench.options import BenchOptions
from mtc_mujoco.studies.bench.timing import best_interleaved

if TYPE_CHECKING:
    from mtc_mujoco.studies.sweep.grid import GridSpec

Figures = dict[str, Any]  # one measurement's figures, by name

FULL_RUN_TARGET = 1.2  # (a) at most
SWEEP_TARGETS = {"paper": 0.8, "free": 0.7}  # (b) at least
GRID_TARGET_S = 20.0  # (c) at most
SOBOL_TARGET_S = 30.0  # (d) at most
BONDGRAPH_TARGET = 3.0  # (e) at most
# The most best-of repeats (the single runs are timed ten times as often): the bench has no
# estimate of its own, and a best of more only lengthens it
MAX_REPEATS = 100
GRID_10K = ("body_mass_kg=30:60:20", "toe_to_heel_m=0.18:0.24:20", "force_amplitude_N=800:1300:25")
GRID_1K = ("body_mass_kg=30:60:10", "toe_to_heel_m=0.18:0.24:10", "force_amplitude_N=800:1300:10")
SOBOL_RANGES = (
    ("body_mass_kg", 30.0, 60.0),
    ("toe_to_heel_m", 0.18, 0.24),
    ("toe_to_ankle_m", 0.13, 0.16),
    ("force_amplitude_N", 800.0, 1300.0),
    ("force_frequency_rad_per_s", 4.5, 6.5),
    ("tendon_quadratic_stiffness_N_per_m2", 3.0e6, 5.0e6),
)


# --------------------------------------------------------------------------------------------
# (a) one paper run against bare stepping
# --------------------------------------------------------------------------------------------
def _single_run(repeats: int) -> Figures:
    from mtc_mujoco.engines.mujoco.variants import variant_model

    result = simulate("paper", "mujoco")
    steps = len(result.timeseries["time_s"])
    if result.plan is None:  # simulate's Result holds the plan that made it
        raise RunFailure("the bench's paper run has no plan")
    model = variant_model(result.plan)
    data = mujoco.MjData(model)

    def bare() -> None:
        mujoco.mj_resetDataKeyframe(model, data, 0)
        mujoco.mj_step(model, data, nstep=steps)

    # ~1-4 ms each: the best CPU time of many, the two alternating, so that other work on a
    # shared machine falls on neither
    full, stepping = best_interleaved(max(repeats, 20) * 10, lambda: simulate("paper", "mujoco"),
                                       bare)
    return {
        "steps": steps,
        "timestep_s": result.summary["timestep_s"],
        "full_run_s": full,
        "mj_step_s": stepping,
    }


# --------------------------------------------------------------------------------------------
# (b, c) sweeps: the paper one all in from the command line, the free one through run_sweep
# --------------------------------------------------------------------------------------------
def _sweep(scenario: str, specs_text: Sequence[str], threads: int, folder: Path) -> Figures:
    """A sweep through `run_sweep` in this process, and its figures (`_sweep_figures`)."""
    from mtc_mujoco.studies.sweep.run import expand_grid, parse_param_spec, run_sweep

    specs = [parse_param_spec(t) for t in specs_text]
    out = folder / f"{scenario}_{len(expand_grid(specs))}"
    start = time.perf_counter()
    run_sweep(scenario, "mujoco", specs, out, threads=threads, plots=None)
    return _sweep_figures(scenario, specs, out, time.perf_counter() - start, threads)


def _command_line_sweep(specs_text: Sequence[str], threads: int, folder: Path) -> Figures:
    """The paper sweep all in from the command line: ``python -m mtc_mujoco sweep`` in a
    process of its own, timed from its start to its exit; its figures (`_sweep_figures`)."""
    from mtc_mujoco.studies.sweep.run import expand_grid, parse_param_spec

    specs = [parse_param_spec(t) for t in specs_text]
    out = folder / f"command_line_{len(expand_grid(specs))}"
    command = [sys.executable, "-m", "mtc_mujoco", "--quiet", "sweep", "--engine", "mujoco",
               "--scenario", "paper", *(a for t in specs_text for a in ("--grid", t)),
               "--threads", str(threads), "--out", str(out)]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        lines = (done.stderr or done.stdout).strip().splitlines() or ["no output"]
        raise RunFailure(f"bench: the command-line sweep failed ({lines[-1]})")
    return {**_sweep_figures("paper", specs, out, wall, threads), "command_line": True}


def _sweep_figures(scenario: str, specs: Sequence[GridSpec], out: Path, wall: float,
                   threads: int) -> Figures:
    """A finished sweep's figures: its variants, failures, wall time and steps, and the bare
    stepping rates of a sample of the same variants' models (one thread; all workers)."""
    from mtc_mujoco.engines.mujoco.variants import variant_model
    from mtc_mujoco.engines.registry import make_plan, plan_variant
    from mtc_mujoco.studies.sweep.run import (
        CSV_NAME,
        expand_grid,
        read_sweep_csv,
        variant_parameters,
    )

    rows = read_sweep_csv(out / CSV_NAME)
    # Steps each variant took: the sensors are read before each step, one sample per step, and
    # a free run's series ends at its take-off (duration_s is its contact time).
    steps = [int(round(r["duration_s"] / r["timestep_s"])) + 1 for r in rows]
    # The bare rate on a sample of the same variants (every 50th), single thread.
    grid = expand_grid(specs)
    params = variant_parameters(grid)
    pick = list(range(0, len(rows), max(1, len(rows) // 64)))
    base = make_plan(scenario, "mujoco")
    models = [variant_model(plan_variant(base, params[i])) for i in pick]
    picked_steps = [steps[i] for i in pick]
    return {
        "variants": len(rows),
        "failed": sum(bool(r.get("error")) for r in rows),
        "wall_s": wall,
        "steps": sum(steps),
        "bare_rate": _bare_single_rate(models, picked_steps),
        "bare_all_cores_rate": _bare_all_cores_rate(models, picked_steps, threads),
        "threads": threads,
    }


# (models, steps) for the bare-stepping worker processes (forked)
_BARE_WORK: tuple[list[Any], list[int]] | tuple[()] = ()


def _bare_share(args: tuple[int, int, float]) -> float:
    """One process's bare stepping rate [steps/s]: its share of the models, stepped from their
    keyframes again and again for `seconds`."""
    share, workers, seconds = args
    models, steps = _BARE_WORK or ([], [])
    mine = [(models[i], steps[i], mujoco.MjData(models[i]))
            for i in range(share, len(models), workers)]
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for model, n, data in mine:
            mujoco.mj_resetDataKeyframe(model, data, 0)
            mujoco.mj_step(model, data, nstep=n)
            done += n
    return done / (time.perf_counter() - start)


def _bare_single_rate(models: list[Any], steps: list[int], seconds: float = 1.0) -> float:
    """Single-thread bare stepping [steps/s]: `_bare_share`'s loop in this process."""
    global _BARE_WORK
    _BARE_WORK = (models, steps)
    try:
        return _bare_share((0, 1, seconds))
    finally:
        _BARE_WORK = ()


def _bare_all_cores_rate(models: list[Any], steps: list[int], workers: int,
                         seconds: float = 1.0) -> float:
    """What the cores deliver right now: the same models stepped bare in `workers` processes at
    once for `seconds` (as the sweep's worker processes do), in steps/s summed. On an idle
    machine with independent cores this is about workers x the single-thread rate; below
    that, the cores are shared with other work or do not scale (a virtual machine's)."""
    import multiprocessing

    global _BARE_WORK
    _BARE_WORK = (models, steps)
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    try:
        with multiprocessing.get_context(method).Pool(workers) as pool:
            return sum(pool.map(_bare_share, [(k, workers, seconds) for k in range(workers)]))
    finally:
        _BARE_WORK = ()


# --------------------------------------------------------------------------------------------
# (d) Sobol' through run_sensitivity
# --------------------------------------------------------------------------------------------
def _sobol(threads: int, folder: Path, samples: int = 512) -> Figures:
    from mtc_mujoco.studies.sensitivity.analysis import SensitivityOptions, run_sensitivity

    options = SensitivityOptions(method="sobol", samples=samples,
                                 outputs=("tendon_force_peak_N",), threads=threads)
    start = time.perf_counter()
    report = run_sensitivity("paper", "mujoco", ranges=SOBOL_RANGES, out=folder / "sobol",
                             options=options, progress=False)
    return {"runs": report.runs, "wall_s": time.perf_counter() - start}


def run_bench(options: BenchOptions | None = None, /, **fields: Any) -> Figures:
    """Every figure of ``options`` (a `BenchOptions`, or its fields as keywords): `repeats`
    best-of runs for the single runs (the bond graph at most 2); `quick` shrinks the sweeps
    (1,000 paper and 200 free variants, Sobol' N = 64), so that (c), the 10,000 grid, is
    skipped."""
    chosen = BenchOptions.make(options, **fields)
    check_count("repeats", chosen.repeats, 1, MAX_REPEATS,
                "a best of more only lengthens the bench")
    if chosen.threads is not None:
        from mtc_mujoco.studies.sweep.workers import check_workers

        check_workers("threads", chosen.threads)
    threads, quick = chosen.threads or os.cpu_count() or 1, chosen.quick
    bench: Figures = {"load_before": os.getloadavg(), "cores": os.cpu_count(), "quick": quick}
    with progress.stage("(a) one MuJoCo run against bare mj_step"):
        bench["single"] = _single_run(chosen.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        free = ("body_mass_kg=30:60:20", "force_amplitude_N=800:1300:" + ("10" if quick else "100"))
        with progress.stage("(b) the paper and free sweeps"):
            bench["sweep_paper"] = _command_line_sweep(GRID_1K if quick else GRID_10K, threads,
                                                       folder)
            bench["sweep_free"] = _sweep("free", free, threads, folder)
        if not quick:
            bench["grid_10k"] = bench["sweep_paper"]  # (c): the same run's wall time
        with progress.stage("(d) Sobol' sensitivity"):
            bench["sobol"] = _sobol(threads, folder, 64 if quick else 512)
    with progress.stage("(e) the bond graph against hand-written code"):
        bench["bond"] = bond_graph_figures(max(4 * chosen.repeats, 20))
    bench["load_after"] = os.getloadavg()
    return bench


def _load(b: Sequence[float]) -> str:
    return " / ".join(f"{v:.2f}" for v in b)


def format_bench(b: Figures) -> str:
    """The bench figures as printable text: ratios within one process, with the machine's load."""
    lines = _single_lines(b)
    for key, label in (("sweep_paper", "paper"), ("sweep_free", "free")):
        lines += _sweep_lines(b[key], label)
    lines.append(_grid_line(b))
    lines.append(_sobol_line(b))
    lines += _bond_lines(b)
    return "\n".join(lines)


def _single_lines(b: Figures) -> list[str]:
    """(a) the machine's load, and one paper run [ms] against bare mj_step."""
    s = b["single"]
    ratio = s["full_run_s"] / s["mj_step_s"]
    return [
        f"machine: {b['cores']} cores; load average (1, 5, 15 min) before {_load(b['load_before'])}"
        f", after {_load(b['load_after'])} (above {b['cores']}: other work shared the cores)",
        f"(a) one paper run, {s['steps']} steps at {s['timestep_s'] * 1e3:g} ms (best CPU times, "
        "the two alternating)",
        f"  simulate('paper', 'mujoco'):           {s['full_run_s'] * 1e3:8.3f} ms",
        f"  bare mj_step(m, d, nstep={s['steps']}):       {s['mj_step_s'] * 1e3:8.3f} ms",
        f"  ratio {ratio:.3f} (target <= {FULL_RUN_TARGET}): "
        + ("met" if ratio <= FULL_RUN_TARGET else
           f"MISSED by {ratio / FULL_RUN_TARGET - 1:.1%}: the run adds "
           f"{(s['full_run_s'] - s['mj_step_s']) * 1e3:.3f} ms (the vectorised summary, the time "
           "series, the summary dict; the model, start and controls are kept per parameters)"),
    ]


def _sweep_lines(w: Figures, label: str) -> list[str]:
    """(b) one scenario's sweep [steps/s] against bare single-thread and all-thread mj_step."""
    rate = w["steps"] / w["wall_s"]
    target = SWEEP_TARGETS[label]
    r = rate / (w["threads"] * w["bare_rate"])
    now = w["bare_all_cores_rate"]
    how = ("all in from the command line (process start to exit)" if w.get("command_line")
           else "run_sweep in this process, CSV included")
    return [
        f"(b) {label} sweep, {w['variants']:,} variants ({w['failed']} failed), "
        f"{w['threads']} workers, {how}: {w['wall_s']:.2f} s",
        f"  sweep {rate:12,.0f} steps/s; bare single-thread mj_step {w['bare_rate']:12,.0f}"
        " steps/s (same variants' models)",
        f"  ratio sweep / ({w['threads']} x bare) {r:.3f} (target >= {target}): "
        + ("met" if r >= target else
           f"MISSED by {1 - r / target:.1%}; bare stepping in {w['threads']} processes at once "
           f"reached {now / (w['threads'] * w['bare_rate']):.2f} of {w['threads']} x "
           "single-thread at the time"),
        f"  bare mj_step in {w['threads']} processes at once, measured now: {now:12,.0f} "
        f"steps/s ({now / w['bare_rate']:.2f} x single-thread); sweep / that "
        f"{rate / now:.2f}",
    ]


def _grid_line(b: Figures) -> str:
    """(c) the 10,000-variant grid's wall time [s] against its target (or: skipped)."""
    if "grid_10k" not in b:
        return "(c) 10,000 paper variants: skipped (--quick)"
    g = b["grid_10k"]
    return (
        f"(c) 10,000 paper variants (sweep {' '.join('--grid ' + t for t in GRID_10K)}): "
        f"{g['wall_s']:.1f} s wall, {g['steps'] / g['variants']:.0f} steps a variant "
        f"(target <= {GRID_TARGET_S:g} s): "
        + ("met" if g["wall_s"] <= GRID_TARGET_S else
           f"MISSED by {g['wall_s'] / GRID_TARGET_S - 1:.1%}; bare stepping alone needs "
           f"{g['steps'] / g['bare_rate'] / g['threads']:.1f} s on {g['threads']} cores")
    )


def _sobol_line(b: Figures) -> str:
    """(d) the Sobol' study's wall time [s] against its target."""
    so = b["sobol"]
    return (
        f"(d) Sobol' of 6 parameters, {so['runs']:,} runs (paper, MuJoCo): {so['wall_s']:.1f} s "
        + (f"(target <= {SOBOL_TARGET_S:g} s for 7,168 runs): "
           + ("met" if so["wall_s"] <= SOBOL_TARGET_S else
              f"MISSED by {so['wall_s'] / SOBOL_TARGET_S - 1:.1%}")
           if so["runs"] == 7168 else "(--quick; the target is for N = 512)")
    )


def _bond_lines(b: Figures) -> list[str]:
    """(e) the compiled bond graph's paper run [ms] against hand-written solve_ivp code."""
    bd = b["bond"]
    bg = bd["bondgraph_s"] / bd["hand_s"]
    agree = ", ".join(f"{k.split('_')[1]} {v:.1e}" for k, v in bd["agreement"].items())
    lines = [
        f"(e) bond-graph paper run, {bd['samples']} samples at {DEFAULT_SAMPLE_S:g} s "
        "(compiled: symbolic state equations, generated code; CPU times, best of "
        "alternating runs)",
        f"  simulate('paper', 'bondgraph'):                {bd['bondgraph_s'] * 1e3:9.2f} ms",
        f"  of which paper_graphs.solve (build, compile from the cache, solve_ivp, outputs): "
        f"{bd['bondgraph_solve_s'] * 1e3:.2f} ms",
        f"  hand-written solve_ivp (q_tendon, p_plate):    {bd['hand_s'] * 1e3:9.2f} ms",
        f"  ratio bond graph / hand-written: {bg:.2f} (target <= {BONDGRAPH_TARGET:g})",
        f"  first run (derivation and code generation):    "
        f"{bd['bondgraph_first_s'] * 1e3:9.1f} ms",
        f"  numeric engine (compiled=False), one solve:    "
        f"{bd['bondgraph_numeric_s'] * 1e3:9.1f} ms "
        f"({bd['bondgraph_numeric_s'] / bd['bondgraph_solve_s']:.0f}x the compiled solve)",
        f"  largest deviation from the hand-written, of the peak: {agree}",
        f"  free graph to take-off, simulate('free', 'bondgraph'): {bd['free_s'] * 1e3:.0f} ms "
        f"(first run, with its derivation: {bd['free_first_s'] * 1e3:.0f} ms)",
    ]
    if bg > BONDGRAPH_TARGET:
        lines.append(
            f"  missed by {bg / BONDGRAPH_TARGET - 1:.0%}: the run adds "
            f"{(bd['bondgraph_s'] - bd['hand_s']) * 1e3:.2f} ms to the hand-written solve"
        )
    return lines
