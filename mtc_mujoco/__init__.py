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
- `read_measurement(path, ...)`: a recorded trace (CSV, OpenSim .mot/.sto, C3D) as a
  `Measurement` in SI units;
- `fit(data, output, ranges, ...)`: chosen `Parameters` fields fitted to a measured trace, a
  `FitResult` (values, standard errors, 95 % intervals, correlation);
- `estimate(data, ...)`: the tendon force a force-plate trace implies under the ankle pivot and
  under the toe-pivot model, an `Estimate`;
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
    from mtc_mujoco.core.measurement import Measurement
    from mtc_mujoco.core.measurement_readers import read_measurement
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.core.plan import RunPlan
    from mtc_mujoco.core.results import BatchRow, Result, load
    from mtc_mujoco.core.schema import SUMMARY_SCHEMA, SummaryKey
    from mtc_mujoco.engines.mujoco.model import build_model, build_spec
    from mtc_mujoco.engines.registry import make_plan
    from mtc_mujoco.engines.simulate import run_plan, simulate
    from mtc_mujoco.outputs.figures import write_figures as figures
    from mtc_mujoco.outputs.fit_outputs import estimate, fit
    from mtc_mujoco.outputs.optimal_outputs import optimize
    from mtc_mujoco.outputs.rendering import render_clip
    from mtc_mujoco.outputs.viewer import view
    from mtc_mujoco.studies.compare import Comparison, compare
    from mtc_mujoco.studies.fit import FitResult
    from mtc_mujoco.studies.sensitivity import run_sensitivity as sensitivity
    from mtc_mujoco.studies.sweep import run_sweep as sweep
    from mtc_mujoco.studies.tendon_estimate import Estimate

    __version__: str
    """The installed package's version (PEP 440), as `mtc-mujoco --version` prints it."""

_ERRORS = "mtc_mujoco.core.errors"
# public name -> (module, attribute), loaded on first use
_LAZY = {
    "EquationOneDrive": ("mtc_mujoco.core.drive", "EquationOneDrive"),
    "TableDrive": ("mtc_mujoco.core.drive", "TableDrive"),
    "read_drive": ("mtc_mujoco.core.drive_files", "read_drive"),
    **{name: (_ERRORS, name) for name in (
        "ArgumentError", "MissingDependency", "MtcError", "ResultRefused", "RunFailure",
        "SimulationDiverged", "UnsupportedRun")},
    "Measurement": ("mtc_mujoco.core.measurement", "Measurement"),
    "read_measurement": ("mtc_mujoco.core.measurement_readers", "read_measurement"),
    "Parameters": ("mtc_mujoco.core.parameters", "Parameters"),
    "RunPlan": ("mtc_mujoco.core.plan", "RunPlan"),
    "BatchRow": ("mtc_mujoco.core.results", "BatchRow"),
    "Result": ("mtc_mujoco.core.results", "Result"),
    "load": ("mtc_mujoco.core.results", "load"),
    "SUMMARY_SCHEMA": ("mtc_mujoco.core.schema", "SUMMARY_SCHEMA"),
    "SummaryKey": ("mtc_mujoco.core.schema", "SummaryKey"),
    "make_plan": ("mtc_mujoco.engines.registry", "make_plan"),
    "run_plan": ("mtc_mujoco.engines.simulate", "run_plan"),
    "simulate": ("mtc_mujoco.engines.simulate", "simulate"),
    "estimate": ("mtc_mujoco.outputs.fit_outputs", "estimate"),
    "fit": ("mtc_mujoco.outputs.fit_outputs", "fit"),
    "Comparison": ("mtc_mujoco.studies.compare", "Comparison"),
    "compare": ("mtc_mujoco.studies.compare", "compare"),
    "FitResult": ("mtc_mujoco.studies.fit", "FitResult"),
    "sensitivity": ("mtc_mujoco.studies.sensitivity", "run_sensitivity"),
    "sweep": ("mtc_mujoco.studies.sweep", "run_sweep"),
    "Estimate": ("mtc_mujoco.studies.tendon_estimate", "Estimate"),
    "build_model": ("mtc_mujoco.engines.mujoco.model", "build_model"),
    "build_spec": ("mtc_mujoco.engines.mujoco.model", "build_spec"),
    "render_clip": ("mtc_mujoco.outputs.rendering", "render_clip"),
    "figures": ("mtc_mujoco.outputs.figures", "write_figures"),
    "view": ("mtc_mujoco.outputs.viewer", "view"),
    "optimize": ("mtc_mujoco.outputs.optimal_outputs", "optimize"),
}

__all__ = [
    "ArgumentError",
    "BatchRow",
    "Comparison",
    "EquationOneDrive",
    "Estimate",
    "FitResult",
    "Measurement",
    "MissingDependency",
    "MtcError",
    "Parameters",
    "Result",
    "ResultRefused",
    "RunFailure",
    "RunPlan",
    "SUMMARY_SCHEMA",
    "SimulationDiverged",
    "SummaryKey",
    "TableDrive",
    "UnsupportedRun",
    "__version__",
    "build_model",
    "build_spec",
    "compare",
    "estimate",
    "fit",
    "figures",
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


def __getattr__(name: str):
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
