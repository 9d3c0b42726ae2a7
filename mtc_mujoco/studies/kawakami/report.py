"""The report's section on Kawakami et al. (2002)'s protocol: both presets' numbers beside the
measured values the paper quotes, the model's band from the in-vivo sources, which of the
abstract's statements and which numbers each preset reproduces and why, and MuJoCo against the
bond graph."""

from __future__ import annotations

import math
import time
from typing import Any

from mtc_mujoco.core.presets import (
    PELTONEN_2010,
    PELTONEN_MAX_TENDON_FORCE_N,
    PELTONEN_STIFFNESS_N_PER_M,
    paper_tangent_stiffness_N_per_m,
)
from mtc_mujoco.core.tasks import Task
from mtc_mujoco.studies.kawakami import protocol
from mtc_mujoco.studies.kawakami.files import (
    FIGURE_NAME,
    PEAKS_LINE,
    TABLE_HEAD,
    YES,
    table_rows,
)
from mtc_mujoco.studies.kawakami.measured import ELONGATION, FORCE
from mtc_mujoco.studies.kawakami.options import REPORT_OPTIONS, KawakamiOptions
from mtc_mujoco.studies.kawakami.protocol import MOVEMENT_LABELS, MOVEMENTS
from mtc_mujoco.studies.kawakami.study import (
    KawakamiStudy,
    MovementReading,
    PresetRun,
    check_options,
    run_preset,
    run_study,
)

# The band's draws per task of the main job: whole draws (NoCM and CM), the batch `run_study`
# makes of the report's 256 draws on two cores
BAND_TASK_RUNS = 64


def collect() -> KawakamiStudy:
    """The study of the report (`REPORT_OPTIONS`), made in this process (`run_study`)."""
    return run_study(REPORT_OPTIONS, progress=False)


def tasks(options: KawakamiOptions = REPORT_OPTIONS, key: str = "hill.kawakami",
          batch_runs: int = BAND_TASK_RUNS) -> list[Task]:
    """The study as tasks of the main job: each preset on each engine, the band's draws in
    batches of ``batch_runs`` runs (even: whole draws); ``key`` gives the `KawakamiStudy`."""
    options = check_options(options)
    engines = [options.engine]
    if options.graph and options.engine != "bondgraph":
        engines.append("bondgraph")
    label = "Kawakami's protocol"
    out = [Task(key=f"{key}.{engine}.{preset}", call=run_preset, args=(preset, engine, options),
                label=f"{label}: {preset}, {engine}", cost_s=3.0 if engine == "mujoco" else 10.0)
           for engine in engines for preset in options.presets]
    if options.band:
        runs = options.samples * len(MOVEMENTS)
        out += [Task(key=f"{key}.band.{start}", call=_band_runs,
                     args=(options, start, batch_runs), label=f"{label}: the band, runs "
                     f"{start + 1}-{min(start + batch_runs, runs)} of {runs}", cost_s=4.0)
                for start in range(0, runs, batch_runs)]
    return [*out, Task(key=key, call=_study, args=(options, tuple(engines)),
                       needs=tuple(t.key for t in out), here=True)]


def _band_runs(options: KawakamiOptions, start: int, count: int) -> tuple[list[Any], float]:
    """The band's runs ``start`` to ``start + count`` (one batch) and their time [s]."""
    from mtc_mujoco.studies.kawakami.band import band_plans
    from mtc_mujoco.studies.sweep.batches import run_batch

    clock = time.perf_counter()
    rows = run_batch(band_plans(options)[start:start + count])
    return rows, time.perf_counter() - clock


def _study(options: KawakamiOptions, engines: tuple[str, ...], *parts: Any) -> KawakamiStudy:
    """The `KawakamiStudy` from the tasks' results (`tasks`' order); its wall time the sum of
    the band's batches' (the presets' runs are not timed apart)."""
    from mtc_mujoco.studies.kawakami.band import summarise

    count = len(engines) * len(options.presets)
    runs, bands = parts[:count], parts[count:]
    by_engine = {engine: dict(zip(options.presets, runs[i * len(options.presets):
                                                        (i + 1) * len(options.presets)],
                                  strict=True)) for i, engine in enumerate(engines)}
    band = summarise([row for rows, _ in bands for row in rows], options) if bands else None
    return KawakamiStudy(options=options, runs=by_engine[options.engine],
                         graph=by_engine.get("bondgraph", {}) if len(engines) > 1 else {},
                         band=band, wall_time_s=sum(seconds for _, seconds in bands))


