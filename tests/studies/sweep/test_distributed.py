"""Batches on a real dask.distributed LocalCluster: every batch's rows arrive once, a killed
worker's batch is rerun elsewhere, and the rows are those of a local run, bit for bit.

The batch function runs real MuJoCo paper runs through `simulate`, as a sweep's batch does."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import cloudpickle
import pytest

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.sweep.distributed import (
    DaskSpec,
    dask_client,
    map_batches,
    parse_dask_address,
)


def simulate_batch(variants: list[Parameters], engine: str = "mujoco") -> list[dict]:
    """A batch function: each variant's summary from `simulate`, as a sweep row holds it."""
    from mtc_mujoco.engines.simulate import simulate

    rows = []
    for params in variants:
        summary = simulate("paper", engine, params=params).summary
        summary.pop("parameters")
        rows.append(summary)
    return rows


# The workers cannot import this test module (tests/ is not a package), so dask sends its
# functions by value; the package's own functions go by reference as they would in a sweep.
cloudpickle.register_pickle_by_value(sys.modules[__name__])

BATCHES = [
    [Parameters(body_mass_kg=30.0 + 2.5 * b, junction_mass_kg=0.05 + 0.01 * v) for v in range(4)]
    for b in range(6)
]


@pytest.fixture(scope="module")
def client():
    with dask_client("local:2") as client:
        client.wait_for_workers(2)
        yield client


def _kill_a_worker_mid_batch(client, killed: dict) -> None:
    """SIGKILL the process of a worker while it executes a batch (polled on the workers)."""

    def executing(dask_worker):
        return [str(ts.key) for ts in dask_worker.state.executing]

    pids = client.run(os.getpid)
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline:
        busy = {w: keys for w, keys in client.run(executing).items() if keys}
        if busy:
            worker, keys = next(iter(busy.items()))
            os.kill(pids[worker], signal.SIGKILL)
            killed.update(worker=worker, pid=pids[worker], keys=keys)
            return
        time.sleep(0.01)


def test_killed_worker_batch_is_rerun_with_no_duplicate_and_no_loss(client):
    local = [simulate_batch(batch) for batch in BATCHES]
    arrived: list[tuple[int, list]] = []
    killed: dict = {}
    killer = threading.Thread(target=_kill_a_worker_mid_batch, args=(client, killed))
    killer.start()
    try:
        map_batches(client, simulate_batch, BATCHES, lambda i, rows: arrived.append((i, rows)))
    finally:
        killer.join()
    assert killed, "no worker was seen executing a batch"
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)  # the worker process is gone
    killed_batch = int(killed["keys"][0].split("-")[2])  # key mtc-batch-INDEX-TOKEN
    indices = [i for i, _ in arrived]
    assert sorted(indices) == list(range(len(BATCHES)))  # each batch exactly once
    assert killed_batch in indices
    for i, rows in arrived:
        assert rows == local[i]  # bit-identical to the local run, wherever it ran


def test_ordered_hands_batches_over_in_order(client):
    arrived = []
    map_batches(
        client,
        simulate_batch,
        BATCHES[:4],
        lambda i, rows: arrived.append(i),
        ordered=True,
        kwargs={"engine": "analytic"},
    )
    assert arrived == [0, 1, 2, 3]


def test_a_failing_batch_raises_its_own_error_in_the_client(client):
    with pytest.raises(ValueError, match="unknown engine 'warp'") as error:
        map_batches(client, simulate_batch, BATCHES[:2], lambda i, rows: None, args=("warp",))
    assert any("in batch" in note for note in error.value.__notes__)


@pytest.mark.parametrize(
    ("text", "spec"),
    [
        ("local:3", DaskSpec(None, 3)),
        ("local", DaskSpec(None, os.cpu_count())),
        ("tcp://10.0.0.5:8786", DaskSpec("tcp://10.0.0.5:8786")),
        ("scheduler-host:8786", DaskSpec("tcp://scheduler-host:8786")),
        ("tls://head.cluster.org:8786", DaskSpec("tls://head.cluster.org:8786")),
    ],
)
def test_parse_dask_address(text, spec):
    assert parse_dask_address(text) == spec


@pytest.mark.parametrize(
    "text", ["local:0", "local:x", "localhost", "tcp://host", "host:99999", "http://host:80", ""]
)
def test_bad_dask_address_is_refused_in_one_line(text):
    with pytest.raises(ValueError, match="^dask ") as error:  # the API's name; the CLI's --dask
        parse_dask_address(text)
    assert "\n" not in str(error.value)


def test_unreachable_scheduler_is_a_one_line_error():
    with pytest.raises(RuntimeError, match=r"^dask tcp://127\.0\.0\.1:9: no scheduler answered"):
        with dask_client("127.0.0.1:9", timeout_s=1.0):
            pass


def test_without_the_extra_the_message_names_it():
    code = (
        "import sys; sys.modules['distributed'] = None\n"  # as if dask were not installed
        "from mtc_mujoco.studies.sweep.distributed import dask_client\n"
        "try:\n    dask_client('local:1').__enter__()\nexcept RuntimeError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == (
        "dask needs dask.distributed, which is not installed; pip install 'mtc_mujoco[dask]'"
    )
