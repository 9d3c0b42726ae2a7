"""The model side of a fit: one trial point -> one run -> the output at the data's times.

Every trial point of a fit (a vector of the fitted `Parameters` fields) becomes a plan made
from the fit's base plan by the sweep's rule (`sweep.variant_plans`: each its own step under
the engine's rule, refused variants named); a batch of points runs as one MuJoCo batch
(`engines.mujoco.batch.run_plans`, one rollout call for all of them: the global pass and each
finite-difference Jacobian) or one run after another on the other engines. Each run's output is
sampled at the data's times by linear interpolation of the engine's own samples (error at most
dt^2/8 max|y''| between them), over the window fixed before the fit: a run of the window's
length, every sample of the window kept.

A free run ends at take-off (`core.takeoff`). Data times after its last sample (the first at
or past take-off) take the flight values (`FLIGHT_RULE`): the toe reaction and the toe moment
are 0 (the foot is off the plate); the body's height and speed follow the ballistic flight
from their values at that sample under g = W/m; any other output, of which the model says
nothing in flight, is held at its take-off value, and a fit of it should end its window at
take-off.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan

FLIGHT_ZERO = ("toe_reaction_force_N", "toe_moment_Nm")
FLIGHT_BALLISTIC = ("body_height_m", "body_velocity_m_per_s")
FLIGHT_RULE = (
    "after the run's last sample (take-off): toe_reaction_force_N and toe_moment_Nm are 0, "
    "body_height_m and body_velocity_m_per_s follow the ballistic flight under g = W/m, any "
    "other output is held at its take-off value"
)
# A data time this close past the run's last sample (relative to the step) is still inside it:
# the grid k dt and the data's times are the same instants written by different arithmetic.
GRID_SLACK = 1e-9


@dataclass
class ModelSetup:
    """What every trial run of a fit shares: the base plan (at the start values, window and
    step resolved), the fitted names, the output and the data's times [s]; `runs` counts the
    model runs made."""

    base: RunPlan
    names: tuple[str, ...]
    output: str
    times: np.ndarray
    runs: int = 0
    flight_samples: list[int] = field(default_factory=list)

    def params_at(self, x: np.ndarray) -> Parameters:
        """The base parameters with the fitted fields at `x`."""
        return self.base.params.replace(**dict(zip(self.names, map(float, x), strict=True)))


def make_setup(choices: dict, names: tuple[str, ...], start: dict, output: str,
               times: np.ndarray) -> ModelSetup:
    """The base plan over [0, the last data time], with the fitted fields at `start`: the
    window one step longer when the grid's last sample would fall short of the data's."""
    from mtc_mujoco.engines.registry import make_plan

    end = float(times[-1])
    choices = {**choices, **start}
    plan = make_plan(duration_s=end, **choices)
    if plan.times[-1] < end * (1.0 - GRID_SLACK):
        plan = make_plan(duration_s=end + plan.timestep_s, **choices)
    return ModelSetup(plan, names, output, np.asarray(times, dtype=float))


def run_series(plans: list[RunPlan]) -> list[tuple[dict, dict]]:
    """(time series, summary) of each plan, checked as `simulate` checks a run; a failed run
    raises RunFailure naming it."""
    from mtc_mujoco.core.invariants import check_result

    if plans[0].engine == "mujoco":
        from mtc_mujoco.engines.mujoco.batch import run_plans

        rows = run_plans(plans, want_series=True)
        out = []
        for plan, row in zip(plans, rows, strict=True):
            if row.error is not None:
                raise RunFailure(f"{_point_text(plan)}: {row.error_template or row.error}")
            assert row.timeseries is not None and row.summary is not None
            check_result(row.summary, row.timeseries, plan.params)
            out.append((row.timeseries, row.summary))
        return out
    from mtc_mujoco.engines.simulate import run_plan

    results = []
    for plan in plans:
        try:
            result = run_plan(plan)
        except RunFailure as error:
            raise RunFailure(f"{_point_text(plan)}: {error.template}") from None
        results.append((result.timeseries, result.summary))
    return results


def _point_text(plan: RunPlan) -> str:
    changed = plan.params.changed_fields()
    shown = ", ".join(f"{k}={v:.6g}" for k, v in changed.items() if isinstance(v, float))
    return f"the model run at {shown or 'Table 1'} failed"


def trial_plans(setup: ModelSetup, points: np.ndarray) -> list[RunPlan]:
    """The plans of `points` (k, p): each the base plan with its fitted values."""
    from mtc_mujoco.studies.sweep import run as sweep

    grid = [dict(zip(setup.names, map(float, x), strict=True)) for x in points]
    try:  # a point Parameters refuses, or a plan the engine refuses (a step, an invariant)
        params = [setup.params_at(x) for x in points]
        plans = sweep.variant_plans(setup.base, params, grid)
        return [_reaching(plan, float(setup.times[-1])) for plan in plans]
    except ArgumentError as error:
        raise RunFailure(f"a trial point was refused: {error.template}") from None


def _reaching(plan: RunPlan, end: float) -> RunPlan:
    """`plan`, one step longer if its grid (its own step: MuJoCo's follows the parameters'
    stability bound) would end before the last data time."""
    import dataclasses

    from mtc_mujoco.engines.registry import plan_variant

    if plan.times[-1] >= end * (1.0 - GRID_SLACK):
        return plan
    longer = dataclasses.replace(plan, duration_s=end + plan.timestep_s, duration_given=True)
    return plan_variant(longer, plan.params)


def evaluate(setup: ModelSetup, points: np.ndarray) -> np.ndarray:
    """The output at the data's times for each of `points` (k, p): a (k, n) array; the model
    runs are counted in `setup.runs`."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    series = run_series(trial_plans(setup, points))
    setup.runs += len(points)
    out = np.empty((len(points), setup.times.size))
    setup.flight_samples = []
    for i, (ts, summary) in enumerate(series):
        out[i], flight = sample_output(ts, summary, setup.output, setup.times,
                                       setup.params_at(points[i]))
        setup.flight_samples.append(flight)
    return out


