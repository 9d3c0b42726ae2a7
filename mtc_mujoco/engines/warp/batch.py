"""Many MuJoCo variants as one batched MuJoCo Warp run, on the CPU or a CUDA GPU.

`run_warp_batch(plans)` gives each plan's row in the form the C MuJoCo path gives it (the row a
sweep writes): every variant's model is the C path's (`variants.variant_model`), the fields that
differ between variants are uploaded with one entry per world
(`mujoco_warp.put_model(batch_sizes=...)`), each world starts from its own keyframe, the drive is
a device table (step, world) copied into the controls by a kernel, and one step is captured as a
graph and replayed. The sensors go through the C path's own `measure.finish` and
`batch.mujoco_summary`, so summaries are computed by the same functions. The free scenario is
stepped in `CHUNK_S` chunks like the C path, each world cut at its take-off.

MuJoCo Warp computes in float32 (C MuJoCo in float64), so a warp batch is for exploring, not for
bit-identical rows; its kernels compile on the first call in a fresh cache
(`support.kernel_cache_dir`). How far it is from C MuJoCo and what the compilation costs: the
docs' beyond-one-machine tutorial.
"""

from __future__ import annotations

import dataclasses
import time
from types import ModuleType
from typing import Any, TypeAlias

import numpy as np

from mtc_mujoco.core.errors import SimulationDiverged
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import BatchRow
from mtc_mujoco.core.takeoff import Takeoff
from mtc_mujoco.engines.mujoco.batch import CHUNK_S, STATE_SPEC, mujoco_summary
from mtc_mujoco.engines.mujoco.controller import control_sequence
from mtc_mujoco.engines.mujoco.measure import finish, takeoff_index
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.mujoco.variants import variant_model
from mtc_mujoco.engines.warp.support import (
    WarpUnsupported,
    check_device,
    differing_fields,
    kernels,
    load_warp,
    put_model_checked,
)

# Host memory for one launch's recorded sensors (float32, steps x worlds x sensors); a larger
# batch runs as several launches of at most this many bytes each.
RECORD_BUDGET_BYTES = 1 << 30


def check_warp_model(plan: RunPlan) -> None:
    """Refuse, in one line, a model mujoco_warp cannot run (its put_model checks every feature:
    tendon stiffness polynomial, equality and actuator types, sensors, integrator, solver)."""
    load_warp()
    put_model_checked(WarpWorld.of(plan).model, 1, [])


@dataclasses.dataclass
class WarpWorld:
    """One variant of a launch: its plan, its C model (the C path's) and start state."""

    plan: RunPlan
    model: mujoco.MjModel
    state: np.ndarray  # FULLPHYSICS state at t = 0 (the keyframe `start`)

    @classmethod
    def of(cls, plan: RunPlan) -> WarpWorld:
        """The world of a plan: `variant_model` and its keyframe state."""
        model = variant_model(plan)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
        state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
        mujoco.mj_getState(model, data, state, STATE_SPEC)
        return cls(plan, model, state)

    @property
    def times(self) -> np.ndarray:
        """The plan's sample times [s]."""
        return self.plan.times

    @property
    def controls(self) -> np.ndarray:
        """Controls (n, 1) at the sample times (`controller.control_sequence`)."""
        return control_sequence(self.plan.params, self.plan.times, self.plan.drive)


# --------------------------------------------------------------------------------------------
# One launch: a group of variants with the same steps and step length
# --------------------------------------------------------------------------------------------
@dataclasses.dataclass
class WarpRollout:
    """One variant's recorded sensors (float64 copy of warp's float32), cut at take-off."""

    setup: WarpWorld
    sensordata: np.ndarray | None
    takeoff: Takeoff
    error: str | None = None

    @property
    def recorded(self) -> np.ndarray:
        """The sensors of a rollout that did not diverge (``error`` None)."""
        assert self.sensordata is not None, self.error  # None only beside an error
        return self.sensordata


