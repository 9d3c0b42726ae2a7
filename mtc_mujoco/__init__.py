"""mtc_mujoco: bond-graph and MuJoCo reproduction of a muscle-tendon jump model.

The public API, each callable any number of times:

- `Parameters`: Table 1, Eq. 1 and the MuJoCo-only choices (a frozen dataclass);
- `simulate(scenario, engine, ...)`: one run of any engine, a `Result` (summary, time series,
  `Result.to_dataframe()`, `Result.summary_frame()`, the `RunPlan` that made it);
- `make_plan(scenario, engine, ...)` and `run_plan(plan)`: the same in two steps;
- `read_drive(source, ...)`, `TableDrive`, `EquationOneDrive`: the muscle's drive, Eq. 1 or a
  table (a file, a pandas DataFrame or Series, arrays), which ``simulate(..., drive=...)``
  and the studies take;
- `load(run_dir)`: a run folder written by `Result.write` (or ``simulate --out``), back as a
  `Result`;
- `compare(scenario, ...)`: the engines side by side with stated tolerances;
- `sweep(scenario, engine, specs, out, ...)`: a resumable parameter sweep (sweep.csv);
- `sensitivity(scenario, engine, method, ranges, samples, outputs, out, ...)`: Sobol' or
  Morris indices;
- `RunSpec`: one run's choices as asked, which `simulate`, `make_plan`, `compare`, `sweep`,
  `sensitivity`, `render_clip` and `view` take in place of the scenario and its keywords;
  `SweepOptions`, `SensitivityOptions`, `CompareOptions`: a study's options in one object;
- `read_measurement(path, ...)`: a recorded trace (CSV, OpenSim .mot/.sto, C3D) as a
  `Measurement` in SI units;
- `fit(data, output, ranges, spec, options)`: chosen `Parameters` fields fitted to a measured
  trace, a `FitResult` (values; Wald, profile and bootstrap 95 % intervals; correlation; the
  verdict on the model), its choices a `FitOptions`; `fit_trials(files, ...)`: several trials
  at once, a pandas DataFrame of their values and intervals;
- `jump_metrics(data, ...)`: a force-plate jump's events (quiet stance, onset, take-off,
  landing) and metrics (body weight, take-off velocity, jump heights, peak force, rate of force
  development, peak power), a `JumpMetrics` holding its `JumpEvents`, by the rules of a
  `JumpOptions`;
- `estimate(data, ...)`: the tendon force a force-plate trace implies under the ankle pivot and
  under the toe-pivot model, an `Estimate` (its choices an `EstimateOptions`);
- `build_model(scenario, params)`, `build_spec(scenario, params)`: the MuJoCo model;
- `optimize(out, goal, curves, mesh, ...)`: the optimal free jump with the Hill muscle (direct
  collocation with CasADi and IPOPT, the optional extra ``optimal``), replayed through the bond
  graph and MuJoCo, written as optimal.json, optimal_timeseries.csv and optimal.png;
- `render_clip(result=None, ...)`: an offscreen clip of a MuJoCo run; `view(...)`: the live
  viewer; `figures(out, dpi, formats)`: the paper's figures (PNG, SVG, PDF);
- `SUMMARY_SCHEMA`: every summary key with its unit and meaning;
- the errors: `MtcError` and its subclasses (`ArgumentError`, `UnsupportedRun`, `RunFailure`,
  `MissingDependency`, `SimulationDiverged`, `ResultRefused`);
- `__version__`.

Importing the package imports none of these: each name is loaded on first use, so that the
command line starts without numpy, mujoco or matplotlib, and mujoco is imported only when a
name needs it (MUJOCO_GL is read at that import).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # every name is loaded on first use; here for type checkers and IDEs
    from mtc_mujoco.core.drive import EquationOneDrive, TableDrive
    from mtc_mujoco.core.drive_files import read_drive
    from mtc_mujoco.core.errors import (
        ArgumentError,
        MissingDependency,
        MtcError,
        ResultRefused,
        RunFailure,
        SimulationDiverged,
        UnsupportedRun,
    )
    from mtc_mujoco.core.jump_events import JumpEvents
    from mtc_mujoco.core.jump_metrics import JumpMetrics, jump_metrics
    from mtc_mujoco.core.jump_options import JumpOptions
    from mtc_mujoco.core.measurement import Measurement
    from mtc_mujoco.core.measurement_readers import read_measurement
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.core.plan import RunPlan
    from mtc_mujoco.core.results import BatchRow, Result, load
    from mtc_mujoco.core.schema import SUMMARY_SCHEMA, SummaryKey
    from mtc_mujoco.core.spec import RunSpec
    from mtc_mujoco.engines.mujoco.model import build_model, build_spec
    from mtc_mujoco.engines.registry import make_plan
    from mtc_mujoco.engines.simulate import run_plan, simulate
    from mtc_mujoco.outputs.main_job import write_figures as figures
    from mtc_mujoco.outputs.rendering import render_clip
    from mtc_mujoco.outputs.study_clips import optimize
    from mtc_mujoco.outputs.viewer import view
    from mtc_mujoco.studies.compare.engines import Comparison, compare
    from mtc_mujoco.studies.compare.options import CompareOptions
    from mtc_mujoco.studies.fit.estimate import Estimate
    from mtc_mujoco.studies.fit.options import EstimateOptions, FitOptions
    from mtc_mujoco.studies.fit.outputs import estimate, fit, fit_trials
    from mtc_mujoco.studies.fit.result import FitResult
    from mtc_mujoco.studies.sensitivity.analysis import run_sensitivity as sensitivity
    from mtc_mujoco.studies.sensitivity.options import SensitivityOptions
    from mtc_mujoco.studies.sweep.options import SweepOptions
    from mtc_mujoco.studies.sweep.run import run_sweep as sweep

    __version__: str
    """The installed package's version (PEP 440), as `mtc-mujoco --version` prints it."""