def check_output(ts: dict, output: str, engine: str) -> None:
    """Refuse an output the engine's time series does not hold (naming those it does)."""
    if output not in ts or output == "time_s":
        columns = [c for c in ts if c != "time_s"]
        raise ArgumentError(
            f"the {engine} engine's time series has no <output> {output!r}; choose one of "
            f"{', '.join(columns)}"
        )


def sample_output(ts: dict, summary: dict, output: str, times: np.ndarray,
                  params: Parameters) -> tuple[np.ndarray, int]:
    """(the output at `times`, how many of them fall in flight): linear interpolation inside
    the run, `FLIGHT_RULE` after its last sample."""
    check_output(ts, output, summary.get("engine", "this"))
    t_model = np.asarray(ts["time_s"], dtype=float)
    y = np.asarray(ts[output], dtype=float)
    step = t_model[-1] - t_model[-2] if t_model.size > 1 else 1.0
    inside = times <= t_model[-1] + GRID_SLACK * step
    values = np.empty(times.size)
    values[inside] = np.interp(times[inside], t_model, y)
    flight = int(np.count_nonzero(~inside))
    if flight:
        if summary.get("takeoff_reason", "none") == "none":
            raise RunFailure(
                f"the run ended at {t_model[-1]:g} s, before the window's end {times[-1]:g} s, "
                "without a take-off"
            )
        values[~inside] = flight_values(ts, output, times[~inside] - t_model[-1], params)
    return values, flight


def flight_values(ts: dict, output: str, tau: np.ndarray, params: Parameters) -> np.ndarray:
    """The output `tau` [s] after the run's last sample, by `FLIGHT_RULE`."""
    if output in FLIGHT_ZERO:
        return np.zeros_like(tau)
    g = params.gravity_m_per_s2
    v0 = float(ts["body_velocity_m_per_s"][-1])
    if output == "body_height_m":
        return float(ts["body_height_m"][-1]) + v0 * tau - 0.5 * g * tau**2
    if output == "body_velocity_m_per_s":
        return v0 - g * tau
    return np.full_like(tau, float(ts[output][-1]))


def model_series(setup: ModelSetup, x: np.ndarray) -> tuple[dict, dict]:
    """The whole run at `x` (its time series and summary), e.g. for the fitted model's other
    columns (the estimate's tendon force)."""
    (series,) = run_series(trial_plans(setup, np.atleast_2d(x)))
    setup.runs += 1
    return series