def _per_world_arrays(wp: ModuleType, m: Any, models: list[mujoco.MjModel], index: np.ndarray,
                      fields: list[str], opt_fields: list[str], check: Any) -> None:
    """Upload every differing field with one value per world; refuse fields put_model changes."""
    for name in fields:
        target = getattr(m, name)
        inner = target.shape[1:] + tuple(getattr(target.dtype, "_shape_", ()))
        values = np.stack([np.asarray(getattr(mm, name), dtype=np.float64) for mm in models])
        values = values.reshape((len(models),) + inner)
        # put_model stores most fields as they are; one it transforms cannot be copied raw.
        stored = getattr(check, name).numpy().reshape(inner)
        if not np.allclose(stored, values[-1], rtol=1e-6, atol=1e-9):
            raise WarpUnsupported(
                f"MuJoCo Warp transforms {name} on upload, so it cannot vary between worlds "
                "here; run these variants with <backend> cpu"
            )
        target.assign(wp.array(values[index], dtype=target.dtype))
    for name in (f.removeprefix("opt.") for f in opt_fields):
        target = getattr(m.opt, name)
        values = np.stack([np.asarray(getattr(mm.opt, name), dtype=np.float64) for mm in models])
        setattr(m.opt, name, wp.array(values[index], dtype=target.dtype))


class WarpLaunch:
    """Model, data, control table and sensor record for one group of worlds on one device.

    `setups` are distinct variants (`WarpWorld`) with one time grid; world w runs
    setups[index[w]]. `steps(n)` advances every world n steps (at most len(times) in all),
    `sensors(a, b)` returns the recorded samples a..b-1, (worlds, b - a, nsensordata).
    """

    def __init__(self, setups: list[WarpWorld], index: np.ndarray, device: str) -> None:
        wp, mjw = load_warp()
        self.wp, self.mjw, self.device = wp, mjw, device
        models = [s.model for s in setups]
        mjm = self.mjm = models[0]
        self.nworld = n = len(index)
        self.nsample = len(setups[0].times)
        fields, opt_fields = differing_fields(models)
        with wp.ScopedDevice(device):
            m = put_model_checked(mjm, n, fields)
            check = put_model_checked(models[-1], 1, []) if fields else None
            _per_world_arrays(wp, m, models, index, fields, opt_fields, check)
            data = mujoco.MjData(mjm)
            mujoco.mj_resetDataKeyframe(mjm, data, mjm.key("start").id)
            d = mjw.put_data(mjm, data, nworld=n)
            nq, nv = mjm.nq, mjm.nv
            starts = np.stack([s.state for s in setups])[index]  # FULLPHYSICS: time, qpos, qvel
            d.qpos.assign(starts[:, 1 : 1 + nq])
            d.qvel.assign(starts[:, 1 + nq : 1 + nq + nv])
            table = np.stack([s.controls for s in setups], axis=1)[:, index]  # (n, worlds, nu)
            d.ctrl.assign(table[0])
            self.table = wp.array(table, dtype=float)
            self.counter = wp.zeros(1, dtype=int)
            self.record = wp.zeros((self.nsample, n, mjm.nsensordata), dtype=float)
        self.m, self.d = m, d
        self.graph: Any = None  # the captured step (warp's Graph), once `steps` has run

    def _one_step(self) -> None:
        set_ctrl, record, advance = kernels()
        wp, m, d = self.wp, self.m, self.d
        wp.launch(set_ctrl, dim=(d.nworld, m.nu), inputs=[self.table, self.counter, d.ctrl])
        self.mjw.step(m, d)
        wp.launch(
            record,
            dim=(d.nworld, self.mjm.nsensordata),
            inputs=[d.sensordata, self.counter, self.record],
        )
        wp.launch(advance, dim=1, inputs=[self.counter])

    def steps(self, count: int) -> None:
        """Advance every world `count` steps (a captured graph: CUDA graph on a GPU, warp's
        recorded launches on the CPU, ~10x faster there than launching from Python)."""
        wp = self.wp
        with wp.ScopedDevice(self.device):
            if self.graph is None:
                with wp.ScopedCapture() as capture:  # records, does not run, the step
                    self._one_step()
                self.graph = capture.graph
            for _ in range(count):
                wp.capture_launch(self.graph)
            wp.synchronize()

    def zero_warmstart(self) -> None:
        """Start the next steps' constraint solver from zero, as `mujoco.rollout` does."""
        with self.wp.ScopedDevice(self.device):
            self.d.qacc_warmstart.zero_()

    def sensors(self, start: int, stop: int) -> np.ndarray:
        """(worlds, stop - start, nsensordata) float64 copy of the recorded samples."""
        out = self.record[start:stop].numpy().astype(np.float64)
        return np.transpose(out, (1, 0, 2))


