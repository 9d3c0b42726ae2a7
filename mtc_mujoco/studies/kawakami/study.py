"""The Kawakami study: the protocol (NoCM, CM) on each preset, its readings beside the measured
values, the model's band from the in-vivo sources' spreads, and the bond graph's protocol.

`run_study(options)` returns a `KawakamiStudy`; its files and figure are `studies.kawakami.files`.
Peaks are read two ways, both written: over the run (the protocol's whole window, pi/omega:
what a run's summary calls its peak) and in plantar flexion (from the foot angle's minimum to its
maximum). The band is of the peaks over the run.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from mtc_mujoco.core.errors import ArgumentError, SimulationDiverged
from mtc_mujoco.core.presets import check_preset, get_preset
from mtc_mujoco.core.results import Result
from mtc_mujoco.core.validation import count_text
from mtc_mujoco.studies.kawakami import protocol
from mtc_mujoco.studies.kawakami.band import ModelBand, run_band
from mtc_mujoco.studies.kawakami.measured import ELONGATION, FORCE
from mtc_mujoco.studies.kawakami.options import PROTOCOL_ENGINES, KawakamiOptions
from mtc_mujoco.studies.kawakami.protocol import (
    MOVEMENTS,
    DorsiflexionPhases,
    PlantarFlexionPhase,
)

# the band's draws at most: two runs each, within a sweep's variants (`studies.sweep`)
MAX_SAMPLES = 50_000
PEAKS = {
    "over_the_run": "the largest over the protocol's whole window (pi/omega), as a run's "
    "summary reads it",
    "in_plantar_flexion": "the largest from the foot angle's minimum to its maximum (the "
    "plantar-flexion phase)",
}


@dataclass(frozen=True, kw_only=True)
class InsideBand:
    """Whether a movement's peak force and elongation lie inside the measured bands."""

    force: bool
    elongation: bool


@dataclass(frozen=True, kw_only=True)
class MovementReading:
    """One movement of the protocol on one preset and engine: its run, the peaks over it, the
    plantar-flexion phase, CM's phases before it, and each peak against the measured band."""

    movement: str
    result: Result
    tendon_force_peak_N: float
    tendon_elongation_peak_mm: float
    phase: PlantarFlexionPhase
    dorsiflexion: DorsiflexionPhases | None
    inside_measured_band: dict[str, InsideBand]

    @classmethod
    def of(cls, movement: str, result: Result) -> MovementReading:
        """The readings of ``result``, the run of ``movement``."""
        s = result.summary
        phase = protocol.plantar_flexion_phase(result)
        force, elongation = s["tendon_force_peak_N"], s["tendon_elongation_peak_mm"]
        inside = {
            "over_the_run": InsideBand(force=FORCE.holds(force),
                                       elongation=ELONGATION.holds(elongation)),
            "in_plantar_flexion": InsideBand(
                force=FORCE.holds(phase.peak_achilles_force_N),
                elongation=ELONGATION.holds(phase.peak_tendon_elongation_mm)),
        }
        return cls(movement=movement, result=result, tendon_force_peak_N=float(force),
                   tendon_elongation_peak_mm=float(elongation), phase=phase,
                   dorsiflexion=protocol.dorsiflexion_phases(result) if movement == "cm"
                   else None, inside_measured_band=inside)


@dataclass(frozen=True, kw_only=True)
class PresetRun:
    """The protocol on one preset and engine: the muscle's maximal force at the foot [N], the
    sledge's load [N], and each movement's readings (a movement the engine cannot run is in
    ``failures``, with why)."""

    preset: str
    engine: str
    maximal_foot_force_N: float
    load_N: float
    movements: dict[str, MovementReading]
    failures: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class KawakamiStudy:
    """The study: its options, each preset's run on the options' engine, the bond graph's
    (with ``options.graph``), the model's band (None without ``options.band``) and its wall
    time [s]."""

    options: KawakamiOptions
    runs: dict[str, PresetRun]
    graph: dict[str, PresetRun]
    band: ModelBand | None
    wall_time_s: float


