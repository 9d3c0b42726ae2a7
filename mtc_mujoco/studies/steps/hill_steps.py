"""The Hill muscle's MuJoCo step: why the junction bead hangs from the tibia, measured.

MuJoCo's implicit integrators linearise the muscle's force-velocity damping (`qDeriv`), but
keep it only inside the mass matrix's sparsity (MuJoCo documentation, Computation, "Numerical
integration", implicit-in-velocity: this "will exclude damping in tendons which connect bodies
that are on different branches of the kinematic tree"). With the bead hung from the world
(layout "world") and the knee on the tibia, the muscle's bead-tibia cross terms are dropped and
the step treats the muscle as two dampers to ground: the tibia's first-step acceleration is
M / (M + h c) of the solver's. With the bead hung from the tibia (layout "tibia", the MJCF's)
the damping acts on the bead's slider relative to the tibia and the step keeps it whole.

`root_cause` measures qDeriv and that ratio in both layouts; `run_step_study` runs the free
scenario at several steps in both layouts against the Hill bond graph.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core import progress
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.results import Result
from mtc_mujoco.studies.steps.options import HILL_CASES, LAYOUTS, HillStepStudyOptions

STEPS_S = HillStepStudyOptions.default("timesteps")
# name: the Parameters overrides of each case (the Hill muscle, the free scenario)
CASES: dict[str, dict[str, Any]] = dict(zip(HILL_CASES, (
    {},
    dict(COUNTER_MOVEMENT_START),
    {"hill_activation": "dynamics"},
    {"hill_activation": "maximal"},
    {"hill_activation": "maximal", **COUNTER_MOVEMENT_START},
), strict=True))
REFERENCE_SAMPLE_S = 1e-4  # the bond graph's grid: every studied step's samples lie on it


def _child(element: ET.Element, path: str) -> ET.Element:
    """The element at ``path`` under ``element`` (the packaged MJCF has each one)."""
    found = element.find(path)
    if found is None:
        raise RunFailure(f"the packaged MJCF has no {path}; reinstall mtc_mujoco")
    return found


def world_hung_model(plan: RunPlan) -> Any:
    """The plan's MuJoCo model with the junction bead hung from the world (its sliders in world
    coordinates): the layout in which the muscle's ends are on different branches."""
    from mtc_mujoco.core.geometry import free_start
    from mtc_mujoco.engines.mujoco.mjcf_files import model_xml
    from mtc_mujoco.engines.mujoco.model import write_spec
    from mtc_mujoco.engines.mujoco.quiet import mujoco

    root = ET.parse(model_xml()).getroot()
    world = _child(root, "worldbody")
    tibia = _child(world, "body[@name='tibia']")
    junction = _child(tibia, "body[@name='junction']")
    tibia.remove(junction)
    junction.set("childclass", "mtc_leg")
    world.append(junction)
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    write_spec(spec, plan.params, plan.scenario, plan.timestep_s)
    p = plan.params
    body = spec.body("junction")
    body.pos = [-p.toe_to_heel_m, body.pos[1], body.pos[2]]  # the heel's x, in the world
    key = spec.key("start")
    if plan.scenario == "free":  # the sliders measured in the world, not from the tibia
        start = free_start(p)
        qpos, qvel = np.array(key.qpos), np.array(key.qvel)
        qpos[4] += start.body_height_m
        qvel[4] += start.body_velocity_m_per_s
        key.qpos, key.qvel = qpos, qvel
    return spec.compile()


@dataclass(frozen=True, kw_only=True)
class Probe:
    """One layout's implicit step from the keyframe: the muscle's damping [N s/m] in qDeriv
    (the junction_z and tibia_slide diagonals and their cross term), and the tibia's (or the
    bead's) acceleration after one step over the solver's."""

    layout: str
    damping_N_s_per_m: float  # the muscle's c at t = 0 (`HillMuscle.damping_N_s_per_m`)
    qderiv: np.ndarray  # (nv, nv) dense
    step_over_solver: np.ndarray  # (nv,) first-step acceleration / mj_forward's qacc
    tibia_mass_kg: float  # the tibia slider's M[1, 1] (with the bead where it hangs there)
    # the tibia's ratio derived by hand: M / (M + h c) with the muscle as a damper from the
    # tibia to ground (world); M / (M + m_b h c / (m_b + h c)) with the damping kept between
    # bead and tibia, so the bead follows the tibia (tibia); M = body + ankle pin
    expected: float