def _check_world(setup: WarpWorld, times: np.ndarray, sensordata: np.ndarray) -> str | None:
    """The C path's divergence check for float32 data: finite, clock within half a step."""
    clock = sensordata[:, setup.model.sensor("clock").adr[0]]
    step = float(setup.model.opt.timestep)
    off = ~np.all(np.isfinite(sensordata), axis=1) | (np.abs(clock - times) > 0.5 * step)
    if not np.any(off):
        return None
    when = float(times[np.argmax(off)])
    return (
        f"MuJoCo Warp diverged near t = {when:.3f} s at a {step:g} s step; use a smaller "
        "step, or the cpu backend"
    )


def _add(timings: dict[str, float] | None, key: str, start: float) -> None:
    if timings is not None:
        timings[key] = timings.get(key, 0.0) + time.perf_counter() - start


def _run_launch(setups: list[WarpWorld], index: np.ndarray, scenario: str, device: str,
                timings: dict[str, float] | None = None) -> list[WarpRollout]:
    """Roll out one launch's worlds; one WarpRollout per world."""
    start_s = time.perf_counter()
    launch = WarpLaunch(setups, index, device)
    _add(timings, "upload_s", start_s)
    worlds = [setups[i] for i in index]
    times = worlds[0].times
    nsample = launch.nsample
    step = float(worlds[0].model.opt.timestep)
    chunk = nsample if scenario == "paper" else max(1, int(round(CHUNK_S / step)))
    pieces: list[list[np.ndarray]] = [[] for _ in worlds]
    out: list[WarpRollout | None] = [None] * len(worlds)
    for start in range(0, nsample, chunk):
        live = [w for w in range(len(worlds)) if out[w] is None]
        if not live:
            break
        span = times[start : start + chunk]
        start_s = time.perf_counter()
        launch.zero_warmstart()
        launch.steps(len(span))
        _add(timings, "step_s", start_s)
        block = launch.sensors(start, start + len(span))
        for w in live:
            setup, data = worlds[w], block[w]
            error = _check_world(setup, span, data)
            if error:
                out[w] = WarpRollout(setup, None, Takeoff(float("nan"), "none"), error)
                continue
            data[:, setup.model.sensor("clock").adr[0]] = span  # the grid (see module doc)
            if scenario == "paper":
                pieces[w].append(data)
                continue
            found, reason = takeoff_index(setup.plan.params, setup.model, data)
            if found is None:
                pieces[w].append(data)
                continue
            pieces[w].append(data[: found + 1])
            takeoff = Takeoff(float(span[found]), reason, start + found)
            out[w] = WarpRollout(setup, np.concatenate(pieces[w]), takeoff)
    return [  # the worlds still in contact at the window's end
        r if r is not None
        else WarpRollout(setup, np.concatenate(pieces[w]), Takeoff(float("nan"), "none"))
        for w, (r, setup) in enumerate(zip(out, worlds, strict=True))
    ]


