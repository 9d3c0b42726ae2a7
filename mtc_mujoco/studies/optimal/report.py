"""The report's section on the optimal jump: the three problems from quiet standing with their
certificates, OpenSim Moco's cross-check, and the tendon sweep per problem
(`studies.optimal.study`). No solver times: the section is part of the regenerated sample."""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.report_section import FigureSpec, MainRuns, ReportSection
from mtc_mujoco.core.tasks import Task, run_tasks
from mtc_mujoco.studies.optimal.found import Found
from mtc_mujoco.studies.optimal.moco import MocoComparison
from mtc_mujoco.studies.optimal.moco_model import ACTIVATION_SMOOTHING
from mtc_mujoco.studies.optimal.options import (
    ACTIVATION_SWITCH_WIDTH,
    MOCO_MESH,
    PROBLEMS,
    SEARCH_MARGIN,
    SWEEP_BOTH_CONDITIONS,
    SWEEP_CURVES,
    SWEEP_MESH,
    OptimalOptions,
)
from mtc_mujoco.studies.optimal.problem import RULES, standing_force_N
from mtc_mujoco.studies.optimal.study import (
    JobResult,
    MocoTask,
    OptimalJob,
    job_task,
    moco_task,
    tendon_label,
    tendon_sweep_params,
)

FIGURE_NAME = "optimal_jump"
NOT_COLLECTED = ("computed by the main job, `mtc-mujoco reproduce` (minutes of optimisations "
                 "on every core)")


def available() -> str | None:
    """None when casadi is installed, else why the section is left out."""
    if importlib.util.find_spec("casadi") is None:
        return "casadi is not installed (the optional extra 'optimal')"
    return None


def _jobs(base: Parameters, sweep_both_conditions: bool = SWEEP_BOTH_CONDITIONS
          ) -> list[OptimalJob]:
    """The main optimisations (one per problem, with the mesh check and the replays), then
    the sweep's (one per problem and tendon; its budget: `options.SWEEP_BOTH_CONDITIONS`)."""
    options = OptimalOptions()
    main = [OptimalJob(label=problem, params=base, options=options.replace(problem=problem),
                       mesh_check=True, replay=True) for problem in PROBLEMS]
    sweep = [OptimalJob(label=f"{problem}|{tendon_label(tendon)}", params=tendon,
                        options=options.replace(problem=problem, hill_curves=SWEEP_CURVES,
                                                mesh_intervals=SWEEP_MESH),
                        both_conditions=sweep_both_conditions)
             for problem in PROBLEMS for tendon in tendon_sweep_params(base)]
    return [*main, *sweep]


def tasks() -> list[Task]:
    """Every optimisation of the section as tasks of the main job (`core.tasks`): the three
    problems (each with its search, mesh check and replays), the sweep's (one per problem and
    tendon, each with its own search) and, with OpenSim, Moco's cross-check; the task keyed
    "optimal" gives the section's data: {"main", "sweep", "moco", "sweep_mesh"}, or
    {"skipped": why} without casadi."""
    why = available()
    if why:
        return [Task(key="optimal", call=_skipped, args=(why,), here=True)]
    base = Parameters()
    jobs = _jobs(base)
    out = [job_task(job, f"optimal.job{i}") for i, job in enumerate(jobs)]
    if importlib.util.find_spec("opensim") is not None:
        out.append(moco_task(MocoTask(params=base.replace(hill_curves="degroote2016"),
                                      mesh=MOCO_MESH), "optimal.moco"))
    out.append(Task(key="optimal", call=_study, args=(len(jobs),),
                    needs=tuple(t.key for t in out), here=True))
    return out


def collect(jobs: int | None = None) -> dict[str, Any]:
    """The section's data, its tasks on ``jobs`` workers (default every core)."""
    return run_tasks(tasks(), jobs, desc="optimal")["optimal"]


def _skipped(why: str) -> dict[str, Any]:
    return {"skipped": why}