def numbers_table(study: KawakamiStudy) -> str:
    """The peaks' table (`files.table_rows`) as markdown, under what its peaks are."""
    lines = [f"{PEAKS_LINE[0].upper()}{PEAKS_LINE[1:]}:", "", "| " + " | ".join(TABLE_HEAD) + " |",
             "|---|---|" + "---:|" * 4 + "---|---|"]
    lines += ["| " + " | ".join(row) + " |" for row in table_rows(study)]
    return "\n".join(lines)


def _statements(nocm: MovementReading, cm: MovementReading) -> list[tuple[str, str, bool]]:
    """(the abstract's statement, the model's values, reproduced?) of one preset."""
    a, b = nocm.phase, cm.phase
    dorsi = cm.dorsiflexion
    assert dorsi is not None
    still = abs(dorsi.fascicle_change_onset_to_plantar_flexion_mm) < 0.25 * abs(
        dorsi.mtu_change_onset_to_plantar_flexion_mm)
    return [
        ("peak force at the Achilles tendon in plantar flexion greater in CM",
         f"{a.peak_achilles_force_N:.0f} / {b.peak_achilles_force_N:.0f} N",
         b.peak_achilles_force_N > a.peak_achilles_force_N),
        ("average power greater in CM (T x the unit's shortening rate)",
         f"{a.mtu_average_power_W:.0f} / {b.mtu_average_power_W:.0f} W",
         b.mtu_average_power_W > a.mtu_average_power_W),
        ("work greater in CM", f"{a.mtu_work_J:.1f} / {b.mtu_work_J:.1f} J",
         b.mtu_work_J > a.mtu_work_J),
        ("fascicle at the onset of plantar flexion longer in NoCM",
         f"{a.fascicle_length_at_onset_mm:.1f} / {b.fascicle_length_at_onset_mm:.1f} mm",
         a.fascicle_length_at_onset_mm > b.fascicle_length_at_onset_mm),
        ("CM: the fascicle first lengthens with little EMG (fascicle / unit)",
         f"{dorsi.fascicle_change_low_excitation_mm:+.1f} / "
         f"{dorsi.mtu_change_low_excitation_mm:+.1f} mm",
         dorsi.fascicle_change_low_excitation_mm > 0.0),
        ("CM: then constant while the unit lengthens (fascicle / unit)",
         f"{dorsi.fascicle_change_onset_to_plantar_flexion_mm:+.1f} / "
         f"{dorsi.mtu_change_onset_to_plantar_flexion_mm:+.1f} mm", still),
        ("the fascicle shortens in plantar flexion (NoCM throughout)",
         f"{a.fascicle_change_in_phase_mm:+.1f} / {b.fascicle_change_in_phase_mm:+.1f} mm",
         a.fascicle_change_in_phase_mm < 0 and b.fascicle_change_in_phase_mm < 0),
    ]


def statements_table(study: KawakamiStudy) -> str:
    """The abstract's statements against each preset's NoCM / CM values (MuJoCo)."""
    names = [n for n, r in study.runs.items() if set(r.movements) == set(MOVEMENTS)]
    head = "| Kawakami et al. 2002 (abstract) | " + " | ".join(
        f"{n}: NoCM / CM | reproduced" for n in names) + " |"
    lines = [head, "|---|" + "---:|---|" * len(names)]
    rows = {n: _statements(study.runs[n].movements["nocm"], study.runs[n].movements["cm"])
            for n in names}
    for i, (statement, _, _) in enumerate(rows[names[0]] if names else []):
        cells = " | ".join(f"{rows[n][i][1]} | {YES[rows[n][i][2]]}" for n in names)
        lines.append(f"| {statement} | {cells} |")
    return "\n".join(lines)


def graph_table(study: KawakamiStudy) -> str:
    """MuJoCo against the bond graph: each preset and movement's peaks over the run, and the
    movements the graph does not run."""
    lines = ["| preset | movement | peak force MuJoCo / bond graph [N] | apart | peak elongation "
             "MuJoCo / bond graph [mm] | apart | the graph past the eccentric plateau |",
             "|---|---|---:|---:|---:|---:|---|"]
    for name, graph in study.graph.items():
        for movement in MOVEMENTS:
            mj, bg = study.runs[name].movements.get(movement), graph.movements.get(movement)
            if mj is None or bg is None:
                why = graph.failures.get(movement, "not run")
                lines.append(f"| {name} | {MOVEMENT_LABELS[movement]} | not run: {why} | | | | |")
                continue
            span = protocol.plateau_span_s(bg.result)
            slip = "never" if span is None else f"{span[0] * 1e3:.0f}-{span[1] * 1e3:.0f} ms"
            df = bg.tendon_force_peak_N / mj.tendon_force_peak_N - 1.0
            de = bg.tendon_elongation_peak_mm / mj.tendon_elongation_peak_mm - 1.0
            lines.append(f"| {name} | {MOVEMENT_LABELS[movement]} | {mj.tendon_force_peak_N:.1f} "
                         f"/ {bg.tendon_force_peak_N:.1f} | {df:+.2%} | "
                         f"{mj.tendon_elongation_peak_mm:.2f} / {bg.tendon_elongation_peak_mm:.2f}"
                         f" | {de:+.2%} | {slip} |")
    return "\n".join(lines)


