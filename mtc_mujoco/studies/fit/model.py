"""The model side of a fit: one trial point -> one run -> the output at the data's times.

A trial point is a vector of the fitted names: `Parameters` fields and, where it is fitted,
`TIME_ZERO` (the data's time of the model's t = 0). Each point becomes a plan made from the
fit's base plan (`registry.plan_variant`: its own step under the engine's rule); a batch of
points runs as one MuJoCo batch (one rollout call) or one run after another on the other
engines, and points that differ only in the time zero share one run.

`sample_output` reads a run at the data's times t as the model's tau = t - t0: before the start
(tau < 0) the output's value at tau = 0 (the model at rest, the quiet stance); inside the run,
linear interpolation of the engine's samples; after the take-off event (the margin's zero
between samples, `takeoff_event_time_s`) `FLIGHT_RULE`. The event moves continuously with the
parameters, on every engine's grid alike.

Derivatives hold the take-off where the base point has it (``contact_end_s``): the data times in
contact there are read from the perturbed run's contact branch (extrapolated linearly past its
last sample), so a Jacobian is the derivative of the model in contact and not of the jump where
a sample crosses the take-off.

A trial point whose run fails (an invariant, a diverged step) is run once more at half the
step; if that fails too it is a failed evaluation (NaN), which the optimiser treats as a failed
step. `FailureLog` counts both.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan

TIME_ZERO = "time_zero_s"
FLIGHT_ZERO = ("toe_reaction_force_N", "toe_moment_Nm")
FLIGHT_BALLISTIC = ("body_height_m", "body_velocity_m_per_s")
FLIGHT_RULE = (
    "before the model's t = 0: the output at t = 0 (at rest); after the take-off event: "
    "toe_reaction_force_N and toe_moment_Nm are 0, body_height_m and body_velocity_m_per_s "
    "follow the ballistic flight under g = W/m, any other output is held at its take-off value"
)
# A data time this close past the run's last sample (relative to the step) is still inside it:
# the grid k dt and the data's times are the same instants written by different arithmetic.
GRID_SLACK = 1e-9
CACHED_RUNS = 64  # runs kept for points that differ only in the time zero
SHOWN_FAILURES = 5  # failed points named in fit.json


@dataclass
class FailureLog:
    """The trial points whose run failed: retried at half the step, and failed again."""

    retried: int = 0
    failed: int = 0
    points: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        """As fit.json records it."""
        return {"retried_at_half_step": self.retried, "failed_evaluations": self.failed,
                "failed_points": list(self.points)}


@dataclass
class ModelSetup:
    """What every trial run of a fit shares: the base plan, the fitted names, the output, the
    data's times [s], the fixed time zero (where it is not fitted) and the runs made."""

    base: RunPlan
    names: tuple[str, ...]
    output: str
    times: np.ndarray
    needed_s: float
    time_zero_s: float = 0.0
    runs: int = 0
    flight_samples: list[int] = field(default_factory=list)
    failures: FailureLog = field(default_factory=FailureLog)
    cache: dict = field(default_factory=dict, repr=False)

    @property
    def fields(self) -> tuple[str, ...]:
        """The fitted names that are Parameters fields."""
        return tuple(n for n in self.names if n != TIME_ZERO)

    def values(self, x: np.ndarray) -> dict[str, float]:
        """The point as {name: value}."""
        return dict(zip(self.names, map(float, x), strict=True))

    def params_at(self, x: np.ndarray) -> Parameters:
        """The base parameters with the fitted fields at `x`."""
        values = self.values(x)
        values.pop(TIME_ZERO, None)
        return self.base.params.replace(**values) if values else self.base.params

    def shift_at(self, x: np.ndarray) -> float:
        """The data's time of the model's t = 0 at `x`."""
        return self.values(x).get(TIME_ZERO, self.time_zero_s)


def make_setup(base: RunPlan, names: tuple[str, ...], output: str, times: np.ndarray,
               earliest_zero_s: float, time_zero_s: float = 0.0) -> ModelSetup:
    """The setup over the data's `times`: each run's window reaching the last data time from
    the earliest time zero the fit may try (`run_window_s`)."""
    times = np.asarray(times, dtype=float)
    needed = float(times[-1]) - earliest_zero_s
    plan = _reaching(base, run_window_s(base.params, needed, base.drive.is_table))
    return ModelSetup(plan, names, output, times, needed, time_zero_s)


def _reaching(plan: RunPlan, end: float) -> RunPlan:
    """`plan` with a window whose grid reaches `end` [s] (one step more where the grid would
    fall short of it)."""
    from mtc_mujoco.engines.registry import plan_variant

    end = max(end, plan.timestep_s)
    longer = dataclasses.replace(plan, duration_s=end, duration_given=True)
    run = plan_variant(longer, plan.params)
    if run.times[-1] < end * (1.0 - GRID_SLACK):
        run = plan_variant(dataclasses.replace(longer, duration_s=end + run.timestep_s),
                           plan.params)
    return run


def point_text(values: dict[str, float]) -> str:
    """A trial point as ``name=value, ...``."""
    return ", ".join(f"{k}={v:.6g}" for k, v in values.items())


