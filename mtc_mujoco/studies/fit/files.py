"""A fit's data files: fit.json (the numbers) and fit_timeseries.csv (data, model, residual)
as texts, and reading a fit folder back (`load_fit`). The folder, with its figure, is written
by `mtc_mujoco.studies.fit.outputs`.

fit.json's keys, with their units, are `core.study_schema.FIT_SCHEMA` (listed in the documentation);
each parameter's value, stderr and intervals are in the unit its name ends with.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import json_text
from mtc_mujoco.core.input_files import read_input_json
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.provenance import provenance
from mtc_mujoco.studies.fit.model import FLIGHT_RULE
from mtc_mujoco.studies.fit.result import FitParameter, FitResult


def _pair(value: tuple[float, float] | None) -> list[float] | None:
    return None if value is None else [float(value[0]), float(value[1])]


def parameter_dict(p: FitParameter) -> dict[str, Any]:
    """One parameter's entry of fit.json."""
    return {
        "value": p.value, "stderr": p.stderr, "ci95": _pair(p.ci95),
        "profile_ci95": _pair(p.profile_ci95), "profile_note": p.profile_note or None,
        "bootstrap_ci95": _pair(p.bootstrap_ci95), "disagreement": list(p.disagreement),
        "start": p.start, "bounds": list(p.bounds), "identifiable": p.identifiable,
        "reason": p.reason or None, "at_bound": p.at_bound,
    }


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def fit_dict(result: FitResult) -> dict[str, Any]:
    """fit.json's content (JSON-ready, no NaN: a missing interval is null)."""
    return {
        "output": result.output,
        "unit": result.unit,
        "engine": result.plan.engine,
        "scenario": result.plan.scenario,
        "pivot": result.plan.pivot,
        "timestep_s": result.plan.timestep_s,
        "window_s": list(result.window_s),
        "time_zero_s": result.time_zero_s,
        "samples": int(result.times_s.size),
        "degrees_of_freedom": result.degrees_of_freedom,
        "parameters": {n: parameter_dict(p) for n, p in result.parameters.items()},
        "correlation": {"names": result.correlation_names,
                        "matrix": np.asarray(result.correlation).tolist()},
        "adequate": result.verdict.adequate,
        "verdict": result.verdict.as_dict(),
        "residual_rms": result.residual_rms,
        "sigma": result.sigma,
        "condition_number": _finite_or_none(result.condition_number),
        "jacobian": result.jacobian,
        "bootstrap": result.bootstrap,
        "engines": result.engines.as_dict() if result.engines is not None else None,
        "model_runs": result.model_runs,
        "failures": result.failures,
        "global_pass": result.global_pass,
        "optimizer": result.optimizer,
        "events": dataclasses.asdict(result.events),
        "rest_start": result.rest,
        "weights": result.weights_label,
        "fixed": result.fixed,
        "flight_rule": FLIGHT_RULE,
        "flight_samples": result.flight_samples,
        "measurement": result.measurement.provenance(),
        "plan": result.plan.to_dict(),
        "fitted_parameters": result.params.as_dict(),
        "provenance": provenance(),
    }


def fit_json_text(result: FitResult) -> str:
    """fit.json as text."""
    return json_text(fit_dict(result))


def timeseries_text(result: FitResult) -> str:
    """fit_timeseries.csv: time_s, the data, the fitted model, data - model, the weight."""
    unit = result.unit
    columns = {
        "time_s": result.times_s,
        f"measured_{result.measurement.name}": result.data,
        f"model_{result.output}": result.model,
        f"residual_{unit}": result.data - result.model,
        "weight": result.weights,
    }
    rows = np.column_stack(list(columns.values()))
    lines = [",".join(columns)] + [",".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def load_fit(fit_dir: str | os.PathLike[str]) -> tuple[dict[str, Any], RunPlan]:
    """A fit folder's fit.json and the plan of its fitted model (engine, scenario, step and
    every parameter at the fit). ArgumentError naming the missing or unreadable file."""
    path = Path(fit_dir) / "fit.json"
    if not path.is_file():
        raise ArgumentError(f"<fit_dir> {fit_dir}: no fit.json; give a folder written by fit")
    record = read_input_json(path, "<fit_dir>")
    if not isinstance(record, dict) or not {"plan", "fitted_parameters"} <= set(record):
        raise ArgumentError(
            f"{path} is not a fit (an object with its plan and fitted_parameters); give a "
            "folder written by fit"
        )
    plan = RunPlan.from_dict(record["plan"], record["fitted_parameters"],
                             source=f"{path}'s plan")
    return record, plan


def covariance(record: dict[str, Any]) -> tuple[list[str], np.ndarray]:
    """The fit's covariance of its identifiable parameters (from fit.json's stderr and
    correlation): (names, matrix); empty where none has a Wald interval."""
    names = [n for n in record["correlation"]["names"]
             if record["parameters"][n]["stderr"] is not None]
    index = [record["correlation"]["names"].index(n) for n in names]
    corr = np.asarray(record["correlation"]["matrix"], dtype=float)[np.ix_(index, index)]
    se = np.array([record["parameters"][n]["stderr"] for n in names], dtype=float)
    return names, corr * np.outer(se, se)
