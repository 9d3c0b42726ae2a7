"""The report's section on the optimal jump: standing against a counter-movement and against
maximal constant excitation, the mesh check, the replays, and the sweep over tendon stiffness
(`studies.optimal.study`). No solver times: the section is part of the regenerated sample."""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from typing import Any

import numpy as np

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.report_section import FigureSpec, MainRuns, ReportSection
from mtc_mujoco.core.tasks import Task, run_tasks
from mtc_mujoco.studies.optimal.moco import ACTIVATION_SMOOTHING
from mtc_mujoco.studies.optimal.solve import (
    ACTIVATION_SWITCH_WIDTH,
    COUNTER_MOVEMENT_ONSETS_S,
    OptimalProblem,
)
from mtc_mujoco.studies.optimal.study import (
    SWEEP_MESH,
    MocoComparison,
    OptimalJob,
    chain_tasks,
    job_tasks,
    maximal_rise_mujoco_m,
    moco_tasks,
    tendon_label,
    tendon_sweep_params,
)

FIGURE_NAME = "optimal_jump"
NOT_COLLECTED = ("computed by the main job, `mtc-mujoco reproduce` (minutes of optimisations "
                 "on every core)")
MAIN_MESH = 100
# Moco's cross-check: 50 Hermite-Simpson intervals (its take-off speed moves by 3e-5 relative
# from 50 to 100, measured) against the package's collocation on as many
MOCO_MESH = 50
# The sweep's counter-movement start: the onset whose start reached the best optimum or
# within 0.2 % of it in the report's main optimisations, one start per tendon
SWEEP_ONSETS_S = (0.12,)
# The sweep's counter-movements end contact by 0.6 s, one dip (the main optimum takes off at
# about 0.41 s): with a longer contact the continuation from one tendon to the next found
# optima of several dips, the body pumped up and down, contact times of 0.9-1.7 s (measured)
SWEEP_MAX_TAKEOFF_S = 0.6


def available() -> str | None:
    """None when casadi is installed, else why the section is left out."""
    if importlib.util.find_spec("casadi") is None:
        return "casadi is not installed (the optional extra 'optimal')"
    return None


def _jobs(base: Parameters) -> list[OptimalJob]:
    """The two main optimisations: standing and with the counter-movement allowed."""
    return [OptimalJob("standing", base, OptimalProblem(mesh=MAIN_MESH), True, True),
            OptimalJob("counter_movement", base,
                       OptimalProblem(mesh=MAIN_MESH, allow_counter_movement=True), True, True)]


def _chains(base: Parameters) -> list[tuple[list[Parameters], OptimalProblem]]:
    """The sweep's two chains over the tendons: standing, and the counter-movement allowed."""
    tendons = tendon_sweep_params(base)
    return [(tendons, OptimalProblem(mesh=SWEEP_MESH)),
            (tendons, OptimalProblem(mesh=SWEEP_MESH, allow_counter_movement=True,
                                     counter_movement_onsets_s=SWEEP_ONSETS_S,
                                     max_takeoff_time_s=SWEEP_MAX_TAKEOFF_S))]


def tasks() -> list[Task]:
    """Every optimisation of the section as tasks of the main job (`core.tasks`): the two main
    jobs (each start, the mesh check, the replays), the sweep's two chains over the tendons,
    MuJoCo's maximal constant excitation on each tendon and, with OpenSim, Moco's cross-check;
    the task keyed "optimal" gives the section's data: {"main", "sweep", "sweep_mesh",
    "moco"}, or {"skipped": why} without casadi."""
    why = available()
    if why:
        return [Task(key="optimal", call=_skipped, args=(why,), here=True)]
    base = Parameters(muscle_model="hill")
    out: list[Task] = []
    for job in _jobs(base):
        out += job_tasks(job, f"optimal.{job.label}")
    for name, chain in zip(("standing", "counter_movement"), _chains(base), strict=True):
        out += chain_tasks(chain, f"optimal.sweep.{name}",
                           f"the tendon sweep, {name.replace('_', '-')}")
    tendons = tendon_sweep_params(base)
    out += [Task(key=f"optimal.maximal.{i}", call=maximal_rise_mujoco_m, args=(params,),
                 label=f"the tendon sweep: maximal constant excitation, {tendon_label(params)}")
            for i, params in enumerate(tendons)]
    moco = importlib.util.find_spec("opensim") is not None
    if moco:
        out += moco_tasks(MocoComparison(replace(base, hill_curves="degroote2016"), MOCO_MESH),
                          "optimal.moco")
    needs = ("optimal.standing", "optimal.counter_movement", "optimal.sweep.standing",
             "optimal.sweep.counter_movement", *(f"optimal.maximal.{i}"
                                                 for i in range(len(tendons))))
    out.append(Task(key="optimal", call=_study, args=(base,),
                    needs=(*needs, "optimal.moco") if moco else needs, here=True))
    return out


