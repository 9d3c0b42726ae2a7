"""A sweep's plots: a line per output for one swept parameter, a heat map for two."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.files import replacing
from mtc_mujoco.core.parameters import CHOICE_FIELDS
from mtc_mujoco.studies.sweep_csv import STRING_COLUMNS, _variant_key


def write_plots(results: list[dict], specs, outputs, out: Path) -> tuple[list[Path], str]:
    """A line plot per output for one swept parameter, a heat map for two, of the sweep's rows
    (`results`, as `sweep_store.read_results` gives them)."""
    swept = [(n, v) for n, v in specs if len(v) > 1]
    if not 1 <= len(swept) <= 2:
        return [], f"plots need one or two swept parameters ({len(swept)} swept); none written"
    if any(n in CHOICE_FIELDS for n, _ in swept):
        return [], "plots need numeric parameters (a named choice is swept); none written"
    names = [n for n, _ in specs]
    rows = {_variant_key(r, names): r for r in results}
    fixed = {n: v[0] for n, v in specs if len(v) == 1}

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    def value(combo: dict, output: str) -> float:
        row = rows.get(_variant_key({**fixed, **combo}, names))
        v = None if row is None else row.get(output)
        return float(v) if isinstance(v, float) else float("nan")

    paths = []
    for output in outputs:
        fig = Figure(figsize=(6.0, 4.2), dpi=120)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        if len(swept) == 1:
            ((name, xs),) = swept
            ax.plot(xs, [value({name: x}, output) for x in xs], marker="o")
            ax.set_xlabel(name)
            ax.set_ylabel(output)
            ax.grid(True, alpha=0.3)
        else:
            (xname, xs), (yname, ys) = swept
            grid = np.array([[value({xname: x, yname: y}, output) for x in xs] for y in ys])
            mesh = ax.pcolormesh(_edges(xs), _edges(ys), grid, shading="flat")
            fig.colorbar(mesh, ax=ax, label=output)
            ax.set_xlabel(xname)
            ax.set_ylabel(yname)
        ax.set_title(output, fontsize=10)
        fig.tight_layout()
        path = out / f"sweep_{output}.png"
        with replacing(path) as (tmp,):
            fig.savefig(tmp, format="png")
        paths.append(path)
    return paths, ""


def _edges(values) -> np.ndarray:
    """Cell edges around sorted or unsorted centres (mid-points, the ends mirrored)."""
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mids = (v[1:] + v[:-1]) / 2.0
    return np.concatenate([[2 * v[0] - mids[0]], mids, [2 * v[-1] - mids[-1]]])


def check_plot_columns(plots, columns: list[str], names: list[str]) -> None:
    """Refuse a plot of something that is not a numeric output column."""
    for column in plots or ():
        if column not in columns or column in STRING_COLUMNS or column in names:
            numeric = [c for c in columns[len(names) :] if c not in STRING_COLUMNS]
            raise ArgumentError(
                f"--plot {column!r} is not an output; choose from {', '.join(numeric)}"
            )
