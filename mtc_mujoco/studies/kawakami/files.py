"""The Kawakami study's files: kawakami.json (every reading, the measured values with their
source), kawakami.png (the model's band and the presets beside the measured mean +- SD) and the
printed table; written as one output set (`core.transactions.OutputSet`)."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import Any

from mtc_mujoco.core.palette import OKABE_ITO
from mtc_mujoco.core.presets import PELTONEN_2010
from mtc_mujoco.core.transactions import OutputSet
from mtc_mujoco.studies.kawakami.measured import ELONGATION, FORCE, MEASURED, MeasuredBand
from mtc_mujoco.studies.kawakami.protocol import MOVEMENT_LABELS, MOVEMENTS
from mtc_mujoco.studies.kawakami.study import (
    PEAKS,
    KawakamiStudy,
    MovementReading,
    PresetRun,
    preset_values,
)

JSON_NAME = "kawakami.json"
FIGURE_NAME = "kawakami"
FILES = [JSON_NAME, f"{FIGURE_NAME}.png"]


def _movement_dict(reading: MovementReading) -> dict[str, Any]:
    out: dict[str, Any] = {
        "tendon_force_peak_N": reading.tendon_force_peak_N,
        "tendon_elongation_peak_mm": reading.tendon_elongation_peak_mm,
        "plantar_flexion": dataclasses.asdict(reading.phase),
        "inside_measured_band": {peak: dataclasses.asdict(inside)
                                 for peak, inside in reading.inside_measured_band.items()},
    }
    if reading.dorsiflexion is not None:
        out["before_plantar_flexion"] = dataclasses.asdict(reading.dorsiflexion)
    return out


def _run_dict(run: PresetRun) -> dict[str, Any]:
    return {
        "engine": run.engine,
        "parameters_set": preset_values(run.preset),
        "maximal_foot_force_N": run.maximal_foot_force_N,
        "load_N": run.load_N,
        "movements": {m: _movement_dict(r) for m, r in run.movements.items()},
        "not_run": run.failures,
    }


def _measured_dict(band: MeasuredBand) -> dict[str, Any]:
    return {"key": band.key, "value": band.value, "low": band.low, "high": band.high,
            "spread": band.spread, "source": band.source}


def study_dict(study: KawakamiStudy) -> dict[str, Any]:
    """kawakami.json's content: the options, the measured values, which peaks, each preset's
    movements (the options' engine and the bond graph's), the band."""
    out: dict[str, Any] = {
        "options": study.options.as_dict(),
        "measured": {name: _measured_dict(band) for name, band in MEASURED.items()},
        "peaks": PEAKS,
        "presets": {name: _run_dict(run) for name, run in study.runs.items()},
    }
    if study.graph:
        out["bondgraph"] = {name: _run_dict(run) for name, run in study.graph.items()}
    if study.band is not None:
        out["band"] = dataclasses.asdict(study.band) | {"source": PELTONEN_2010,
                                                        "peaks": "over_the_run"}
    return out


def study_json(study: KawakamiStudy) -> str:
    """kawakami.json's text (no NaN: a reading that is not a number is refused)."""
    return json.dumps(study_dict(study), indent=2, allow_nan=False) + "\n"


TABLE_HEAD = ("preset", "movement", "peak force, run [N]", "peak force, PF [N]",
              "peak elongation, run [mm]", "peak elongation, PF [mm]",
              "force in the measured band, run / PF", "elongation in it, run / PF")
PEAKS_LINE = ("run: the peak over the run (its window, pi/omega); PF: in plantar flexion (the "
              "foot angle's minimum to its maximum)")
YES = {True: "yes", False: "no"}


def table_rows(study: KawakamiStudy) -> list[tuple[str, ...]]:
    """The peaks' table (`TABLE_HEAD`'s columns): each preset and movement, the band's rows
    and the measured values' row; the command prints it, the report writes it as markdown."""
    rows: list[tuple[str, ...]] = []
    for name, run in study.runs.items():
        for movement in MOVEMENTS:
            r = run.movements.get(movement)
            if r is None:
                rows.append((name, MOVEMENT_LABELS[movement], "not run", "", "", "", "", ""))
                continue
            over, inside = (r.inside_measured_band[k] for k in ("over_the_run",
                                                                "in_plantar_flexion"))
            rows.append((name, MOVEMENT_LABELS[movement], f"{r.tendon_force_peak_N:.0f}",
                         f"{r.phase.peak_achilles_force_N:.0f}",
                         f"{r.tendon_elongation_peak_mm:.1f}",
                         f"{r.phase.peak_tendon_elongation_mm:.1f}",
                         f"{YES[over.force]} / {YES[inside.force]}",
                         f"{YES[over.elongation]} / {YES[inside.elongation]}"))
    band = study.band
    if band is not None:
        for m in MOVEMENTS:
            f, e = band.force_N[m], band.elongation_mm[m]
            rows.append((f"band, in-vivo sources ({band.samples - band.failed} draws, 16-84 %)",
                         MOVEMENT_LABELS[m],
                         f"{f.p16:.0f}-{f.p84:.0f} (median {f.p50:.0f})", "",
                         f"{e.p16:.1f}-{e.p84:.1f} (median {e.p50:.1f})", "", "", ""))
    rows.append(("Kawakami et al. 2002, as the paper quotes", "not stated", FORCE.spread, "",
                 ELONGATION.spread, "", "", ""))
    return rows


