"""Many trials at once: each file fitted as `fit` fits one, on every core, and one table of
their values and intervals (`trial_table`, a pandas DataFrame; trials.csv and trials.png).

Every file is read before any fit, so a bad one is refused before the work; a trial whose fit
fails ends the call naming the trial. Each worker fits its trials one after another (a
bootstrap inside a trial then runs on that worker alone).
"""

from __future__ import annotations

import dataclasses
import glob
from pathlib import Path
from typing import Any

from mtc_mujoco.core.errors import ArgumentError, MtcError, RunFailure
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, FitOptions
from mtc_mujoco.studies.fit.result import FitResult

TRIAL_FILES = ["trials.csv", "trials.png"]
GLOB_CHARACTERS = set("*?[")


def expand_data(data: Any) -> list[Path]:
    """The files of `data` (paths or glob patterns, in order, each file once)."""
    items = [data] if isinstance(data, str | Path) else list(data)
    found: list[Path] = []
    for item in items:
        text = str(item)
        matches = sorted(glob.glob(text)) if GLOB_CHARACTERS & set(text) else [text]
        if not matches:
            raise ArgumentError(f"<data> {text} matches no file")
        found += [Path(m) for m in matches if Path(m) not in found]
    return found


def trial_names(paths: list[Path]) -> list[str]:
    """Each file's name without suffix, numbered where two share one."""
    stems = [p.stem for p in paths]
    return [s if stems.count(s) == 1 else f"{s}-{i + 1}" for i, s in enumerate(stems)]


def _fit_path(path: Path, output: str, ranges: Any, spec: RunSpec | str | None,
              options: FitOptions) -> FitResult:
    from mtc_mujoco.studies.fit.fitting import fit

    try:
        return fit(path, output, ranges, spec, options)
    except MtcError as error:
        kind = ArgumentError if isinstance(error, ArgumentError) else RunFailure
        raise kind(f"trial {path}: {error.template}") from None


def fit_trials(data: Any, output: str = PLATE_OUTPUT, ranges: Any = None,
               spec: RunSpec | str | None = None, options: FitOptions | None = None,
               **fields: Any) -> list[tuple[str, FitResult]]:
    """(trial name, FitResult) of each file of `data` (`expand_data`), fitted as `fit` fits
    one, on `options.workers` processes (default one per core)."""
    from mtc_mujoco.studies.fit.bootstrap import default_workers
    from mtc_mujoco.studies.fit.trial import read_data

    mine, rest = FitOptions.split(fields)
    options = FitOptions.make(options, **mine)
    paths = expand_data(data)
    for path in paths:  # every file read (and refused) before any fit
        try:
            read_data(path, options)
        except ArgumentError as error:
            raise ArgumentError(f"trial {path}: {error.template}") from None
    if rest:
        from mtc_mujoco.studies.fit.fitting import fit_spec

        spec = fit_spec(spec, output, dict(rest))
    workers = min(default_workers(options.workers), len(paths))
    inner = dataclasses.replace(options, workers=1)
    if workers <= 1:
        results = [_fit_path(p, output, ranges, spec, inner) for p in paths]
    else:
        from mtc_mujoco.studies.sweep.workers import executor

        n = len(paths)
        with executor(workers) as pool:
            results = list(pool.map(_fit_path, paths, [output] * n, [ranges] * n, [spec] * n,
                                    [inner] * n))
    return list(zip(trial_names(paths), results, strict=True))


def _ends(interval: tuple[float, float] | None) -> tuple[float | None, float | None]:
    return (None, None) if interval is None else (interval[0], interval[1])


def trial_table(fits: list[tuple[str, FitResult]]) -> Any:
    """One row a trial: its name and file, engine, verdict (adequate, residual RMS, noise,
    their ratio), and each parameter's value, stderr and Wald, profile and bootstrap ends
    (empty where a kind was not given)."""
    import pandas as pd

    rows = []
    for name, r in fits:
        row: dict[str, Any] = {"trial": name, "source": r.measurement.source,
                               "engine": r.plan.engine, "adequate": r.adequate,
                               "residual_rms": r.residual_rms, "noise": r.verdict.noise,
                               "residual_rms_over_noise": r.verdict.ratio,
                               "samples": int(r.times_s.size)}
        for p in r.parameters.values():
            row[p.name] = p.value
            row[f"{p.name}_stderr"] = p.stderr
            for kind, interval in (("wald", p.ci95), ("profile", p.profile_ci95),
                                   ("bootstrap", p.bootstrap_ci95)):
                row[f"{p.name}_{kind}_low"], row[f"{p.name}_{kind}_high"] = _ends(interval)
        rows.append(row)
    return pd.DataFrame(rows)
