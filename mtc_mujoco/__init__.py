"""mtc_mujoco: bond-graph and MuJoCo reproduction of a muscle-tendon jump model.

The public API, each callable any number of times:

- `Parameters`: Table 1, Eq. 1 and the MuJoCo-only choices (a frozen dataclass);
- `simulate(scenario, engine, ...)`: one run of any engine, a `Result` (summary, time series,
  `Result.to_dataframe()`);
- `build_model(scenario, ...)`, `build_spec(params, scenario, ...)`: the MuJoCo model;
- `compare(scenario, ...)`: the engines side by side with stated tolerances;
- `sweep(engine, scenario, specs, out, ...)`: a resumable parameter sweep (sweep.csv);
- `render_clip(result=None, **options)`: an offscreen clip of a MuJoCo run;
- `__version__`.

They are loaded on first use so that importing the package does not import mujoco
(MUJOCO_GL is read at that import).
"""

from __future__ import annotations

import importlib

from mtc_mujoco.core.provenance import package_version

__version__ = package_version()

# public name -> (module, attribute)
_PUBLIC = {
    "Parameters": ("mtc_mujoco.core.parameters", "Parameters"),
    "simulate": ("mtc_mujoco.engines.simulate", "simulate"),
    "build_model": ("mtc_mujoco.engines.mujoco.model", "build_model"),
    "build_spec": ("mtc_mujoco.engines.mujoco.model", "build_spec"),
    "compare": ("mtc_mujoco.studies.compare", "compare"),
    "sweep": ("mtc_mujoco.studies.sweep", "run_sweep"),
    "render_clip": ("mtc_mujoco.outputs.rendering", "render_clip"),
}
__all__ = [*_PUBLIC, "__version__"]


def __getattr__(name: str):
    """Load a public name on first use and keep it in the package's namespace.

    The module is imported with importlib and the function is written into globals() after
    the import: importing `mtc_mujoco.engines.simulate` would otherwise leave nothing to
    shadow, but a submodule named like its function (e.g. a future `mtc_mujoco.simulate`)
    is bound on the package by the import system, and the second look-up would find the
    module instead of the function.
    """
    if name not in _PUBLIC:
        raise AttributeError(f"module 'mtc_mujoco' has no attribute {name!r}")
    module_name, attribute = _PUBLIC[name]
    value = getattr(importlib.import_module(module_name), attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