# public name -> (module, attribute), loaded on first use
_LAZY = {
    "EquationOneDrive": ("mtc_mujoco.core.drive", "EquationOneDrive"),
    "TableDrive": ("mtc_mujoco.core.drive", "TableDrive"),
    "read_drive": ("mtc_mujoco.core.drive_files", "read_drive"),
    "ArgumentError": ("mtc_mujoco.core.errors", "ArgumentError"),
    "MissingDependency": ("mtc_mujoco.core.errors", "MissingDependency"),
    "MtcError": ("mtc_mujoco.core.errors", "MtcError"),
    "ResultRefused": ("mtc_mujoco.core.errors", "ResultRefused"),
    "RunFailure": ("mtc_mujoco.core.errors", "RunFailure"),
    "SimulationDiverged": ("mtc_mujoco.core.errors", "SimulationDiverged"),
    "UnsupportedRun": ("mtc_mujoco.core.errors", "UnsupportedRun"),
    "JumpEvents": ("mtc_mujoco.core.jump_events", "JumpEvents"),
    "JumpMetrics": ("mtc_mujoco.core.jump_metrics", "JumpMetrics"),
    "jump_metrics": ("mtc_mujoco.core.jump_metrics", "jump_metrics"),
    "JumpOptions": ("mtc_mujoco.core.jump_options", "JumpOptions"),
    "Measurement": ("mtc_mujoco.core.measurement", "Measurement"),
    "read_measurement": ("mtc_mujoco.core.measurement_readers", "read_measurement"),
    "Parameters": ("mtc_mujoco.core.parameters", "Parameters"),
    "RunPlan": ("mtc_mujoco.core.plan", "RunPlan"),
    "BatchRow": ("mtc_mujoco.core.results", "BatchRow"),
    "Result": ("mtc_mujoco.core.results", "Result"),
    "load": ("mtc_mujoco.core.results", "load"),
    "SUMMARY_SCHEMA": ("mtc_mujoco.core.schema", "SUMMARY_SCHEMA"),
    "SummaryKey": ("mtc_mujoco.core.schema", "SummaryKey"),
    "RunSpec": ("mtc_mujoco.core.spec", "RunSpec"),
    "make_plan": ("mtc_mujoco.engines.registry", "make_plan"),
    "run_plan": ("mtc_mujoco.engines.simulate", "run_plan"),
    "simulate": ("mtc_mujoco.engines.simulate", "simulate"),
    "Comparison": ("mtc_mujoco.studies.compare.engines", "Comparison"),
    "compare": ("mtc_mujoco.studies.compare.engines", "compare"),
    "CompareOptions": ("mtc_mujoco.studies.compare.options", "CompareOptions"),
    "Estimate": ("mtc_mujoco.studies.fit.estimate", "Estimate"),
    "FitResult": ("mtc_mujoco.studies.fit.result", "FitResult"),
    "EstimateOptions": ("mtc_mujoco.studies.fit.options", "EstimateOptions"),
    "FitOptions": ("mtc_mujoco.studies.fit.options", "FitOptions"),
    "estimate": ("mtc_mujoco.studies.fit.outputs", "estimate"),
    "fit": ("mtc_mujoco.studies.fit.outputs", "fit"),
    "fit_trials": ("mtc_mujoco.studies.fit.outputs", "fit_trials"),
    "sensitivity": ("mtc_mujoco.studies.sensitivity.analysis", "run_sensitivity"),
    "SensitivityOptions": ("mtc_mujoco.studies.sensitivity.options", "SensitivityOptions"),
    "SweepOptions": ("mtc_mujoco.studies.sweep.options", "SweepOptions"),
    "sweep": ("mtc_mujoco.studies.sweep.run", "run_sweep"),
    "build_model": ("mtc_mujoco.engines.mujoco.model", "build_model"),
    "build_spec": ("mtc_mujoco.engines.mujoco.model", "build_spec"),
    "render_clip": ("mtc_mujoco.outputs.rendering", "render_clip"),
    "figures": ("mtc_mujoco.outputs.main_job", "write_figures"),
    "view": ("mtc_mujoco.outputs.viewer", "view"),
    "optimize": ("mtc_mujoco.outputs.study_clips", "optimize"),
}