def collect(jobs: int | None = None) -> dict[str, Any]:
    """The section's data, its tasks on ``jobs`` workers (default every core)."""
    return run_tasks(tasks(), jobs, desc="optimal")["optimal"]


def _skipped(why: str) -> dict[str, Any]:
    return {"skipped": why}


def _study(base: Parameters, standing: Any, counter_movement: Any, *rest: Any
           ) -> dict[str, Any]:
    """The section's data from its tasks' results (`tasks`' order)."""
    chains, rest = rest[:2], rest[2:]
    tendons = tendon_sweep_params(base)
    maximal, rest = rest[:len(tendons)], rest[len(tendons):]
    sweep = []
    for params, rise, standing_row, cm in zip(tendons, maximal, *chains, strict=True):
        row = {"tendon": standing_row["tendon"], "stiffness_kN_per_m": _stiffness_kN(params),
               "maximal_rise_mm": rise * 1e3}
        for key, r in (("standing", standing_row), ("counter_movement", cm)):
            s = r["summary"] or {}
            row[f"{key}_rise_mm"] = s.get("body_rise_peak_m", float("nan")) * 1e3
            row[f"{key}_returned_J"] = s.get("tendon_energy_returned_J", float("nan"))
            row[f"{key}_fibre_work_J"] = s.get("fibre_work_J", float("nan"))
        sweep.append(row)
    return {"main": {"standing": standing, "counter_movement": counter_movement},
            "sweep": sweep, "sweep_mesh": SWEEP_MESH,
            "moco": rest[0] if rest else {"failure": "opensim is not installed"}}


def _stiffness_kN(params: Parameters) -> float:
    from mtc_mujoco.core.tendon_law import tendon_law

    law = tendon_law(params)
    return float(law.stiffness(law.elongation(2600.0))) / 1e3


def _mm(value_m: float) -> str:
    return f"{value_m * 1e3:.2f}"


def _main_table(main: dict) -> list[str]:
    lines = ["| | standing start | counter-movement allowed |", "|---|---|---|"]
    s, c = main["standing"], main["counter_movement"]
    rows = (
        ("rise of the body (the goal) [mm]", lambda r: _mm(r.jump.summary["body_rise_peak_m"])),
        ("flight v²/(2g) [mm]", lambda r: _mm(r.jump.summary["jump_height_m"])),
        ("take-off [ms]", lambda r: f"{r.jump.summary['takeoff_time_s'] * 1e3:.1f}"),
        ("lowest plate angle [rad]", lambda r: f"{r.jump.summary['lowest_foot_angle_rad']:.3f}"),
        ("peak tendon force [N]", lambda r: f"{r.jump.summary['peak_tendon_force_N']:.0f}"),
        ("tendon energy stored / returned [J]",
         lambda r: f"{r.jump.summary['tendon_energy_stored_J']:.2f} / "
                   f"{r.jump.summary['tendon_energy_returned_J']:.2f}"),
        ("fibre work [J]", lambda r: f"{r.jump.summary['fibre_work_J']:.2f}"),
        ("maximal constant excitation: rise [mm]",
         lambda r: _mm(r.maximal_excitation["body_rise_peak_m"])),
        ("mesh check: goal on half the mesh, change [%]",
         lambda r: f"{r.mesh_check['relative_change'] * 100:.3f}"),
        ("replay, bond graph: take-off / rise / flight [%]", lambda r: _replay(r, "bondgraph")),
        ("replay, MuJoCo: take-off / rise / flight [%]", lambda r: _replay(r, "mujoco")),
    )
    for label, cell in rows:
        lines.append(f"| {label} | {cell(s)} | {cell(c)} |")
    return lines


def _replay(result, engine: str) -> str:
    r = result.replays[engine]
    return " / ".join(f"{r[f'{key}_relative'] * 100:+.2f}" for key in (
        "takeoff_time_s", "body_rise_peak_m", "jump_height_m"))


def _sweep_table(sweep: list[dict]) -> list[str]:
    lines = ["| tendon | maximal constant (MuJoCo): rise [mm] | optimum standing: rise [mm] | "
             "optimum with counter-movement: rise [mm] | tendon energy returned, standing / "
             "counter-movement [J] |", "|---|---|---|---|---|"]
    for row in sweep:
        lines.append(
            f"| {row['tendon']} | {row['maximal_rise_mm']:.2f} | {row['standing_rise_mm']:.2f} "
            f"| {row['counter_movement_rise_mm']:.2f} | {row['standing_returned_J']:.2f} / "
            f"{row['counter_movement_returned_J']:.2f} |")
    return lines


