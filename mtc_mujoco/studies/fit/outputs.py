"""`fit` and `estimate` with their folders: the output set declared before any work (the
folder checked, nothing half-written), the study run, its files staged and swapped in whole.

DIR/fit.json, DIR/fit.png, DIR/fit_timeseries.csv (owner "fit"); DIR/estimate.csv,
DIR/estimate.json, DIR/estimate.png, with the fit's three files when the estimate fitted its
model itself (owner "estimate").
"""

from __future__ import annotations

import os
from pathlib import Path

from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.core.validation import failures_at_run_time
from mtc_mujoco.studies.fit import estimate as tendon_estimate
from mtc_mujoco.studies.fit import fitting as fit_study
from mtc_mujoco.studies.fit.figures import draw_estimate, draw_fit
from mtc_mujoco.studies.fit.files import fit_json_text, timeseries_text

FIT_FILES = list(fit_study.FIT_FILES)
ESTIMATE_FILES = list(tendon_estimate.ESTIMATE_FILES)


def write_fit_files(result, folder: Path) -> None:
    """fit.json, fit_timeseries.csv and fit.png of `result` into `folder`."""
    folder = Path(folder)
    (folder / "fit.json").write_text(fit_json_text(result), encoding="utf-8")
    (folder / "fit_timeseries.csv").write_text(timeseries_text(result), encoding="utf-8")
    draw_fit(result, folder / "fit.png")


def fit(data, output: str, ranges, *, out: str | os.PathLike | None = None,
        force: bool = False, **options):
    """`mtc_mujoco.studies.fit.fitting.fit` (every option as there) and, with `out`, its folder:
    fit.json, fit.png and fit_timeseries.csv, checked before any work (`force` replaces an
    earlier fit's files) and written only for a converged fit. Returns the FitResult."""
    outputs = OutputSet(out, FIT_FILES, force, owner="fit") if out is not None else None
    result = fit_study.fit(data, output, ranges, **options)
    if outputs is not None:
        with failures_at_run_time(), outputs as staging:
            write_fit_files(result, staging)
    return result


def estimate(data, *, out: str | os.PathLike | None = None, force: bool = False, **options):
    """`mtc_mujoco.studies.fit.estimate.estimate` (every option as there) and, with `out`,
    its folder: estimate.csv, estimate.json, estimate.png, and the fit's files when it fitted
    the model itself (no `fit_dir`). Returns the Estimate."""
    names = ESTIMATE_FILES + (FIT_FILES if options.get("fit_dir") is None else [])
    outputs = OutputSet(out, names, force, owner="estimate") if out is not None else None
    e = tendon_estimate.estimate(data, **options)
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