def _study(count: int, *results: Any) -> dict[str, Any]:
    """The section's data from its tasks' results (`tasks`' order: the jobs, then Moco's)."""
    main = {r.job.label: r for r in results[:len(PROBLEMS)]}
    sweep = list(results[len(PROBLEMS):count])
    moco = results[count] if len(results) > count else "opensim is not installed"
    return {"main": main, "sweep": sweep, "moco": moco, "sweep_mesh": SWEEP_MESH}


def _mm(value_m: float | None) -> str:
    """``value_m`` in mm to 0.01 mm; a value that rounds to zero is 0.00, whatever its sign
    (a squat's lowest point is its start, to the solver's tolerance)."""
    if value_m is None or not math.isfinite(value_m):
        return "–"
    text = f"{value_m * 1e3:.2f}"
    return "0.00" if text == "-0.00" else text


def _pct(value: float | None) -> str:
    return "–" if value is None else f"{value * 100:+.3f}"


def _replay(found: Found, engine: str) -> str:
    for r in found.certificate.replays:
        if r.replay_engine == engine:
            if r.failure is not None:
                return "refused (see below)"
            rule = "" if r.path_rule_holds else " (rule broken)"
            return f"{_pct(r.body_rise_peak_m_relative)} / {_pct(r.jump_height_m_relative)}{rule}"
    return "–"


ROWS: tuple[tuple[str, Callable[[Found], str]], ...] = (
    ("rise of the body (the goal) [mm]", lambda f: _mm(f.jump.body_rise_peak_m)),
    ("flight v²/(2g), jump_height_m [mm]", lambda f: _mm(f.jump.jump_height_m)),
    ("take-off [ms], why", lambda f: f"{f.jump.takeoff_time_s * 1e3:.1f}, "
                                     f"{f.jump.takeoff_reason.replace('_', ' ')}"),
    ("lowest body height [mm]", lambda f: _mm(f.jump.lowest_body_height_m)),
    ("peak tendon force [N]", lambda f: f"{f.jump.peak_tendon_force_N:.0f}"),
    ("tendon energy stored / returned [J]",
     lambda f: f"{f.jump.tendon_energy_stored_J:.2f} / "
               f"{f.jump.tendon_energy_returned_J:.2f}"),
    ("search: runs keeping the rule / run",
     lambda f: f"{f.certificate.search_feasible_runs} / "
               f"{f.certificate.search_runs}"),
    ("search: best forward run [mm]", lambda f: _mm(f.certificate.best_search_value)),
    ("best of u = a_min, then 1 (5 ms onsets) [mm]",
     lambda f: _mm(f.certificate.best_counter_movement_family_value)),
    ("best constant excitation [mm]",
     lambda f: _mm(f.certificate.best_constant_excitation_value)),
    ("starts converged / at the best (0.1 %) / tried",
     lambda f: f"{f.certificate.starts_converged} / {f.certificate.starts_at_best}"
               f" / {f.certificate.starts_tried}"),
    ("mesh check: goal on half the mesh, change [%]",
     lambda f: "–" if f.certificate.mesh_check is None else
     f"{f.certificate.mesh_check.relative_change * 100:.3f}"),
    ("replay on the search's engine against its best [%]",
     lambda f: _pct(f.certificate.replay_against_search_relative)),
    ("replay, bond graph: rise / flight [%]", lambda f: _replay(f, "bondgraph")),
    ("replay, MuJoCo: rise / flight [%]", lambda f: _replay(f, "mujoco")),
)


def _main_table(main: dict[str, JobResult]) -> list[str]:
    lines = ["| | " + " | ".join(PROBLEMS) + " |", "|---" * (len(PROBLEMS) + 1) + "|"]
    found = [main[p].found for p in PROBLEMS]
    if any(f is None for f in found):
        return [f"- {p}: {main[p].failure}" for p in PROBLEMS if main[p].found is None]
    for label, cell in ROWS:
        lines.append(f"| {label} | " + " | ".join(cell(f) for f in found if f) + " |")
    return lines


def _refusals(main: dict[str, JobResult]) -> list[str]:
    """The replays an engine refused, each with its reason (a line and a blank line each)."""
    lines = []
    for problem, result in main.items():
        for r in result.found.certificate.replays if result.found else ():
            if r.failure is not None:
                lines += [f"The {r.replay_engine} replay of the {problem} optimum is refused: "
                          f"{r.failure}.", ""]
    return lines