__all__ = [
    "ArgumentError",
    "BatchRow",
    "CompareOptions",
    "Comparison",
    "EquationOneDrive",
    "Estimate",
    "EstimateOptions",
    "FitOptions",
    "FitResult",
    "JumpEvents",
    "JumpMetrics",
    "JumpOptions",
    "Measurement",
    "MissingDependency",
    "MtcError",
    "Parameters",
    "Result",
    "ResultRefused",
    "RunFailure",
    "RunPlan",
    "RunSpec",
    "SUMMARY_SCHEMA",
    "SensitivityOptions",
    "SimulationDiverged",
    "SummaryKey",
    "SweepOptions",
    "TableDrive",
    "UnsupportedRun",
    "__version__",
    "build_model",
    "build_spec",
    "compare",
    "estimate",
    "fit",
    "fit_trials",
    "figures",
    "jump_metrics",
    "load",
    "make_plan",
    "optimize",
    "read_measurement",
    "read_drive",
    "render_clip",
    "run_plan",
    "sensitivity",
    "simulate",
    "sweep",
    "view",
]


def __getattr__(name: str) -> object:
    """Load a public name on first use and keep it in the package's namespace."""
    if name == "__version__":
        from mtc_mujoco.core.provenance import package_version

        value: object = package_version()
    elif name in _LAZY:
        module_name, attribute = _LAZY[name]
        value = getattr(importlib.import_module(module_name), attribute)
    else:
        raise AttributeError(f"module 'mtc_mujoco' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
