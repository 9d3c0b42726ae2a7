"""`sweep --dask` and `sensitivity --dask`: the same batches as tasks on a real Dask cluster
give the local sweep's CSV byte for byte, and a worker killed mid-sweep loses and duplicates no
row. (The batch machinery itself is tested in test_distributed.py.)"""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from mtc_mujoco.studies.sensitivity import analysis as sensitivity
from mtc_mujoco.studies.sweep import run as sweep
from mtc_mujoco.studies.sweep.distributed import dask_client

# Free bond-graph variants: ~0.1-0.3 s each, long enough for a worker to be caught mid-batch.
SPECS = [("body_mass_kg", [35.0, 40.0, 45.0, 50.0, 55.0, 60.0])]


def _csv(folder) -> str:
    return (folder / sweep.CSV_NAME).read_text()


def _sweep(out, **options):
    return sweep.run_sweep(
        "free", "bondgraph", SPECS, out, threads=1, batch=1, plots=None, **options
    )


def test_sweep_on_a_local_cluster_writes_the_local_rows(tmp_path):
    _sweep(tmp_path / "local")
    report = _sweep(tmp_path / "dask", dask="local:2")
    assert report.ran == len(SPECS[0][1]) and report.failed == 0
    assert _csv(tmp_path / "dask") == _csv(tmp_path / "local")  # same rows, same order


def test_sensitivity_on_a_local_cluster_gives_the_local_table(tmp_path):
    ranges = [("force_amplitude_N", 800.0, 1300.0), ("body_mass_kg", 30.0, 60.0)]
    args = ("paper", "analytic", "morris", ranges, 4, ["tendon_force_peak_N"])
    sensitivity.run_sensitivity(*args, tmp_path / "local", progress=False)
    sensitivity.run_sensitivity(*args, tmp_path / "dask", progress=False, dask="local:2")
    for name in (sweep.CSV_NAME, "sensitivity.csv"):
        assert (tmp_path / "dask" / name).read_text() == (tmp_path / "local" / name).read_text()


def _kill_a_busy_worker(client, killed: dict) -> None:
    """SIGKILL a worker process while it executes a batch task."""

    def executing(dask_worker):
        return [str(ts.key) for ts in dask_worker.state.executing]

    pids = client.run(os.getpid)
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline:
        busy = [w for w, keys in client.run(executing).items() if keys]
        if busy:
            os.kill(pids[busy[0]], signal.SIGKILL)
            killed["pid"] = pids[busy[0]]
            return
        time.sleep(0.01)


@pytest.mark.slow  # a cluster started, a worker killed and replaced
def test_a_sweep_survives_a_killed_worker(tmp_path):
    _sweep(tmp_path / "local")
    with dask_client("local:2") as client:  # the test's own cluster, so it can kill a worker
        client.wait_for_workers(2)
        address = client.scheduler.address
        killed: dict = {}
        killer = threading.Thread(target=_kill_a_busy_worker, args=(client, killed))
        killer.start()
        try:
            report = _sweep(tmp_path / "dask", dask=address)
        finally:
            killer.join()
    assert killed, "no worker was seen executing a batch"
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)  # that worker is gone; its batch ran elsewhere
    assert report.failed == 0
    assert _csv(tmp_path / "dask") == _csv(tmp_path / "local")  # no lost, no duplicate row