def plan_at(setup: ModelSetup, x: np.ndarray) -> RunPlan:
    """The plan of one trial point (ArgumentError where its parameters or plan are refused)."""
    from mtc_mujoco.core.invariants import check_plan

    params = setup.params_at(x)
    base = setup.base
    if params == base.params:
        return base
    check_plan(base.engine, base.scenario, params, base.drive)
    return _reaching(dataclasses.replace(base, params=params),
                     run_window_s(params, setup.needed_s, base.drive.is_table))


def run_window_s(params: Parameters, needed_s: float, table: bool = False) -> float:
    """A trial run's window: `needed_s`, cut at pi/omega where Eq. 1's amplitude exceeds its
    offset (past it the muscle would push; data beyond the cut, before a take-off, makes the
    point a failed evaluation)."""
    if table or params.muscle_model == "hill" or \
            params.force_amplitude_N <= params.force_offset_N:
        return needed_s
    return min(needed_s, params.half_period_s)


def _finer(plan: RunPlan) -> RunPlan:
    from mtc_mujoco.engines.registry import plan_variant

    half = dataclasses.replace(plan, timestep_s=0.5 * plan.timestep_s, timestep_given=True)
    return plan_variant(half, plan.params)


def _run_each(plans: list[RunPlan]) -> list[tuple[dict, dict] | str]:
    """(time series, summary) of each plan, or the text of its failure."""
    from mtc_mujoco.core.invariants import check_result

    if plans and plans[0].engine == "mujoco":
        from mtc_mujoco.engines.mujoco.batch import run_plans

        out: list[tuple[dict, dict] | str] = []
        for plan, row in zip(plans, run_plans(plans, want_series=True), strict=True):
            if row.error is not None or row.timeseries is None or row.summary is None:
                out.append(str(row.error_template or row.error))
                continue
            try:
                check_result(row.summary, row.timeseries, plan.params)
            except RunFailure as error:
                out.append(error.template)
                continue
            out.append((row.timeseries, row.summary))
        return out
    from mtc_mujoco.engines.simulate import run_plan

    results: list[tuple[dict, dict] | str] = []
    for plan in plans:
        try:
            result = run_plan(plan)
        except (RunFailure, FloatingPointError) as error:
            results.append(getattr(error, "template", str(error)))
            continue
        results.append((result.timeseries, result.summary))
    return results


def _key(setup: ModelSetup, x: np.ndarray) -> tuple | str:
    """A point's run key (its Parameters' values), or the text of its refusal."""
    try:
        return tuple(setup.params_at(x).as_dict().items())
    except ArgumentError as error:
        return error.template


def run_points(setup: ModelSetup, points: np.ndarray) -> list[tuple[dict, dict] | None]:
    """The run of each point (None where it was refused or failed twice), from the cache where
    a point differs from an earlier one only in the time zero."""
    keys = [_key(setup, x) for x in points]
    todo: dict[tuple, RunPlan] = {}
    refused: dict[int, str] = {}
    for i, (key, x) in enumerate(zip(keys, points, strict=True)):
        if isinstance(key, str):
            refused[i] = key
        elif key not in setup.cache and key not in todo:
            try:
                todo[key] = plan_at(setup, x)
            except ArgumentError as error:  # a plan the engine refuses (a step, an invariant)
                refused[i] = error.template
    for i, text in refused.items():
        _log_failure(setup, setup.values(points[i]), text)
    fresh = _run_retried(setup, todo)
    out: list[tuple[dict, dict] | None] = []
    for i, k in enumerate(keys):
        out.append(None if i in refused or isinstance(k, str) else
                   setup.cache.get(k, fresh.get(k)))
    _remember(setup, fresh)
    return out


def _run_retried(setup: ModelSetup, todo: dict[tuple, RunPlan]) -> dict[tuple, tuple | None]:
    """Each plan's run; one that fails is run once more at half the step, and None if that
    fails too."""
    keys = list(todo)
    results = dict(zip(keys, _run_each([todo[k] for k in keys]), strict=True))
    setup.runs += len(keys)
    failed = [k for k, r in results.items() if isinstance(r, str)]
    if failed:
        setup.failures.retried += len(failed)
        finer: dict[tuple, tuple[dict, dict] | str] = {}
        for k in failed:
            try:
                finer[k] = _run_each([_finer(todo[k])])[0]
            except ArgumentError as error:  # half the step over the sample limit
                finer[k] = error.template
        setup.runs += len(failed)
        for k in failed:
            if isinstance(finer[k], str):
                _log_failure(setup, dict(k), f"{results[k]}; at half the step: {finer[k]}")
                results[k] = None  # type: ignore[assignment]
            else:
                results[k] = finer[k]
    return results  # type: ignore[return-value]


def _remember(setup: ModelSetup, fresh: dict) -> None:
    for key, result in fresh.items():
        if result is not None:
            setup.cache[key] = result
    while len(setup.cache) > CACHED_RUNS:
        setup.cache.pop(next(iter(setup.cache)))