def check_options(options: KawakamiOptions) -> KawakamiOptions:
    """The options, refused in one line where one is out of range (before any run)."""
    if not options.presets:
        raise ArgumentError("give at least one <presets> NAME")
    for name in options.presets:
        check_preset(name)
    if len(set(options.presets)) != len(options.presets):
        raise ArgumentError("a preset is given twice in <presets>; give each once")
    if options.engine not in PROTOCOL_ENGINES:
        raise ArgumentError(f"<engine> must be one of {', '.join(PROTOCOL_ENGINES)}, got "
                            f"{options.engine!r}")
    if not 0.0 < options.load_fraction < 1.0:
        raise ArgumentError(f"<load_fraction> must lie in (0, 1), got {options.load_fraction!r}")
    if not 0.0 <= options.cm_low_excitation <= 1.0:
        raise ArgumentError(
            f"<cm_low_excitation> must lie in [0, 1], got {options.cm_low_excitation!r}")
    for name, least in (("samples", 2), ("seed", 0)):
        value = getattr(options, name)
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise ArgumentError(f"<{name}> must be a whole number >= {least}, got "
                                f"{count_text(value) if isinstance(value, int) else repr(value)}")
    if options.samples > MAX_SAMPLES:
        raise ArgumentError(f"<samples> {count_text(options.samples)} is more than "
                            f"{MAX_SAMPLES} draws "
                            f"({len(MOVEMENTS)} runs each); give fewer")
    window_s = protocol.preset_muscle("paper").half_period_s
    if not 0.0 <= options.cm_onset_s < window_s:
        raise ArgumentError(f"<cm_onset_s> must lie in [0, {window_s:.4g}) s, the protocol's "
                            f"window pi/omega, got {options.cm_onset_s!r}")
    for name in options.presets:  # the load each preset's body is given: a valid body
        try:
            protocol.protocol_plan(name, "nocm", options=options)
        except ArgumentError as error:
            raise ArgumentError(f"<load_fraction> {options.load_fraction!r} gives the {name} "
                                f"preset's protocol no valid body: {error.template}") from None
    if options.threads is not None:
        from mtc_mujoco.studies.sweep.workers import check_workers

        check_workers("threads", options.threads)
    return options


def run_count(options: KawakamiOptions) -> int:
    """How many runs the study makes (its progress bar's total)."""
    presets = len(options.presets) * len(MOVEMENTS)
    graph = presets if options.graph and options.engine != "bondgraph" else 0
    return presets + graph + (options.samples * len(MOVEMENTS) if options.band else 0)


def run_preset(preset: str, engine: str, options: KawakamiOptions,
               advance: Callable[[int], None] | None = None) -> PresetRun:
    """The protocol's movements on one preset and engine (the bond graph on the options'
    output grid); a movement that diverges is named in ``failures``."""
    from mtc_mujoco.engines.simulate import run_plan

    step = options.graph_sample_s if engine == "bondgraph" else None
    maximal = protocol.maximal_foot_force_N(protocol.preset_muscle(preset))
    movements, failures = {}, {}
    for movement in MOVEMENTS:
        try:
            result = run_plan(protocol.protocol_plan(preset, movement, engine, options, step))
            movements[movement] = MovementReading.of(movement, result)
        except SimulationDiverged as error:
            failures[movement] = str(error)
        if advance is not None:
            advance(1)
    return PresetRun(preset=preset, engine=engine, maximal_foot_force_N=maximal,
                     load_N=options.load_fraction * maximal, movements=movements,
                     failures=failures)


def run_study(options: KawakamiOptions | None = None, progress: bool = True) -> KawakamiStudy:
    """Run the study (`KawakamiStudy`); ``progress``: a bar over its runs on a terminal."""
    from mtc_mujoco.core.progress import tqdm

    options = check_options(options or KawakamiOptions())
    started = time.perf_counter()
    bar = tqdm(total=run_count(options), desc="kawakami", unit="run",
               disable=None if progress else True)
    try:
        runs = {p: run_preset(p, options.engine, options, bar.update) for p in options.presets}
        graph = {}
        if options.graph and options.engine != "bondgraph":
            graph = {p: run_preset(p, "bondgraph", options, bar.update)
                     for p in options.presets}
        band = run_band(options, bar.update) if options.band else None
    finally:
        bar.close()
    return KawakamiStudy(options=options, runs=runs, graph=graph, band=band,
                         wall_time_s=time.perf_counter() - started)


def preset_values(preset: str) -> dict[str, object]:
    """The fields the preset sets, by name (for the files)."""
    from mtc_mujoco.core.parameters import Parameters

    return dict(get_preset(preset, Parameters()).assignments())