def probe(plan: RunPlan, layout: str) -> Probe:
    """The implicit step of `plan`'s model in ``layout`` from its keyframe (`Probe`)."""
    from mtc_mujoco.core.muscle_law import HillMuscle
    from mtc_mujoco.engines.mujoco.quiet import mujoco
    from mtc_mujoco.engines.mujoco.variants import variant_model

    model = world_hung_model(plan) if layout == "world" else variant_model(plan)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
    mujoco.mj_forward(model, data)
    qacc, qvel = data.qacc.copy(), data.qvel.copy()
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    mujoco.mj_step(model, data)
    dense = np.zeros((model.nv, model.nv))
    for row in range(model.nv):
        for k in range(model.D_rownnz[row]):
            adr = model.D_rowadr[row] + k
            dense[row, model.D_colind[adr]] = data.qDeriv[adr]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = (data.qvel - qvel) / model.opt.timestep / qacc
    muscle = HillMuscle(plan.params)
    c = float(muscle.damping_N_s_per_m(muscle.holding_activation(), muscle.start_fibre_length_m,
                                       0.0))
    m_tibia = plan.params.body_mass_kg + plan.params.ankle_slot_mass_kg
    hc, bead = model.opt.timestep * c, plan.params.junction_mass_kg
    extra = hc if layout == "world" else bead * hc / (bead + hc)
    return Probe(layout=layout, damping_N_s_per_m=c, qderiv=dense, step_over_solver=ratio,
                 tibia_mass_kg=float(mass[1, 1]), expected=m_tibia / (m_tibia + extra))


def root_cause(timestep_s: float = 8e-4) -> list[Probe]:
    """`probe` of the Hill muscle's free run from rest at ``timestep_s`` [s], both layouts."""
    from mtc_mujoco.engines.registry import make_plan

    plan = make_plan("free", "mujoco", timestep_s=timestep_s, muscle_model="hill")
    return [probe(plan, layout) for layout in LAYOUTS]


@dataclass(frozen=True, kw_only=True)
class StepRow:
    """One case, layout and step against the bond graph: the largest tendon-force deviation
    [N] (and of the graph's peak), the body speed's (of its peak), and the jump's take-off
    time [s] and flight [m] (the body speed at the take-off event, interpolated)."""

    case: str
    layout: str
    timestep_s: float
    force_error_N: float = math.nan
    force_peak_N: float = math.nan
    speed_error: float = math.nan
    takeoff_s: float | None = None
    graph_takeoff_s: float | None = None
    flight_m: float | None = None
    graph_flight_m: float | None = None
    error: str = ""

    @property
    def force_fraction(self) -> float:
        """force_error_N over the graph's peak tendon force."""
        return self.force_error_N / self.force_peak_N


def event_flight_m(result: Result) -> float | None:
    """The flight v^2 / (2 g) [m] with v the body speed interpolated to the take-off event (a
    grid-free measure of the jump: each engine's own sample past the event differs by up to
    one step's deceleration)."""
    s, ts = result.summary, result.timeseries
    event = s.get("takeoff_event_time_s")
    if event is None:
        return None
    v = float(np.interp(event, ts["time_s"][-2:], ts["body_velocity_m_per_s"][-2:]))
    return max(v, 0.0) ** 2 / (2.0 * s["parameters"]["gravity_m_per_s2"])


def _row(case: str, layout: str, plan: RunPlan, graph: Result) -> StepRow:
    from mtc_mujoco.core.results import build_result
    from mtc_mujoco.engines.mujoco.batch import run_on_models
    from mtc_mujoco.engines.mujoco.variants import variant_model

    model = world_hung_model(plan) if layout == "world" else variant_model(plan)
    out = run_on_models([plan], [model])[0]
    if out.error is not None or out.timeseries is None:
        return StepRow(case=case, layout=layout, timestep_s=plan.timestep_s,
                       error=out.error or "no time series")
    result = build_result(plan, out.timeseries, {}, {}, summary=out.summary)
    ts, ref = result.timeseries, graph.timeseries
    k = np.rint(ts["time_s"] / REFERENCE_SAMPLE_S).astype(int)
    on_grid = (np.abs(k * REFERENCE_SAMPLE_S - ts["time_s"]) < 1e-9) & (k < len(ref["time_s"]))
    error = {name: float(np.max(np.abs(ts[name][on_grid] - ref[name][k[on_grid]])))
             for name in ("tendon_force_N", "body_velocity_m_per_s")}
    return StepRow(
        case=case, layout=layout, timestep_s=plan.timestep_s,
        force_error_N=error["tendon_force_N"],
        force_peak_N=float(np.max(ref["tendon_force_N"])),
        speed_error=error["body_velocity_m_per_s"] / float(
            np.max(np.abs(ref["body_velocity_m_per_s"]))),
        takeoff_s=result.summary.get("takeoff_event_time_s"),
        graph_takeoff_s=graph.summary.get("takeoff_event_time_s"),
        flight_m=event_flight_m(result), graph_flight_m=event_flight_m(graph),
    )


