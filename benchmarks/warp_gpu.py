"""MuJoCo Warp on a GPU against C MuJoCo on all CPU cores: steps per second, paper scenario.

Run on a machine with a CUDA GPU, from the repository root, with the test (or warp) extra:

    .venv/bin/python benchmarks/warp_gpu.py --out warp_gpu.json

About 3 minutes with an empty kernel cache (compiling mujoco_warp's kernels for the GPU is most
of the first minute; later runs load them from the cache, $WARP_CACHE_PATH or
~/.cache/mtc_mujoco/warp). It measures, writing the JSON after each part:

1. C MuJoCo: one `mujoco.rollout` of --cpu-variants variants on all cores, --nstep steps each;
2. agreement: 64 variants, the whole 715-step window, on the GPU and in C: the largest relative
   difference of the tendon-force peak (float32 against float64);
3. throughput: nworld = 1024 ... 65536 worlds (tiled from 256 distinct variants: compiling 65536
   C models would take a minute by itself; every per-world array is still nworld long), --nstep
   steps after one warm-up step, as steps/s and as a multiple of the C figure; sizes stop early
   when --budget seconds would be passed;
4. one sweep end to end on both backends (`studies.bench.backends`): 1024 variants, variants/s.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "disable")  # nothing is drawn

import numpy as np  # noqa: E402

from mtc_mujoco.engines.warp import batch as wb  # noqa: E402
from mtc_mujoco.studies.bench import backends as bb  # noqa: E402


def c_rollout_steps_per_s(count: int, nstep: int) -> float:
    """Stepping rate of C MuJoCo on all cores: one rollout of `count` variants, `nstep` steps."""
    import mujoco
    from mujoco import rollout

    setups = [wb.WarpWorld.of(p) for p in bb.bench_plans(bb.bench_variants(count, seed=1))]
    threads = os.cpu_count() or 1
    datas = [mujoco.MjData(setups[0].model) for _ in range(threads)]
    initial = np.stack([s.state for s in setups])
    controls = np.stack([s.controls[:nstep] for s in setups])
    models = [s.model for s in setups]
    with rollout.Rollout(nthread=threads) as runner:
        runner.rollout(models, datas, initial, controls)  # warm-up: the thread pool
        start = time.perf_counter()
        runner.rollout(models, datas, initial, controls)
        return count * nstep / (time.perf_counter() - start)


def agreement(device: str) -> tuple[float, float]:
    """(largest tendon-force-peak difference, relative; seconds of the first run incl. compile)."""
    from mtc_mujoco.engines.simulate import simulate

    variants = bb.bench_variants(64, seed=2)
    start = time.perf_counter()
    rows = wb.run_warp_batch(bb.bench_plans(variants), device=device)
    first_s = time.perf_counter() - start
    worst = 0.0
    for params, row in zip(variants, rows, strict=True):
        c = simulate("paper", "mujoco", params=params).summary["tendon_force_peak_N"]
        worst = max(worst, abs(row.summary["tendon_force_peak_N"] - c) / c)
    return worst, first_s


def throughput(device: str, nworld: int, nstep: int) -> dict:
    """Steps/s of `nworld` worlds for `nstep` steps (one warm-up step first)."""
    distinct = bb.bench_variants(256, seed=3)
    setups = [wb.WarpWorld.of(p) for p in bb.bench_plans(distinct)]
    start = time.perf_counter()
    launch = wb.WarpLaunch(setups, np.arange(nworld) % len(setups), device)
    setup_s = time.perf_counter() - start
    launch.steps(1)  # captures the graph and replays it once
    start = time.perf_counter()
    launch.steps(nstep)
    run_s = time.perf_counter() - start
    finite = bool(np.all(np.isfinite(launch.d.qpos.numpy())))
    return {
        "steps_per_s": nworld * nstep / run_s,
        "run_s": run_s,
        "setup_s": setup_s,
        "finite": finite,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda:0")
    ap.add_argument("--sizes", default="1024,4096,16384,65536")
    ap.add_argument("--nstep", type=int, default=200)
    ap.add_argument("--cpu-variants", type=int, default=2048)
    ap.add_argument("--sweep-variants", type=int, default=1024)
    ap.add_argument("--budget", type=float, default=170.0, help="seconds for all parts")
    ap.add_argument("--out", default="warp_gpu.json")
    args = ap.parse_args()
    began = time.perf_counter()
    wb.check_device(args.device)
    res: dict = {
        "device": args.device,
        "cpu_count": os.cpu_count(),
        "nstep": args.nstep,
        "sizes": {},
    }

    def save():
        with open(args.out, "w") as handle:
            json.dump(res, handle, indent=1)

    res["c_rollout_steps_per_s"] = c = c_rollout_steps_per_s(args.cpu_variants, args.nstep)
    print(f"C MuJoCo rollout on {os.cpu_count()} threads: {c:,.0f} steps/s", flush=True)
    save()
    worst, first_s = agreement(args.device)
    res.update(worst_peak_force_rel_64=worst, first_run_incl_compile_s=first_s)
    print(
        f"64 worlds, 715 steps: worst tendon-force peak {worst:.1e} relative; first run "
        f"(kernel compile included) {first_s:.1f} s",
        flush=True,
    )
    save()
    last_s = 0.0
    for nworld in (int(s) for s in args.sizes.split(",")):
        left = args.budget - (time.perf_counter() - began)
        if left < max(20.0, 4.5 * last_s):
            print(f"nworld {nworld}: skipped, {left:.0f} s of the budget left", flush=True)
            break
        start = time.perf_counter()
        entry = throughput(args.device, nworld, args.nstep)
        last_s = time.perf_counter() - start
        entry["speedup_vs_c_all_cores"] = entry["steps_per_s"] / c
        res["sizes"][str(nworld)] = entry
        print(
            f"nworld {nworld}: {entry['steps_per_s']:,.0f} steps/s "
            f"({entry['speedup_vs_c_all_cores']:.1f}x C on all cores), setup "
            f"{entry['setup_s']:.1f} s, finite {entry['finite']}",
            flush=True,
        )
        save()
    if args.budget - (time.perf_counter() - began) > 30.0:
        results = bb.measure_backends(
            bb.bench_variants(args.sweep_variants), ["mujoco-c", f"warp:{args.device}"]
        )
        print(bb.format_backend_table(results), flush=True)
        res["sweep"] = [
            {
                "backend": r.backend,
                "variants": r.variants,
                "variants_per_s": r.variants_per_s,
                "steps_per_s": r.steps_per_s,
                "stepping_steps_per_s": r.stepping_steps_per_s,
            }
            for r in results
        ]
    res["total_s"] = time.perf_counter() - began
    save()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
