"""The MuJoCo engine's one path: run plans in batches; a single run is a batch of one.

`run_plans(plans)` groups plans by (model structure, samples, step); each group writes its
variants' numbers into a pool of copies of the structure's compiled template
(`variants.apply_batch`, bit-identical to a spec compile), builds every variant's controls at once
(its drive at the step times), rolls out with one `Rollout.rollout(..., skip_checks=True)` call
per chunk for `POOL_SIZE` variants (the free scenario in `CHUNK_S` chunks, each variant dropped
at its take-off; every chunk starts from a zero solver warm start, so the chunking is part of
the result), and measures the group with `measure.columns` over (variants x samples). Each
thread keeps its own pool, MjData and serial `Rollout` (`thread_runner`); the rollout releases
the GIL. A plan is checked when it is made (`engines.registry.make_plan`), not here.
"""

from __future__ import annotations

import copy
import functools
import threading
from typing import Any

import numpy as np
from mujoco import rollout

from mtc_mujoco.core.errors import SimulationDiverged
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import BatchRow, summarize
from mtc_mujoco.core.schema import SUMMARY_KEYS
from mtc_mujoco.core.takeoff import Takeoff
from mtc_mujoco.engines.mujoco import measure
from mtc_mujoco.engines.mujoco.controller import control_sequence
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.mujoco.structure import structure
from mtc_mujoco.engines.mujoco.variant_fields import ModelIndex
from mtc_mujoco.engines.mujoco.variants import apply_batch, model_index, template

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CHUNK_S = 0.01  # the free scenario is rolled out in chunks of this length to stop at take-off
# Variants per rollout call (and model copies per thread): large enough that the call's own
# overhead is < 0.1 % of 32 variants' stepping, small enough that a worker process makes its
# pool (~0.3-0.5 ms a copy) in ~15 ms rather than ~0.1 s for a batch of 256.
POOL_SIZE = 32


def controls(plans: list[RunPlan], times: np.ndarray) -> np.ndarray:
    """(B, n, 1) controls at `times`: Eq. 1's tensions elementwise as
    `Parameters.muscle_force_N` (one numpy expression for the batch), else each variant's own
    `control_sequence` (a drive table's spline, the Hill muscle's activation)."""
    if all(p.params.muscle_model == "eq1" and not p.drive.is_table for p in plans):
        offset = np.array([p.params.force_offset_N for p in plans])[:, None]
        amplitude = np.array([p.params.force_amplitude_N for p in plans])[:, None]
        omega = np.array([p.params.force_frequency_rad_per_s for p in plans])[:, None]
        return (offset + amplitude * np.sin(omega * times[None, :]))[:, :, None]
    return np.stack([control_sequence(p.params, times, p.drive) for p in plans])