def _intro(study: KawakamiStudy) -> str:
    runs = list(study.runs.values())
    loads = ", ".join(f"{r.load_N:.0f} N for {r.preset} (its maximal force at the foot "
                      f"{r.maximal_foot_force_N:.0f} N)" for r in runs)
    o = study.options
    return (
        "**Kawakami's protocol, not ours.** Their subjects pushed with maximal effort against a "
        "sliding table loaded to 40 % of their maximal voluntary force. In the model the body's "
        f"weight is {o.load_fraction * 100:g} % of the muscle's maximal isometric force at the "
        "foot "
        f"(the fully active muscle at its start length, through the lever): {loads}; the start "
        "force holds it still. NoCM is the maximal effort from there; CM first lowers the "
        f"excitation to {o.cm_low_excitation:g} (the load dorsiflexes the foot) and from "
        f"{o.cm_onset_s * 1e3:.0f} ms on is the maximal effort (the level and the onset are the "
        "model's choices). Two presets (`--preset`): `paper`, the lumped triceps surae of "
        "Rajagopal et al. (2016), and `in-vivo`, the same muscle scaled so that it pulls the "
        f"tendon with the {PELTONEN_MAX_TENDON_FORCE_N / 1e3:.1f} kN of {PELTONEN_2010} when "
        "fully active at its start length, the tendon the paper's law. The paper quotes "
        f"Kawakami's measured values: a peak tendon force of {FORCE.spread} and a peak "
        f"elongation of {ELONGATION.spread}, without saying of which movement, so each "
        "movement is held against both. Peaks are read over the run (the window pi/omega) and "
        "in plantar flexion (the foot angle's minimum to its maximum). MuJoCo "
        "(`mtc-mujoco kawakami --graph`):"
    )


def section(results: dict[str, Any]) -> str:
    """The markdown of the protocol's numbers, statements, band and engines."""
    study: KawakamiStudy = results["hill"].kawakami
    parts = [_intro(study), "", numbers_table(study), "",
             f"![Kawakami's protocol beside the measured values]({FIGURE_NAME}.png) "
             f"([SVG]({FIGURE_NAME}.svg))", "",
             _band_paragraph(study), "", "The abstract's statements (MuJoCo, NoCM / CM):", "",
             statements_table(study), "", _why(study)]
    if study.graph:
        parts += ["", "MuJoCo against the bond graph on the same protocol (the graph on a "
                  f"{study.options.graph_sample_s * 1e3:g} ms grid; past the eccentric plateau "
                  "its massless junction's fibres give way, as MuJoCo's bead lets them):", "",
                  graph_table(study)]
    return "\n".join(parts)


def _band_paragraph(study: KawakamiStudy) -> str:
    band = study.band
    if band is None:
        return "No band: the study ran without it (`--no-band`)."
    failed = f"; {band.failed} did not run ({band.first_error})" if band.failed else ""
    return (
        f"**The model's band.** {band.samples} seeded draws (seed {band.seed}) of the in-vivo "
        f"preset's sources: {band.distributions}; each draw's F_max follows its force as the "
        "preset's does, its tendon is the paper's law scaled to its stiffness, its load 40 % of "
        f"its own maximum{failed}. The band is the draws' 16th to 84th percentile (what mean ± "
        "SD covers of a normal) of the peaks over the run."
    )