def section(study: dict) -> str:
    """The section's markdown (the figure is `FIGURE_NAME`)."""
    if "skipped" in study:
        return f"Not in this report: {study['skipped']}."
    main = study["main"]
    s, c = (main[key].jump.summary for key in ("standing", "counter_movement"))
    gain = c["body_rise_peak_m"] / s["body_rise_peak_m"] - 1.0
    return "\n".join([
        "The excitation u(t) that maximises the rise of the body (its rise in contact plus the "
        "flight v²/(2g)), by trapezoidal collocation with CasADi and IPOPT on "
        f"{MAIN_MESH} intervals (`mtc-mujoco optimize`), MuJoCo's curves, the package's "
        "parameters. From standing, the plate may not turn below its start; with the "
        "counter-movement allowed it may, down to −π/4, and the optimiser starts from the "
        "maximal-effort run and from runs that hold u at a_min until "
        f"{_onsets_words()} s.",
        "",
        *_main_table(main),
        "",
        f"From standing the optimal excitation stays at {_share_at_one(main['standing'])} % "
        f"of the nodes at 1, and the optimum beats maximal constant excitation by "
        f"{_pct(s, main['standing'])} %. {_counter_movement_words(main['counter_movement'])} "
        f"The rise grows by {gain * 100:.1f} % over the standing optimum. The replays run the "
        "optimal activation a(t) as a drive table (kind activation_1) through the forward "
        "engines, which switch the activation's time constant by a step where the "
        f"collocation smooths it over |u − a| < {ACTIVATION_SWITCH_WIDTH / 2:g}.",
        "",
        *_moco_lines(study["moco"]),
        "",
        f"**Tendon stiffness** ({study['sweep_mesh']} intervals; the calibrated quadratic "
        "tendon, 2 to 32 times its k2, and OpenSim's Thelen tendon; each optimisation starts "
        "from the previous tendon's solution, the counter-movements' contact ends by "
        f"{SWEEP_MAX_TAKEOFF_S:g} s):",
        "",
        *_sweep_table(study["sweep"]),
        "",
        f"The standing optimum stays within {_standing_gap_pct(study['sweep'])} % of maximal "
        "constant excitation for every tendon (the two columns come from different engines: "
        "the optimum from the collocation's massless junction, the bound from MuJoCo, which "
        "runs every tendon to take-off). The "
        "counter-movement column is less settled: started from the previous tendon's "
        "solution, the optimiser lands on different dips (lowest plate angles from about "
        "−0.1 to −0.6 rad) and the column does not fall steadily with stiffness, so its values "
        "are local optima, lower bounds on each tendon's best counter-movement.",
        "",
        "Limits of the lumped model: one muscle–tendon unit on one joint, a plate that turns "
        "only about the toe, a massless junction, activation dynamics of one time constant "
        "pair; the counter-movement's gain comes from the fibres starting their shortening "
        "longer (the force–length range limits the push from standing), which a model with "
        "knee and hip would share with other muscles.",
        "",
        f"![{FIGURE_NAME}]({FIGURE_NAME}.png) ([SVG]({FIGURE_NAME}.svg))",
    ])


def _moco_lines(moco: dict) -> list[str]:
    """The cross-check with OpenSim Moco: the table and what differs."""
    if "failure" in moco:
        return [f"**OpenSim Moco**: not compared here ({moco['failure']})."]
    rows = (("take-off speed [m/s]", "takeoff_velocity_m_per_s", 1.0, ".5f"),
            ("take-off [ms]", "takeoff_time_s", 1e3, ".2f"),
            ("peak tendon force [N]", "peak_tendon_force_N", 1.0, ".1f"))
    lines = [
        "**OpenSim Moco** (`--solver moco`): the problem both can state, the maximal body "
        "speed when the plate reaches the plantar-flexion limit with the toe load checked "
        "afterwards (Moco's output constraints take scalars only, the toe's reaction is a "
        "spatial vector), De Groote's curves, solved by `MocoStudy` with `MocoCasADiSolver` "
        f"on the exported model ({moco['mesh_intervals']} Hermite–Simpson intervals) and by "
        f"the package's trapezoidal collocation on as many:",
        "",
        "| | OpenSim Moco | the package | Moco against the package [%] |",
        "|---|---|---|---|",
    ]
    for label, key, scale, fmt in rows:
        lines.append(f"| {label} | {moco[f'moco_{key}'] * scale:{fmt}} | "
                     f"{moco[f'own_{key}'] * scale:{fmt}} | {moco[f'{key}_relative'] * 100:+.3f} |")
    lines += [
        f"| least toe reaction [N] | {moco['moco_least_toe_reaction_N']:.1f} | "
        f"{moco['own_least_toe_reaction_N']:.1f} | |",
        "",
        "What differs: Moco's model has the 0.05 kg junction bead as a body (the package's "
        "junction is massless), De Groote's activation dynamics switch by a tanh of steepness "
        f"{ACTIVATION_SMOOTHING:g} (the package's by MuJoCo's smoothstep over "
        f"{ACTIVATION_SWITCH_WIDTH:g}), the loop closure is an OpenSim "
        "constraint (Posa 2016) where the package eliminates it, and Moco leaves the fibre "
        "length unbounded. " + _toe_words(moco),
    ]
    return lines


