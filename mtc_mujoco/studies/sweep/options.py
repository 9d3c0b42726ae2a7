"""A sweep's options: where its variants run and what it plots, in one place with their defaults.

`WorkerOptions` (worker processes, batch size, a Dask cluster) are shared with every study that
runs on the sweep machinery (the sensitivity analysis); `SweepOptions` adds the plots. The
command line builds its options from these fields (`cli.grammar`), so this module imports
nothing heavy.
"""

from __future__ import annotations

from dataclasses import dataclass

from mtc_mujoco.core.options import Options, option

# Variants per batch: MuJoCo batches share one rollout call (256 paper variants are ~0.3 s of
# stepping, so a killed sweep loses little, and each batch costs one fsync); the bond graph
# appends every run (~1.5 s each).
DEFAULT_BATCH = {"mujoco": 256, "bondgraph": 1, "analytic": 16, "opensim": 1}
DEFAULT_PLOTS = ("tendon_force_peak_N", "tendon_elongation_peak_mm")


def _batch_doc() -> str:
    sizes = ", ".join(f"{n} for {engine}" for engine, n in DEFAULT_BATCH.items())
    return (f"variants per batch (default: up to {sizes}, fewer when needed to give each worker "
            "about 4 batches); each finished batch is written to the sweep's database in one "
            "transaction")


@dataclass(frozen=True, kw_only=True)
class WorkerOptions(Options):
    """Where the variants of a sweep run: worker processes, variants per batch, a cluster."""

    what = "sweep's options"

    threads: int | None = option(None, "worker processes (default: cores)")
    batch: int | None = option(None, _batch_doc())
    dask: str | None = option(
        None, "run the batches as tasks on a dask.distributed scheduler (tcp://host:port), or "
        "on a LocalCluster of N worker processes (pip install 'mtc_mujoco[dask]')",
        metavar="ADDRESS|local[:N]")


@dataclass(frozen=True, kw_only=True)
class SweepOptions(WorkerOptions):
    """A sweep's options: its workers (`WorkerOptions`) and the outputs it plots."""

    plots: tuple[str, ...] | None = option(
        DEFAULT_PLOTS, "outputs to plot against the swept fields (none: no plots)", flag="--plot",
        metavar="COLUMN")