def _sweep_table(sweep: list[JobResult]) -> list[str]:
    tendons = list(dict.fromkeys(r.job.label.split("|", 1)[1] for r in sweep))
    lines = ["| tendon | " + " | ".join(f"{p}: rise [mm]" for p in PROBLEMS) + " |",
             "|---" * (len(PROBLEMS) + 1) + "|"]
    for tendon in tendons:
        cells = []
        for problem in PROBLEMS:
            r = next(r for r in sweep if r.job.label == f"{problem}|{tendon}")
            cells.append("failed" if r.found is None else _mm(r.found.jump.body_rise_peak_m))
        lines.append(f"| {tendon} | " + " | ".join(cells) + " |")
    return lines


def _ordinal(n: int) -> str:
    return f"{n}{ {1: 'st', 2: 'nd', 3: 'rd'}.get(n if n < 20 else n % 10, 'th')}"


def _trend_words(sweep: list[JobResult]) -> str:
    """Whether each problem's column falls with the quadratic tendon's stiffness, and where
    not, by how much and whether the search's best forward runs turn there too (then the turn
    is the model's, not a local optimum's)."""
    words = []
    for problem in PROBLEMS:
        founds = [r.found for r in sweep if r.job.label.startswith(f"{problem}|")
                  and r.job.params.tendon_law == "quadratic" and r.found is not None]
        rises = np.array([f.jump.body_rise_peak_m for f in founds])
        searched = np.array([f.certificate.best_search_value for f in founds])
        steps = np.diff(rises)
        if len(rises) < 2:
            words.append(f"{problem}: too few optima to tell")
        elif np.all(steps <= 0):
            words.append(f"{problem}: falls with stiffness at every step")
        elif np.all(steps >= 0):
            words.append(f"{problem}: rises with stiffness at every step")
        else:
            k = int(np.argmax(np.abs(np.diff(np.sign(steps)))))
            same = np.array_equal(np.sign(steps), np.sign(np.diff(searched)))
            words.append(f"{problem}: not monotone (it turns at the {_ordinal(k + 2)} "
                         f"tendon: {steps[k] * 1e3:+.2f} mm to it, {steps[k + 1] * 1e3:+.2f} "
                         "mm from it; the search's best forward runs " + (
                             "turn at the same tendons, so the turn is the model's)" if same
                             else "do not turn with it)"))
    return "; ".join(words) + "."