def check_step_study(steps: Sequence[float], cases: Sequence[str] = HILL_CASES) -> None:
    """Each step [s] against each case's run window (`check_study_steps`: not longer than it,
    at most MAX_SAMPLES steps of it), before any work."""
    from mtc_mujoco.engines.registry import make_plan
    from mtc_mujoco.studies.steps.timestep import check_study_steps

    for case in cases:
        window_s = make_plan("free", "mujoco", muscle_model="hill", **CASES[case]).duration_s
        check_study_steps(list(steps), window_s)


def run_step_study(options: HillStepStudyOptions | None = None, /,
                   **fields: Any) -> list[StepRow]:
    """Each case of ``options`` (a `HillStepStudyOptions`, or its fields as keywords; `CASES`)
    at each step [s] in each layout against one Hill bond-graph run sampled every
    REFERENCE_SAMPLE_S (MuJoCo's samples on that grid compared). A step above the stability
    bound is run anyway (the study shows what it does)."""
    from mtc_mujoco.engines.registry import make_plan
    from mtc_mujoco.engines.simulate import run_plan

    chosen = HillStepStudyOptions.make(options, **fields)
    check_step_study(chosen.timesteps, chosen.cases)
    rows = []
    for case in progress.bar(len(chosen.cases), "Hill step study",
                             unit="case").iterate(chosen.cases):
        overrides = {"muscle_model": "hill", **CASES[case]}
        graph = run_plan(make_plan("free", "bondgraph", timestep_s=REFERENCE_SAMPLE_S,
                                   **overrides))
        base = make_plan("free", "mujoco", **overrides)
        for step in chosen.timesteps:
            plan = RunPlan(base.scenario, base.engine, base.params, base.duration_s, step,
                           stability_limit_s=base.stability_limit_s, timestep_given=True)
            rows += [_row(case, layout, plan, graph) for layout in chosen.layouts]
    return rows


def format_root_cause(probes: Sequence[Probe]) -> str:
    """The probes as a markdown table (qDeriv entries, the tibia's first-step ratio)."""
    lines = [
        "| bead hangs from | qDeriv junction_z [N s/m] | qDeriv tibia_slide [N s/m] | qDeriv "
        "cross term | tibia: first-step / solver acceleration | derived |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for p in probes:
        d = p.qderiv
        lines.append(
            f"| {p.layout} | {d[4, 4]:.1f} | {d[1, 1]:.1f} | {d[1, 4]:.1f} | "
            f"{p.step_over_solver[1]:.4f} | {p.expected:.4f} |"
        )
    c = probes[0].damping_N_s_per_m
    lines.append("")
    lines.append(f"The muscle's damping at t = 0, cos(alpha)^2 a0 F_max FL FV'(0) / v_max: "
                 f"{c:.1f} N s/m.")
    return "\n".join(lines)


def _mm(value: float | None) -> str:
    return "-" if value is None else f"{value * 1e3:.3f}"


def format_step_study(rows: Sequence[StepRow]) -> str:
    """The step study as a markdown table."""
    lines = [
        "| case | bead hangs from | dt [ms] | max tendon-force error [N] | of peak "
        "| body-speed error (of peak) | take-off event [s] (graph) | flight [mm] (graph) |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        if r.error:
            lines.append(f"| {r.case} | {r.layout} | {r.timestep_s * 1e3:g} | failed: "
                         f"{r.error[:60]} | | | | |")
            continue
        takeoff = "none" if r.takeoff_s is None else f"{r.takeoff_s:.4f}"
        graph = "none" if r.graph_takeoff_s is None else f"{r.graph_takeoff_s:.4f}"
        lines.append(
            f"| {r.case} | {r.layout} | {r.timestep_s * 1e3:g} | {r.force_error_N:.1f} | "
            f"{r.force_fraction:.2%} | {r.speed_error:.2%} | {takeoff} ({graph}) | "
            f"{_mm(r.flight_m)} ({_mm(r.graph_flight_m)}) |"
        )
    return "\n".join(lines)