def _toe_words(moco: dict) -> str:
    """Whether the optima keep the toe loaded (then they solve the contact problem too)."""
    if min(moco["moco_least_toe_reaction_N"], moco["own_least_toe_reaction_N"]) > 0.0:
        return ("Both optima keep the toe loaded throughout, so they also solve the problem "
                "with the contact constraint.")
    return ("An optimum pulls the toe down somewhere (a negative reaction): it is not a "
            "solution of the problem with the contact constraint.")


def _onsets_words() -> str:
    """The counter-movement starts' onsets [s] in words: "0.06, 0.12 and 0.2"."""
    onsets = [f"{onset:g}" for onset in COUNTER_MOVEMENT_ONSETS_S if onset > 0.0]
    return ", ".join(onsets[:-1]) + " and " + onsets[-1]


def _standing_gap_pct(sweep: list[dict]) -> str:
    """The largest |standing optimum / maximal constant - 1| over the sweep [%]."""
    gaps = [abs(row["standing_rise_mm"] / row["maximal_rise_mm"] - 1.0) for row in sweep]
    return f"{100.0 * max(gaps):.1f}"


def _share_at_one(result) -> str:
    """The share of the nodes with u > 0.99 [%]."""
    u = result.jump.timeseries["excitation"]
    return f"{100.0 * float((u > 0.99).mean()):.0f}"


def _counter_movement_words(result) -> str:
    """What the counter-movement optimum does, in numbers from its time series."""
    s, ts = result.jump.summary, result.jump.timeseries
    if s["lowest_foot_angle_rad"] > -1e-3:
        return "Allowed a counter-movement, the optimiser does not choose one."
    t_ms, u, h = ts["time_s"] * 1e3, ts["excitation"], ts["body_height_m"]
    low = int(np.argmin(h))
    rise = next((k for k in range(1, len(u)) if u[k] > 0.5 >= u[k - 1]), None)
    first_rise = float(np.max(h[:low + 1]))
    lift = (f"the body first rises {first_rise * 1e3:.1f} mm (the excitation starts at "
            f"{float(u[0]):.2f}), then " if first_rise > 1e-3 else "")
    words = (f"Allowed to, the optimiser chooses a counter-movement: the excitation falls to "
             f"{float(np.min(u)):.2f}, {lift}the body sinks to {-h[low] * 1e3:.1f} mm below its "
             f"start by "
             f"{t_ms[low]:.0f} ms with the plate {-s['lowest_foot_angle_rad']:.3f} rad below its "
             "start")
    if rise is not None:
        words += (f", and the excitation returns above 0.5 at {t_ms[rise]:.0f} ms, "
                  + ("while the body is still sinking" if rise < low else "after the dip"))
    return words + "."


def _pct(summary: dict, result) -> str:
    bound = result.maximal_excitation["body_rise_peak_m"]
    return f"{(summary['body_rise_peak_m'] / bound - 1.0) * 100:.3f}"


def draw(study: dict[str, Any], fig: Any) -> None:
    """The section's figure (`figures.draw_study`), or a notice where the study was not run."""
    if "skipped" in study:
        fig.text(0.5, 0.5, f"the optimal jump: {study['skipped']}", ha="center", va="center")
        return
    from mtc_mujoco.studies.optimal.figures import draw_study

    draw_study(study, fig)


def text(runs: MainRuns, study: dict[str, Any]) -> str:
    """The section's markdown (`section`: the study's data alone)."""
    return section(study)


def _not_collected() -> dict[str, Any]:
    return {"skipped": NOT_COLLECTED}


SECTION = ReportSection(
    name="optimal", order=700, heading="The optimal jump: predictive simulation by direct "
    "collocation", text=text, tasks=tasks,
    figures=(FigureSpec(name=FIGURE_NAME, draw=draw, size_in=(8.0, 10.0), data="optimal"),),
    main_job_only=True, skipped=_not_collected)