def section(study: dict[str, Any]) -> str:
    """The section's markdown (the figure is `FIGURE_NAME`)."""
    if "skipped" in study:
        return f"Not in this report: {study['skipped']}."
    params, options = Parameters(), OptimalOptions()
    rules = "; ".join(f"`{p}`: {RULES[p]}" for p in PROBLEMS)
    return "\n".join([
        "The excitation u(t) that maximises the rise of the body (its rise in contact plus the "
        "flight v²/(2g)), from quiet standing: the body at rest, the toe's reaction its "
        f"weight, the muscle holding W l1 / (l2 − l1) = {standing_force_N(params):.0f} N. "
        f"Three problems ({rules}), each with the toe loaded, the plate above −π/4 and the "
        f"contact within {options.max_contact_s:g} s. Each optimum starts from a global "
        f"search: {options.search_runs} piecewise-constant excitations of up to three switches "
        "(levels in [a_min, 1], switches on a 5 ms grid, the single counter-movement family "
        "u = a_min until an onset, then 1, and the constant excitations among them), run "
        "forward as one batch of the collocation's equations; the best "
        f"{options.starts} distinct runs that keep the rule start IPOPT (trapezoidal "
        f"collocation with CasADi, {options.mesh_intervals} intervals, take-off where the "
        "toe's reaction reaches zero and at the plantar-flexion limit both tried). The "
        "optimum is the best converged solution; its replay on the search's engine must "
        f"reach the search's best within {SEARCH_MARGIN * 100:g} %. MuJoCo's curves, the "
        "package's parameters.",
        "",
        *_main_table(study["main"]),
        "",
        *_refusals(study["main"]),
        "The replays run the optimal activation a(t) as a drive table (kind activation_1) "
        "through the forward engines, which switch the activation's time constant by a step "
        f"where the collocation smooths it over |u − a| < {ACTIVATION_SWITCH_WIDTH / 2:g}; "
        "MuJoCo's junction bead and soft loop closure make its flight differ from the bond "
        "graph's under any drive.",
        "",
        *_moco_lines(study["moco"]),
        "",
        f"**Tendon stiffness** ({study['sweep_mesh']} intervals; the calibrated quadratic "
        "tendon, 2 to 32 times its k2, and OpenSim's Thelen tendon; each optimum from its own "
        "global search, each start solved with the take-off condition of its own forward run "
        "only, where the main problems' best start is solved with both; De Groote's curves: "
        "under MuJoCo's the fibres of the tendons from 8 "
        "times k2 reach the end of their active range, 0.5 l_opt, before the plate reaches "
        "its limit, where the massless junction's Hill law leaves the fibre velocity "
        "undetermined, so that no forward run of them is valid):",
        "",
        *_sweep_table(study["sweep"]),
        "",
        "How each column follows the quadratic tendon's stiffness: " + _trend_words(
            study["sweep"]),
        "",
        "Limits of the lumped model: one muscle–tendon unit on one joint, a plate that turns "
        "only about the toe, a massless junction, activation dynamics of one time-constant "
        "pair; the any-path optimum pumps the body on the tendon before it pushes, which a "
        "model with knee and hip would share with other muscles.",
        "",
        f"![{FIGURE_NAME}]({FIGURE_NAME}.png) ([SVG]({FIGURE_NAME}.svg))",
    ])


def _moco_lines(moco: MocoComparison | str) -> list[str]:
    """The cross-check with OpenSim Moco: the table and what differs."""
    if isinstance(moco, str):
        return [f"**OpenSim Moco**: not compared here ({moco})."]
    rows = (("take-off speed [m/s]", "takeoff_velocity_m_per_s", 1.0, ".5f"),
            ("take-off [ms]", "takeoff_time_s", 1e3, ".2f"),
            ("peak tendon force [N]", "peak_tendon_force_N", 1.0, ".1f"))
    lines = [
        "**OpenSim Moco** (`--solver moco`): the problem both can state, the maximal body "
        "speed when the plate reaches the plantar-flexion limit from quiet standing, the toe's "
        "load checked afterwards (Moco's output constraints take scalars only, the toe's "
        "reaction is a spatial vector), De Groote's curves, solved by `MocoStudy` with "
        f"`MocoCasADiSolver` on the exported model ({moco.mesh_intervals} Hermite–Simpson "
        "intervals; on 25 and 50 its IPOPT stops at 1000 iterations from quiet standing) and "
        f"by the package's trapezoidal collocation on {moco.own_mesh_intervals} (problem "
        "squat: its v ≥ 0 holds at Moco's optimum too, u = 1):",
        "",
        "| | OpenSim Moco | the package | Moco against the package [%] |",
        "|---|---|---|---|",
    ]
    for label, key, scale, fmt in rows:
        lines.append(f"| {label} | {getattr(moco, f'moco_{key}') * scale:{fmt}} | "
                     f"{getattr(moco, f'own_{key}') * scale:{fmt}} | "
                     f"{getattr(moco, f'{key}_relative') * 100:+.3f} |")
    lines += [
        f"| least toe reaction [N] | {moco.moco_least_toe_reaction_N:.1f} | "
        f"{moco.own_least_toe_reaction_N:.1f} | |",
        "",
        "What differs: Moco's model has the 0.05 kg junction bead as a body (the package's "
        "junction is massless), De Groote's activation dynamics switch by a tanh of steepness "
        f"{ACTIVATION_SMOOTHING:g} (the package's by MuJoCo's smoothstep over "
        f"{ACTIVATION_SWITCH_WIDTH:g}), the loop closure is an OpenSim constraint (Posa 2016) "
        "where the package eliminates it, and Moco leaves the fibre length unbounded.",
    ]
    return lines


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