def _log_failure(setup: ModelSetup, values: dict, text: str) -> None:
    setup.failures.failed += 1
    if len(setup.failures.points) < SHOWN_FAILURES:
        shown = {k: v for k, v in values.items() if k in setup.names}
        setup.failures.points.append(f"{point_text(shown)}: {text}")


def evaluate(setup: ModelSetup, points: np.ndarray,
             contact: np.ndarray | None = None) -> np.ndarray:
    """The output at the data's times for each of `points` (k, p): a (k, n) array, NaN rows
    for failed points. ``contact``: the data samples held in contact (the base point's), for
    the derivative of the contact branch."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    out = np.full((len(points), setup.times.size), np.nan)
    setup.flight_samples = []
    for i, run in enumerate(run_points(setup, points)):
        setup.flight_samples.append(0)
        if run is None:
            continue
        ts, summary = run
        tau = setup.times - setup.shift_at(points[i])
        try:
            out[i], setup.flight_samples[-1] = sample_output(
                ts, summary, setup.output, tau, setup.params_at(points[i]), contact)
        except RunFailure as error:  # the run stopped short of the window (no take-off)
            _log_failure(setup, setup.values(points[i]), error.template)
    return out


def in_contact(setup: ModelSetup, x: np.ndarray, run: tuple[dict, dict]) -> np.ndarray:
    """The data samples in contact at `x` (the model's clock up to its take-off)."""
    return setup.times - setup.shift_at(x) <= contact_end(*run)


def check_output(ts: dict, output: str, engine: str) -> None:
    """Refuse an output the engine's time series does not hold (naming those it does)."""
    if output not in ts or output == "time_s":
        columns = [c for c in ts if c != "time_s"]
        raise ArgumentError(
            f"the {engine} engine's time series has no <output> {output!r}; choose one of "
            f"{', '.join(columns)}"
        )


def contact_end(ts: dict, summary: dict) -> float:
    """The model time [s] at which the run leaves contact: its take-off event, else its end."""
    event = summary.get("takeoff_event_time_s")
    if summary.get("takeoff_reason", "none") != "none" and event is not None:
        return float(event)
    return float(ts["time_s"][-1])


def sample_output(ts: dict, summary: dict, output: str, tau: np.ndarray, params: Parameters,
                  contact: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """(the output at model times `tau`, how many fall in flight): the module doc's rule;
    ``contact`` the samples held in contact (else those up to the run's take-off)."""
    check_output(ts, output, summary.get("engine", "this"))
    t_model = np.asarray(ts["time_s"], dtype=float)
    y = np.asarray(ts[output], dtype=float)
    end = contact_end(ts, summary)
    step = t_model[-1] - t_model[-2] if t_model.size > 1 else 1.0
    inside = tau <= end + GRID_SLACK * step if contact is None else np.asarray(contact)
    if contact is None and summary.get("takeoff_reason", "none") == "none" and \
            not np.all(inside):
        raise RunFailure(f"the run ended at {t_model[-1]:g} s, before the window's end "
                         f"{tau[-1]:g} s, without a take-off (past pi/omega Eq. 1 would push "
                         "where its amplitude exceeds its offset)")
    values = np.empty(tau.size)
    values[inside] = _extended(t_model, y, np.maximum(tau[inside], 0.0))
    flight = int(np.count_nonzero(~inside))
    if flight:
        values[~inside] = flight_values(ts, output, tau[~inside] - end, end, params)
    return values, flight


def _extended(t: np.ndarray, y: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Linear interpolation of (t, y) at `at`, extended linearly past the last sample."""
    values = np.interp(at, t, y)
    past = at > t[-1]
    if np.any(past) and t.size > 1:
        slope = (y[-1] - y[-2]) / (t[-1] - t[-2])
        values[past] = y[-1] + slope * (at[past] - t[-1])
    return values


def flight_values(ts: dict, output: str, since: np.ndarray, end: float,
                  params: Parameters) -> np.ndarray:
    """The output `since` [s] after the take-off at model time `end`, by `FLIGHT_RULE`."""
    if output in FLIGHT_ZERO:
        return np.zeros_like(since)
    t = np.asarray(ts["time_s"], dtype=float)
    at = np.array([end])
    if output not in FLIGHT_BALLISTIC:
        return np.full_like(since, float(_extended(t, np.asarray(ts[output]), at)[0]))
    g = params.gravity_m_per_s2
    v0 = float(_extended(t, np.asarray(ts["body_velocity_m_per_s"]), at)[0])
    if output == "body_velocity_m_per_s":
        return v0 - g * since
    h0 = float(_extended(t, np.asarray(ts["body_height_m"]), at)[0])
    return h0 + v0 * since - 0.5 * g * since**2


def model_series(setup: ModelSetup, x: np.ndarray) -> tuple[dict, dict]:
    """The whole run at `x` (its time series and summary); RunFailure naming the point where
    it fails."""
    (run,) = run_points(setup, np.atleast_2d(x))
    if run is None:
        raise RunFailure(f"the model run at {point_text(setup.values(x))} failed: "
                         f"{setup.failures.points[-1] if setup.failures.points else ''}")
    return run