def format_table(study: KawakamiStudy) -> str:
    """The printed table (`table_rows`), aligned, under a line saying which peaks and engine."""
    rows = [TABLE_HEAD, *table_rows(study)]
    widths = [max(len(row[k]) for row in rows) for k in range(len(TABLE_HEAD))]
    lines = [f"Kawakami's protocol, {ENGINE_WORDS.get(study.options.engine)}. {PEAKS_LINE}. "
             f"Measured: {FORCE.source}."]
    lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
              for row in rows]
    return "\n".join(lines)


ENGINE_WORDS = {"mujoco": "MuJoCo", "bondgraph": "bond graph"}


def draw(study: KawakamiStudy, fig: Any) -> None:
    """Peak tendon force and elongation over the run, NoCM and CM: the measured mean +- SD (a
    shaded band, the same for both movements: the paper does not say which), the model's band
    (16-84 %, median marked) and each preset's run (filled: the options' engine; open: the
    bond graph)."""
    axes = fig.subplots(1, 2)
    colours = [OKABE_ITO[c] for c in ("blue", "vermillion", "bluish_green", "reddish_purple")]
    for ax, measured, key, band_of, label in (
        (axes[0], FORCE, "tendon_force_peak_N", "force_N", "peak tendon force over the run [N]"),
        (axes[1], ELONGATION, "tendon_elongation_peak_mm", "elongation_mm",
         "peak tendon elongation over the run [mm]"),
    ):
        ax.axhspan(measured.low, measured.high, color=OKABE_ITO["sky_blue"], alpha=0.25)
        ax.axhline(measured.value, color=OKABE_ITO["sky_blue"], lw=1.2)
        ax.set_title(f"shaded: Kawakami et al. 2002, {measured.spread}", fontsize=9)
        for x, movement in enumerate(MOVEMENTS):
            if study.band is not None:
                stats = getattr(study.band, band_of)[movement]
                ax.errorbar([x - 0.2], [stats.p50], yerr=[[stats.p50 - stats.p16],
                                                          [stats.p84 - stats.p50]],
                            fmt="s", color=OKABE_ITO["black"], capsize=5,
                            label="the model's band, in-vivo sources (16-84 %, median)")
            for k, (name, run) in enumerate(study.runs.items()):
                _mark(ax, x + 0.1 * k, run, movement, key, colours[k % 4], True)
                if name in study.graph:
                    _mark(ax, x + 0.1 * k + 0.05, study.graph[name], movement, key,
                          colours[k % 4], False)
        ax.set_xticks(range(len(MOVEMENTS)), [MOVEMENT_LABELS[m] for m in MOVEMENTS])
        ax.set_xlim(-0.6, len(MOVEMENTS) - 0.4)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))  # one entry per run, not per movement
    fig.legend(list(unique.values()), list(unique), loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("Kawakami's protocol: the model beside the measured values")


def _mark(ax: Any, x: float, run: PresetRun, movement: str, key: str, colour: str,
          filled: bool) -> None:
    reading = run.movements.get(movement)
    if reading is None:
        return
    ax.plot([x], [getattr(reading, key)], "o", color=colour, mfc=colour if filled else "none",
            label=f"{run.preset} preset ({ENGINE_WORDS.get(run.engine, run.engine)})")


def write_figure(study: KawakamiStudy, path: Path) -> None:
    """kawakami.png at ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 6.0), dpi=110)
    FigureCanvasAgg(fig)
    draw(study, fig)
    fig.tight_layout(rect=(0.0, 0.1, 1.0, 1.0))  # room for the legend below
    fig.savefig(path, format="png", metadata={"Software": None})


def write_files(study: KawakamiStudy, outputs: OutputSet) -> list[Path]:
    """kawakami.json and kawakami.png through ``outputs`` (declared with `FILES` before the
    runs); their paths."""
    text = study_json(study)  # a NaN is refused before anything is written
    with outputs as staging:
        (staging / JSON_NAME).write_text(text, encoding="utf-8")
        write_figure(study, staging / f"{FIGURE_NAME}.png")
    return [outputs.folder / name for name in FILES]


def declare(folder: str | os.PathLike, force: bool = False) -> OutputSet:
    """The study's output set in ``folder``, checked now (nothing written yet)."""
    return OutputSet(folder, FILES, force, owner="kawakami")
