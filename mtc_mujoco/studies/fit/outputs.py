"""`fit`, `fit_trials` and `estimate` with their folders: the output set declared before any work
(the folder checked, nothing half-written), the study run, its files staged and swapped in whole.

DIR/fit.json, DIR/fit.png, DIR/fit_timeseries.csv (owner "fit"); for several trials
DIR/trials.csv, DIR/trials.png and each trial's three files under DIR/<trial>/ (owner "fit");
DIR/estimate.csv, DIR/estimate.json, DIR/estimate.png, with the fit's three files when the
estimate fitted its model itself (owner "estimate").
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import failures_at_run_time
from mtc_mujoco.studies.fit import estimate as tendon_estimate
from mtc_mujoco.studies.fit import fitting as fit_study
from mtc_mujoco.studies.fit import trials as trial_study
from mtc_mujoco.studies.fit.estimate import Estimate
from mtc_mujoco.studies.fit.figures import draw_estimate, draw_fit, draw_trials
from mtc_mujoco.studies.fit.files import fit_json_text, timeseries_text
from mtc_mujoco.studies.fit.options import PLATE_OUTPUT, EstimateOptions, FitOptions
from mtc_mujoco.studies.fit.result import FitResult

FIT_FILES = list(fit_study.FIT_FILES)
ESTIMATE_FILES = list(tendon_estimate.ESTIMATE_FILES)
TRIAL_FILES = list(trial_study.TRIAL_FILES)


def write_fit_files(result: FitResult, folder: Path) -> None:
    """fit.json, fit_timeseries.csv and fit.png of `result` into `folder`."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "fit.json").write_text(fit_json_text(result), encoding="utf-8")
    (folder / "fit_timeseries.csv").write_text(timeseries_text(result), encoding="utf-8")
    draw_fit(result, folder / "fit.png")


def check_strict(options: FitOptions, results: list[FitResult]) -> None:
    """Under `strict`, RunFailure with the first inadequate fit's verdict."""
    bad = [r for r in results if not r.adequate]
    if options.strict and bad:
        raise RunFailure(f"{bad[0].verdict.line()} (<strict>)")


def fit(data: Any, output: str = PLATE_OUTPUT, ranges: Any = None,
        spec: RunSpec | str | None = None, options: FitOptions | None = None, *,
        out: str | os.PathLike[str] | None = None, force: bool = False,
        **fields: Any) -> FitResult:
    """`mtc_mujoco.studies.fit.fitting.fit` (every argument as there) and, with `out`, its
    folder: fit.json, fit.png and fit_timeseries.csv, checked before any work (`force` replaces
    an earlier fit's files) and written only for a converged fit. Under `FitOptions.strict` an
    inadequate fit then raises RunFailure (its one-line verdict). Returns the FitResult."""
    mine, rest = FitOptions.split(fields)
    options = FitOptions.make(options, **mine)
    outputs = OutputSet(out, FIT_FILES, force, owner="fit") if out is not None else None
    result = fit_study.fit(data, output, ranges, spec, options, **rest)
    if outputs is not None:
        with failures_at_run_time(), outputs as staging:
            write_fit_files(result, staging)
    check_strict(options, [result])
    return result


def fit_trials(data: Any, output: str = PLATE_OUTPUT, ranges: Any = None,
               spec: RunSpec | str | None = None, options: FitOptions | None = None, *,
               out: str | os.PathLike[str] | None = None, force: bool = False,
               **fields: Any) -> Any:
    """Several trials fitted at once, on every core (`studies.fit.trials`), as one table (a
    pandas DataFrame, one row a trial) and, with `out`, its folder: trials.csv, trials.png and
    each trial's fit files under out/<trial>/. Under `strict` an inadequate trial then raises
    RunFailure."""
    mine, rest = FitOptions.split(fields)
    options = FitOptions.make(options, **mine)
    paths = trial_study.expand_data(data)
    names = trial_study.trial_names(paths)
    files = TRIAL_FILES + [f"{n}/{f}" for n in names for f in FIT_FILES]
    outputs = OutputSet(out, files, force, owner="fit") if out is not None else None
    fits = trial_study.fit_trials(paths, output, ranges, spec, options, **rest)
    frame = trial_study.trial_table(fits)
    if outputs is not None:
        with failures_at_run_time(), outputs as staging:
            staging = Path(staging)
            frame.to_csv(staging / "trials.csv", index=False)
            draw_trials(frame, list(fits[0][1].parameters), staging / "trials.png")
            for name, result in fits:
                write_fit_files(result, staging / name)
    check_strict(options, [r for _, r in fits])
    return frame


def estimate(data: Any, spec: RunSpec | str | None = None,
             options: EstimateOptions | None = None, ranges: Any = None, *,
             out: str | os.PathLike[str] | None = None, force: bool = False,
             **fields: Any) -> Estimate:
    """`mtc_mujoco.studies.fit.estimate.estimate` (every argument as there) and, with `out`,
    its folder: estimate.csv, estimate.json, estimate.png, and the fit's files when it fitted
    the model itself (no `fit_dir`). Returns the Estimate."""
    mine, rest = EstimateOptions.split(fields)
    options = EstimateOptions.make(options, **mine)
    names = ESTIMATE_FILES + (FIT_FILES if options.fit_dir is None else [])
    outputs = OutputSet(out, names, force, owner="estimate") if out is not None else None
    e = tendon_estimate.estimate(data, spec, options, ranges, **rest)
    if outputs is not None:
        with failures_at_run_time(), outputs as staging:
            staging = Path(staging)
            (staging / "estimate.csv").write_text(tendon_estimate.table_text(e), encoding="utf-8")
            (staging / "estimate.json").write_text(tendon_estimate.estimate_json_text(e),
                                                   encoding="utf-8")
            draw_estimate(e, staging / "estimate.png")
            if e.fit is not None:
                write_fit_files(e.fit, staging)
    return e
