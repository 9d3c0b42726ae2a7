"""A sensitivity analysis's files and table: sensitivity.csv, the bar chart sensitivity.png,
and the indices as aligned text."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mtc_mujoco.core.files import replacing
from mtc_mujoco.core.labels import axis_label, unit_of
from mtc_mujoco.core.palette import OKABE_ITO
from mtc_mujoco.studies.sensitivity.design import COLUMNS, SensitivityRow

CSV_NAME = "sensitivity.csv"
PLOT_NAME = "sensitivity.png"


def write_table(path: Path, method: str, rows: Sequence[SensitivityRow]) -> None:
    """sensitivity.csv: output, parameter and the method's indices, floats written with repr."""
    columns = ["output", "parameter", *COLUMNS[method]]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        cells = row.as_dict()
        writer.writerow([cells[c] if isinstance(cells[c], str) else repr(cells[c])
                         for c in columns])
    with replacing(path) as (tmp,):
        Path(tmp).write_text(buffer.getvalue())


def write_chart(path: Path, method: str, rows: Sequence[SensitivityRow],
                outputs: Sequence[str], names: Sequence[str], title: str) -> None:
    """The indices as bars, one panel per output, a bar pair per parameter."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.2 + 1.1 * len(names), 2.6 * len(outputs) + 0.6), dpi=110)
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(outputs), 1, squeeze=False)[:, 0]
    x = np.arange(len(names))
    for ax, output in zip(axes, outputs, strict=True):
        mine = {r.parameter: r.indices for r in rows if r.output == output}

        def get(column: str, mine: dict[str, dict[str, float]] = mine) -> np.ndarray:
            return np.array([mine[n][column] for n in names])

        first, second = OKABE_ITO["blue"], OKABE_ITO["orange"]
        if method == "sobol":
            ax.bar(x - 0.2, get("S1"), 0.4, yerr=get("S1_conf"), color=first,
                   label="S1 (first order)")
            ax.bar(x + 0.2, get("ST"), 0.4, yerr=get("ST_conf"), color=second, label="ST (total)")
            ax.set_ylabel("Sobol' index")
        else:
            unit = unit_of(output)  # mu* and sigma are in the output's own unit
            ax.bar(x - 0.2, get("mu_star"), 0.4, yerr=get("mu_star_conf"), color=first,
                   label="μ* (mean |elementary effect|)")
            ax.bar(x + 0.2, get("sigma"), 0.4, color=second, label="σ (its spread)")
            ax.set_ylabel(f"elementary effect [{unit}]" if unit else "elementary effect")
        ax.set_title(axis_label(output), fontsize=9)
        ax.set_xticks(x, [axis_label(n) for n in names], fontsize=7, rotation=15)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    with replacing(path) as (tmp,):
        fig.savefig(tmp, format="png")


def format_rows(rows: Sequence[SensitivityRow]) -> str:
    """The sensitivity table as aligned text."""
    if not rows:
        return ""
    stats = list(rows[0].indices)
    lines = [f"{'output':28} {'parameter':28} " + " ".join(f"{c:>12}" for c in stats)]
    for row in rows:
        cells = " ".join(f"{row.indices[c]:12.4g}" for c in stats)
        lines.append(f"{row.output:28} {row.parameter:28} {cells}")
    return "\n".join(lines)