def rollout_warp_batch(
    plans: list[RunPlan],
    device: str = "cpu",
    timings: dict[str, float] | None = None,
) -> list[WarpRollout]:
    """Recorded sensors of each plan (in order) from batched MuJoCo Warp runs.

    Plans are grouped by (number of samples, step); each group runs as one launch (several if
    its record would pass RECORD_BUDGET_BYTES). `timings`, if given, gains the seconds spent in
    "prepare_s" (the C models), "upload_s" (to the device, with the first call's kernel
    compile) and "step_s" (stepping only).
    """
    if not plans:
        return []
    check_device(device)
    scenario = plans[0].scenario
    # Identical plans are built once and share their per-world values.
    distinct: dict[RunPlan, int] = {}
    which = [distinct.setdefault(p, len(distinct)) for p in plans]
    start_s = time.perf_counter()
    setups = [WarpWorld.of(p) for p in distinct]
    _add(timings, "prepare_s", start_s)
    groups: dict[tuple, list[int]] = {}
    for position, d in enumerate(which):
        key = (len(setups[d].times), float(setups[d].model.opt.timestep))
        groups.setdefault(key, []).append(position)
    results: list[WarpRollout | None] = [None] * len(plans)
    for (nsample, _), positions in groups.items():
        per_world = nsample * setups[0].model.nsensordata * 4
        size = max(1, min(len(positions), RECORD_BUDGET_BYTES // per_world))
        for first in range(0, len(positions), size):
            part = positions[first : first + size]
            used = sorted({which[p] for p in part})
            local = {d: i for i, d in enumerate(used)}
            rolled = _run_launch(
                [setups[d] for d in used],
                np.array([local[which[p]] for p in part]),
                scenario,
                device,
                timings,
            )
            for p, r in zip(part, rolled, strict=True):
                results[p] = r
    return results  # type: ignore[return-value]  # every position is filled above


# --------------------------------------------------------------------------------------------
# Results in the C path's form
# --------------------------------------------------------------------------------------------
Measured: TypeAlias = tuple[dict[str, np.ndarray], dict[str, Any]]


def measured(world: WarpWorld, sensordata: np.ndarray, takeoff: Takeoff) -> Measured | str:
    """(time series, summary) of a finished rollout's sensor data by the C path's own
    `measure.finish` and `mujoco_summary`, or the error text of a diverged run. Shared by the
    warp batch and the C rollout in `studies.bench.backends`."""
    try:
        ts, entries = finish(world.plan, world.model, sensordata, takeoff)
    except SimulationDiverged as error:
        return error.template
    except FloatingPointError as error:
        return str(error)
    return ts, mujoco_summary(world.plan, ts, entries)


def summary_row(world: WarpWorld, sensordata: np.ndarray, takeoff: Takeoff) -> BatchRow:
    """The row `simulate(...)` reports (less "parameters") for a finished rollout."""
    out = measured(world, sensordata, takeoff)
    if isinstance(out, str):
        return BatchRow.failed(world.plan, out)
    return BatchRow(world.plan, summary=out[1])


def simulate_warp_batch(plans: list[RunPlan], device: str = "cpu") -> list[Measured | str]:
    """Per plan, (time series, summary) as the C path gives them (from the same measurement
    functions), or the error text of a diverged variant."""
    out = []
    for r in rollout_warp_batch(plans, device):
        out.append(r.error if r.error is not None else measured(r.setup, r.recorded, r.takeoff))
    return out


def run_warp_batch(
    plans: list[RunPlan], device: str = "cpu", timings: dict[str, float] | None = None
) -> list[BatchRow]:
    """Per plan, the row `simulate(...)` reports (its summary less "parameters": a sweep row's
    output columns), computed from a MuJoCo Warp batch, or the error of a diverged variant.
    Same keys as the C path; values agree to float32 (module doc). A pure function of its
    plans (picklable in and out): a sweep's batch function."""
    rolled = rollout_warp_batch(plans, device, timings)
    return [
        BatchRow.failed(r.setup.plan, r.error) if r.error is not None
        else summary_row(r.setup, r.recorded, r.takeoff)
        for r in rolled
    ]