# --------------------------------------------------------------------------------------------
# One thread's machinery
# --------------------------------------------------------------------------------------------
class BatchRunner:
    """A pool of model copies per structure, one MjData each and a serial Rollout, for one
    thread."""

    def __init__(self) -> None:
        self.pools: dict[tuple, list[mujoco.MjModel]] = {}
        self.datas: dict[tuple, mujoco.MjData] = {}
        self.runner = rollout.Rollout(nthread=0)

    def data(self, key: tuple) -> mujoco.MjData:
        """This thread's MjData for the structure ``key`` (made once)."""
        if key not in self.datas:
            self.datas[key] = mujoco.MjData(template(key))
        return self.datas[key]

    def models(self, key: tuple, count: int) -> list[mujoco.MjModel]:
        """``count`` copies of the structure's template, grown on demand and reused."""
        pool = self.pools.setdefault(key, [])
        while len(pool) < count:
            pool.append(copy.copy(template(key)))  # 0.2-0.5 ms each, once per thread
        return pool[:count]

    def initial_states(self, models: list[mujoco.MjModel], plans: list[RunPlan],
                       key: tuple) -> np.ndarray:
        """Write each plan into its model; (B, nstate) FULLPHYSICS states at the keyframe."""
        data = self.data(key)
        out = np.empty((len(models), mujoco.mj_stateSize(models[0], STATE_SPEC)))
        apply_batch(models, data, plans)
        start = model_index(key).key
        for i, model in enumerate(models):
            mujoco.mj_resetDataKeyframe(model, data, start)
            mujoco.mj_getState(model, data, out[i], STATE_SPEC)
        return out

    def roll(self, models: list[mujoco.MjModel], initial: np.ndarray, ctrl: np.ndarray, key: tuple,
             want_states: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
        """One rollout of len(ctrl[0]) steps: (sensordata (B, n, ns), states or None)."""
        count, nstep = ctrl.shape[:2]
        sensordata = np.empty((count, nstep, models[0].nsensordata))
        states = np.empty((count, nstep, initial.shape[1])) if want_states else None
        self.runner.rollout(
            models, [self.data(key)], initial, ctrl, skip_checks=True, nstep=nstep,
            state=states, sensordata=sensordata,
        )
        return sensordata, states


_local = threading.local()


def thread_runner() -> BatchRunner:
    """This thread's BatchRunner (made on first use)."""
    runner = getattr(_local, "runner", None)
    if runner is None:
        runner = _local.runner = BatchRunner()
    return runner


@functools.lru_cache(maxsize=32)
def _prepared(plan: RunPlan, key: tuple
              ) -> tuple[mujoco.MjModel, np.ndarray, np.ndarray, np.ndarray]:
    """A single run's own model (not a pool's), start state, sample times and controls, kept
    for reruns of the same plan (what `BatchRunner.initial_states`, `RunPlan.times` and
    `controls` give for a batch of one)."""
    model = copy.copy(template(key))
    initial = thread_runner().initial_states([model], [plan], key)
    times = plan.times
    ctrl = controls([plan], times)
    for array in (initial, times, ctrl):
        array.flags.writeable = False  # shared between calls
    return model, initial, times, ctrl


# --------------------------------------------------------------------------------------------
# The one roll-out: the whole window (paper) or to take-off (free)
# --------------------------------------------------------------------------------------------
class Rolled:
    """A group's roll-out: every variant's sensor rows (B, n, ns) cut at `ends`, its take-off,
    its error text (None if it ran), and its positions at t_k (when asked for)."""

    def __init__(self, count: int, nsample: int, sensordata: np.ndarray | None = None):
        self.sensordata = sensordata  # (B, n, ns); set by the roll-out
        self.ends = [nsample] * count
        self.takeoffs: list[Takeoff] = [Takeoff(float("nan"), "none")] * count
        self.errors: list[str | None] = [None] * count
        self.qpos: list[list[np.ndarray]] = [[] for _ in range(count)]


def roll_group(runner: BatchRunner, models: list[mujoco.MjModel], initial: np.ndarray,
               plans: list[RunPlan], key: tuple, want_states: bool = False,
               ctrl: np.ndarray | None = None, times: np.ndarray | None = None) -> Rolled:
    """Roll a group (one structure, sample count and step) out: the paper scenario in one chunk
    over the window, the free scenario in CHUNK_S chunks, each variant dropped at its take-off
    (`measure.takeoff_index`) or when it diverged. ``ctrl``, ``times``: the group's `controls`
    and sample times, if made."""
    times = plans[0].times if times is None else times
    count, nq = len(plans), models[0].nq
    free = plans[0].scenario == "free"
    ctrl = controls(plans, times) if ctrl is None else ctrl
    out = Rolled(count, len(times))
    ix = model_index(key)
    if not free:  # the whole window in one chunk: its sensor data is the record
        sensed = ix.qpos_sensors  # the positions at t_k as sensor rows, where every joint has one
        sd, st = runner.roll(models, initial, ctrl, key, want_states and sensed is None)
        out.sensordata = sd
        _check_chunk(out, models, sd, times, ix, np.arange(count))
        if want_states:
            for i in range(count):  # a copy of the sensor rows, or the state before each step
                out.qpos[i].append(sd[i][:, sensed] if st is None
                                   else _positions(initial[i], st[i], nq))
        return out
    state = np.array(initial)
    out.sensordata = np.zeros((count, len(times), models[0].nsensordata))
    toe_z, angle = ix.sensor["toe_force"] + 2, ix.sensor["foot_angle"]
    flex_limit = np.array([p.params.plantarflexion_limit_rad for p in plans])[:, None]
    live = np.arange(count)
    chunk = max(1, int(round(CHUNK_S / plans[0].timestep_s)))
    for start in range(0, len(times), chunk):
        if not live.size:
            break
        span = times[start : start + chunk]
        sub = [models[i] for i in live]
        sd, st = runner.roll(sub, state[live], ctrl[live, start : start + len(span)], key, True)
        assert st is not None  # asked for: the chunk's last state starts the next
        good = _check_chunk(out, models, sd, span, ix, live)
        hit = np.any((sd[:, :, toe_z] <= 0.0) | (flex_limit[live] - sd[:, :, angle] <= 0.0),
                     axis=1)
        if want_states:
            for j, i in enumerate(live.tolist()):  # positions at t_k: the state before each step
                out.qpos[i].append(_positions(state[i], st[j], nq))
        state[live] = st[:, -1]
        out.sensordata[live, start : start + len(span)] = sd
        for j in np.flatnonzero(good & hit).tolist():  # cut at take-off
            i = int(live[j])
            index, reason = measure.takeoff_index(plans[i].params, models[i], sd[j])
            assert index is not None  # the row hit a margin in this chunk
            out.takeoffs[i] = Takeoff(float(span[index]), reason, start + index)
            out.ends[i] = start + index + 1
            if want_states:
                out.qpos[i][-1] = out.qpos[i][-1][: index + 1]
        live = live[np.flatnonzero(good & ~hit)]
    return out


def _positions(start: np.ndarray, states: np.ndarray, nq: int) -> np.ndarray:
    """(n, nq) positions at t_k of a chunk: the start state's, then those of the states after
    each step but the last (FULLPHYSICS states: the time, then qpos)."""
    out = np.empty((len(states), nq))
    out[0] = start[1 : 1 + nq]
    out[1:] = states[:-1, 1 : 1 + nq]
    return out


def _check_chunk(out: Rolled, models: list[mujoco.MjModel], sd: np.ndarray, span: np.ndarray,
                 ix: ModelIndex, live: np.ndarray) -> np.ndarray:
    """Which rows of a chunk ran: every sensor value finite (a sum of finite values is finite,
    barring overflow) and the clock on the grid (MuJoCo resets a diverged state, so its clock
    jumps back); the others get their error text in ``out``. Returns the (len(live),) mask."""
    clock = sd[:, :, ix.sensor["clock"]]
    # (ufunc reductions: np.sum's and np.max's own, without their wrappers)
    good = np.isfinite(np.add.reduce(sd.reshape(len(sd), -1), axis=1))
    good &= np.maximum.reduce(np.abs(clock - span), axis=1) <= 1e-9
    if not good.all():
        for j in np.flatnonzero(~good):
            out.errors[live[j]] = _diverged_text(models[live[j]], span, clock[j])
    return good


def _diverged_text(model: mujoco.MjModel, times: np.ndarray, clock: np.ndarray) -> str:
    """The diverged run's message: MuJoCo resets a diverged state, so its clock jumps back
    there (the first sample off the grid); a run that went non-finite on the grid is dated at
    its end."""
    off = ~(np.abs(clock - times) <= 1e-9)
    when = float(times[np.argmax(off)]) if np.any(off) else float(times[-1])
    return measure.diverged_text(when, model.opt.timestep)


# --------------------------------------------------------------------------------------------
# Summaries
# --------------------------------------------------------------------------------------------
def mujoco_summary(plan: RunPlan, ts: dict[str, np.ndarray],
                   entries: dict[str, Any]) -> dict[str, Any]:
    """A MuJoCo run's summary from its time series and engine entries: the header (from the
    plan), the schema's common keys (`summarize`), then the engine's entries."""
    summary = summarize(ts, **header(plan, float(ts["time_s"][1] - ts["time_s"][0])))
    summary.update(entries)
    return summary


def header(plan: RunPlan, timestep_s: float) -> dict[str, Any]:
    """The summary's header keys (`schema.HEADER_KEYS`) of a plan run at ``timestep_s`` [s]
    (the step its clock shows)."""
    return {
        "scenario": plan.scenario,
        "engine": plan.engine,
        "pivot": plan.pivot,
        "tendon_law": plan.params.tendon_law,
        "timestep_s": timestep_s,
    }


def _times_and_peaks(t: np.ndarray, y: np.ndarray) -> list[tuple[float, float, float]]:
    """Each row's (duration, step, time of the maximum of ``y``): t[-1] - t[0], t[1] - t[0]
    and `results.peak_time`, a parabola through the samples around the maximum (the same
    operations in the same order, on the same doubles, so the same bits). ``t`` and ``y`` are
    (B, n) and C-contiguous: the samples are gathered by flat index in one call each."""
    count, n = y.shape
    at = np.argmax(y, axis=1).tolist()
    around = [r * n + j for r, k in enumerate(at) for j in (max(k - 1, 0), k, min(k + 1, n - 1))]
    ends = [r * n + j for r in range(count) for j in (0, 1, n - 1)]
    ys = y.reshape(-1)[around].tolist()
    ts = t.reshape(-1)[around + ends].tolist()
    out = []
    for r, k in enumerate(at):
        y0, y1, y2 = ys[3 * r : 3 * r + 3]
        t0, t1, t2 = ts[3 * r : 3 * r + 3]
        first, second, last = ts[3 * (count + r) : 3 * (count + r) + 3]
        denom = y0 - 2.0 * y1 + y2
        # at an end, or where the parabola opens upwards, the peak stays on the sample
        peak = (t1 + 0.5 * (y0 - y2) / denom * (t2 - t0) / 2.0
                if 0 < k < n - 1 and denom < 0.0 else t1)
        out.append((last - first, second - first, peak))
    return out


# The summary keys `paper_summaries` reduces over the columns' block (`measure.EXTREMA`'s
# maxima, then its minima, then the stored energy), in the order of its table
_REDUCED = ("toe_reaction_force_peak_N", "tendon_velocity_max_m_per_s", "tendon_power_max_W",
            "tendon_force_peak_N", "tendon_elongation_peak_mm", "toe_moment_peak_Nm",
            "constraint_violation_max_mm", "tendon_velocity_min_m_per_s", "tendon_power_min_W",
            "tendon_energy_stored_J")
_MM = ("tendon_elongation_peak_mm", "constraint_violation_max_mm")  # measured in m


def paper_summaries(models: list[mujoco.MjModel], plans: list[RunPlan],
                    columns: measure.Columns) -> list[dict[str, Any]]:
    """Each paper variant's summary (the keys of `results.summarize` + the MuJoCo entries) from
    its `measure.columns` (B, n): the operations of `results.summarize`, over the batch (its
    reference; a test holds them equal), the maxima and the minima each reduced in one call
    over the columns' block."""
    extrema = columns.extrema
    t, power = columns["time_s"], columns["tendon_power_W"]
    positive = np.maximum(power, 0.0)
    # (ufunc reductions: np.max's, np.min's and np.sum's own, without their wrappers)
    table = np.concatenate([
        np.maximum.reduce(extrema[measure.MAXIMA], axis=2),
        np.minimum.reduce(extrema[measure.MINIMA], axis=2),
        np.add.reduce((t[:, 1:] - t[:, :-1]) * (positive[:, 1:] + positive[:, :-1]) / 2.0,
                      axis=1)[None],
    ]).T.tolist()
    results = []
    for values, (duration, step, peak), model, plan in zip(
            table, _times_and_peaks(t, columns["tendon_force_N"]), models, plans, strict=True):
        found = dict(zip(_REDUCED, values, strict=True))
        for key in _MM:
            found[key] = found[key] * 1e3
        found["duration_s"], found["tendon_force_peak_time_s"] = duration, peak
        row = header(plan, step)
        row.update((key, found[key]) for key in SUMMARY_KEYS)
        row.update(measure.engine_entries(plan, model, found["constraint_violation_max_mm"]))
        results.append(row)
    return results


def measure_group(models: list[mujoco.MjModel], plans: list[RunPlan], rolled: Rolled,
                  data: mujoco.MjData, want_series: bool) -> list[BatchRow]:
    """The group's rows: a summary (and, if asked, the time series and positions) or an error."""
    vectorised = plans[0].scenario == "paper" and plans[0].params.muscle_model == "eq1"
    assert rolled.sensordata is not None  # set by roll_group
    cols = measure.columns(models, rolled.sensordata)
    summaries = paper_summaries(models, plans, cols) if vectorised else None
    samples = rolled.sensordata.shape[1]
    rows = []
    for i, plan in enumerate(plans):
        error = rolled.errors[i]
        if error is not None:
            rows.append(BatchRow.failed(plan, error))
            continue
        end = rolled.ends[i]
        ts = None
        if summaries is None or want_series:
            ts = ({name: column[i] for name, column in cols.items()} if end == samples
                  else {name: column[i, :end] for name, column in cols.items()})
        qpos = None
        if want_series:
            chunks = rolled.qpos[i]
            qpos = chunks[0] if len(chunks) == 1 else np.concatenate(chunks)
        try:
            if summaries is not None:
                summary = summaries[i]
                gap_mm = summary["constraint_violation_max_mm"]
                if gap_mm > measure.MAX_CONSTRAINT_VIOLATION_M * 1e3:
                    raise SimulationDiverged(measure.loop_closure_text(gap_mm))
            else:
                ts, entries = measure.finish(
                    plan, models[i], rolled.sensordata[i, :end], rolled.takeoffs[i], data, ts
                )
                summary = mujoco_summary(plan, ts, entries)
        except SimulationDiverged as diverged:
            rows.append(BatchRow.failed(plan, diverged.template))
            continue
        except FloatingPointError as failed:
            rows.append(BatchRow.failed(plan, str(failed)))
            continue
        rows.append(BatchRow(plan, summary=summary, timeseries=ts if want_series else None,
                             arrays={"qpos": qpos} if want_series else None))
    return rows


# --------------------------------------------------------------------------------------------
# The entry
# --------------------------------------------------------------------------------------------
def run_plans(plans: list[RunPlan], want_series: bool = False) -> list[BatchRow]:
    """One row per plan, in order: its summary (what `simulate` reports but the parameters),
    or the error text of a diverged run; with ``want_series`` also its time series and the
    positions at t_k (qpos, for rendering).

    A pure function of its plans (picklable in and out), run on this thread's BatchRunner.
    """
    runner = thread_runner()
    rows: list[BatchRow | None] = [None] * len(plans)
    groups: dict[tuple, list[int]] = {}
    for i, plan in enumerate(plans):
        key = (structure(plan.params, plan.scenario), plan.samples, plan.timestep_s)
        groups.setdefault(key, []).append(i)
    for (key, _, _), members in groups.items():
        # Rolled out POOL_SIZE at a time: each variant is independent of the others in its
        # rollout, so the rows do not depend on it; a small pool is quick to make per process.
        for start in range(0, len(members), POOL_SIZE):
            part = members[start : start + POOL_SIZE]
            group = [plans[i] for i in part]
            ctrl = times = None
            if len(group) == 1 and want_series:
                model, initial, times, ctrl = _prepared(group[0], key)
                models = [model]
            else:
                models = runner.models(key, len(group))
                initial = runner.initial_states(models, group, key)
            rolled = roll_group(runner, models, initial, group, key, want_series, ctrl, times)
            out = measure_group(models, group, rolled, runner.data(key), want_series)
            for i, row in zip(part, out, strict=True):
                rows[i] = row
    return rows  # type: ignore[return-value]  # every index is filled above


def run_one(plan: RunPlan) -> BatchRow:
    """The single run: a batch of one with its time series; SimulationDiverged if it failed."""
    row = run_plans([plan], want_series=True)[0]
    if row.error is not None:
        raise SimulationDiverged(row.error_template or row.error)
    return row


def run_on_models(plans: list[RunPlan], models: list[mujoco.MjModel],
                  want_series: bool = True) -> list[BatchRow]:
    """Plans on models the caller built (of the plans' structure, e.g. with another
    integrator): the same roll-out and measurement as `run_plans`, from each model's keyframe."""
    runner = thread_runner()
    key = structure(plans[0].params, plans[0].scenario)
    data = runner.data(key)
    initial = np.empty((len(models), mujoco.mj_stateSize(models[0], STATE_SPEC)))
    for i, model in enumerate(models):
        mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
        mujoco.mj_getState(model, data, initial[i], STATE_SPEC)
    rolled = roll_group(runner, models, initial, plans, key, want_series)
    return measure_group(models, plans, rolled, data, want_series)