def _why(study: KawakamiStudy) -> str:
    """What each preset reproduces of the numbers, and why (the numbers from the runs)."""
    texts = []
    paper, in_vivo = study.runs.get("paper"), study.runs.get("in-vivo")
    if paper is not None and "cm" in paper.movements:
        cm = paper.movements["cm"]
        above = all(r.tendon_force_peak_N > FORCE.high for r in paper.movements.values())
        texts.append(
            f"**paper**: the peaks ({cm.tendon_force_peak_N:.0f} N, "
            f"{cm.tendon_elongation_peak_mm:.1f} mm in CM) "
            + ("lie above the measured band" if above else "reach into the measured band")
            + f": its muscle pulls the tendon with {_isometric(paper):.0f} N when fully active, "
            f"{_isometric(paper) / PELTONEN_MAX_TENDON_FORCE_N:.1f} times the in-vivo maximum, "
            f"and the load is {study.options.load_fraction * 100:g} % of that; no subject of the "
            "experiment had such a muscle. " + _verdicts_sentence(study))
    if in_vivo is not None:
        texts.append(_in_vivo_why(in_vivo, study))
    texts.append(
        "Not reproduced under either preset, and why: in CM the model's fascicle does not stay "
        "constant while the unit lengthens but shortens as soon as the effort starts, the "
        "tendon taking the unit's lengthening; the model is one lumped, soleus-dominated "
        "muscle (Rajagopal's soleus carries 57 % of its F_max) where the article measured the "
        "medial gastrocnemius by ultrasound, its pennation is rigid (a fascicle's rotation "
        "takes up length the model gives to the fibres), and its tendon is 4 to 8 times more "
        "compliant than OpenSim's curves, so it stores the stretch the fascicle would take.")
    return "\n\n".join(texts)


def _verdicts_sentence(study: KawakamiStudy) -> str:
    """Whether the abstract's statements come out the same under every preset."""
    verdicts = {name: [ok for _, _, ok in _statements(run.movements["nocm"], run.movements["cm"])]
                for name, run in study.runs.items() if set(run.movements) == set(MOVEMENTS)}
    if len({tuple(v) for v in verdicts.values()}) <= 1:
        return ("The abstract's statements come out the same under both presets: they are "
                "about the movements' order and the fascicle's course, which the muscle's "
                "scale does not change.")
    return "The abstract's statements come out differently under the presets (the table)."


def _isometric(run: PresetRun) -> float:
    """The preset's fully active isometric tendon force [N] (from its maximal foot force)."""
    p = protocol.preset_muscle(run.preset)
    return run.maximal_foot_force_N * p.toe_to_ankle_m / (p.toe_to_heel_m - p.toe_to_ankle_m)


def _in_vivo_why(run: PresetRun, study: KawakamiStudy) -> str:
    inside = [f"{MOVEMENT_LABELS[m]} {what}" for m, r in run.movements.items()
              for what, ok in (("force", r.inside_measured_band["over_the_run"].force),
                               ("elongation", r.inside_measured_band["over_the_run"].elongation))
              if ok]
    nocm, cm = run.movements.get("nocm"), run.movements.get("cm")
    text = ("**in-vivo**: inside the measured band over the run: "
            f"{', '.join(inside) if inside else 'nothing'}.")
    if nocm is not None and cm is not None:
        iso = _isometric(run)
        text += (
            f" The maximal effort reaches {nocm.phase.peak_achilles_force_N / iso * 100:.0f} % of "
            f"the muscle's {iso:.0f} N in NoCM's plantar flexion and "
            f"{cm.tendon_force_peak_N / iso * 100:.0f} % in CM: from rest the fibres shorten "
            "as the tendon stretches and the plate turns, and the force-velocity curve holds the "
            "force down; in CM the load first stretches "
            "the tendon and the fibres, and the effort starts from there. Kawakami's mean is "
            f"{FORCE.value / PELTONEN_MAX_TENDON_FORCE_N * 100:.0f} % of Peltonen's mean "
            "maximum.")
    k_paper = paper_tangent_stiffness_N_per_m(protocol.preset_muscle(run.preset),
                                              PELTONEN_MAX_TENDON_FORCE_N)
    k2_mean = PELTONEN_STIFFNESS_N_PER_M**2 / (4.0 * PELTONEN_MAX_TENDON_FORCE_N)
    at_mean_mm = math.sqrt(FORCE.value / k2_mean) * 1e3
    text += (
        f" The preset's tendon (the paper's law, {k_paper / 1e3:.0f} N/mm at 3.5 kN) lies at "
        f"the compliant edge of Peltonen's {PELTONEN_STIFFNESS_N_PER_M / 1e3:.0f} ± 200 N/mm; "
        "the band's draws are stiffer on average, so its elongations lie lower: a tendon of "
        f"{PELTONEN_STIFFNESS_N_PER_M / 1e3:.0f} N/mm at 3.5 kN stretches {at_mean_mm:.1f} mm "
        f"at {FORCE.value:.0f} N, where the measured 30 mm asks for one as compliant as the "
        "paper's law. Nothing of the presets was tuned toward these numbers.")
    return text
