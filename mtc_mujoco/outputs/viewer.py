"""Watch a scenario live in MuJoCo's interactive viewer (`mujoco.viewer.launch_passive`).

The model is the scene of the run plan's model (the same numbers and step as its MuJoCo run,
plus floor, lights and cameras), started from its keyframe `start`. Each step sets the actuator
to the run's control at t (its drive's F(t), or the Hill muscle's activation:
`controller.control_sequence`) before `mj_step`, which is what `mujoco.rollout` is handed in a
batch run (the control held over each step), so the live run follows the batch run step for
step. The simulation clock is
slowed by `slowdown` against the wall clock; the Achilles tendon's colour and width follow its
force, as in the clips. The free scenario stops at take-off (`mtc_mujoco.core.takeoff`), the
paper scenario at the end of the run (pi/omega by default). The window then stays open until the
user closes it, or closes at once with `close_at_end`.

The viewer draws with GLFW in a window, so it needs a display (DISPLAY on Linux; a virtual one
from Xvfb does).
"""

from __future__ import annotations

import logging
import math
import os
import sys
import threading
import time
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.core.takeoff import REASONS, takeoff_margins
from mtc_mujoco.outputs.clip_options import ViewOptions
from mtc_mujoco.outputs.defaults import DEFAULT_SLOWDOWN  # noqa: F401  (re-exported: this API)
from mtc_mujoco.outputs.gl import GLUnavailable, display_fault, gl_fault
from mtc_mujoco.outputs.rendering import FORCE_COLOR_MAX_N, tendon_rgba

log = logging.getLogger(__name__)

MAX_SLOWDOWN = 1000.0
FRAME_S = 1.0 / 60.0  # wall-clock time between viewer syncs


def prepare_view_gl() -> None:
    """Point MuJoCo at GLFW (the viewer's backend) before it is imported; refuse an unusable
    MUJOCO_GL in one line (GLUnavailable, exit 1)."""
    value = os.environ.get("MUJOCO_GL", "").strip().lower()
    if value and value != "glfw":
        fault = gl_fault(value, drawing=False)
        if fault is not None:
            raise GLUnavailable(fault)
        log.debug("the viewer draws in a window with GLFW; using MUJOCO_GL=glfw, not %s", value)
    if "mujoco" not in sys.modules:
        os.environ["MUJOCO_GL"] = "glfw"
    fault = gl_fault("glfw")
    if fault is not None:
        raise GLUnavailable(fault)


def check_view_gl() -> None:
    """Refuse, in one line (GLUnavailable, exit 1), what cannot open a viewer window here: an
    unusable MUJOCO_GL (`prepare_view_gl`), or no display set or reachable (`display_fault`)."""
    prepare_view_gl()
    fault = display_fault()
    if fault is not None:
        raise GLUnavailable(
            f"mtc-mujoco view opens a window, and {fault}; run it on a desktop, or under a "
            "virtual display: xvfb-run -a mtc-mujoco view (apt-get install xvfb), or set DISPLAY "
            "to a running X server"
        )


def check_slowdown(slowdown: float) -> float:
    """The slowdown (``--speed FACTOR``): a number above 0 and at most MAX_SLOWDOWN
    (ArgumentError, one line)."""
    if not isinstance(slowdown, int | float) or not math.isfinite(slowdown):
        raise ArgumentError(f"<slowdown> {slowdown!r} must be a number, e.g. <slowdown> 10")
    if not 0 < slowdown <= MAX_SLOWDOWN:
        raise ArgumentError(
            f"<slowdown> {slowdown:g} must be above 0 and at most {MAX_SLOWDOWN:g} (times "
            "slower than real time); use e.g. <slowdown> 10"
        )
    return float(slowdown)


class LiveRun:
    """A plan's MuJoCo run stepped one mj_step at a time under its controls (its drive's
    tension, or the Hill muscle's activation: `controller.control_sequence`, as the batch run),
    with the take-off rule; the scene's model of the plan's parameters and step."""

    def __init__(self, plan: RunPlan):
        from mtc_mujoco.engines.mujoco.model import spec_for
        from mtc_mujoco.engines.mujoco.quiet import mujoco

        self.plan, self.params, self.scenario = plan, plan.params, plan.scenario
        spec = spec_for(plan.params, plan.scenario, scene=True, timestep_s=plan.timestep_s,
                        drive=plan.drive)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("start").id)
        self.end_s = float(plan.times[-1])
        self.tendon = self.model.tendon("achilles").id
        self.base_width = float(self.model.tendon_width[self.tendon])
        self._reaction = self.model.sensor("toe_force").adr[0] + 2  # z of the plate's force
        self._angle = self.model.sensor("foot_angle").adr[0]
        self.reason: str | None = None  # set when the run ends
        self.end_time_s: float | None = None
        self.steps = 0

    def step(self) -> bool:
        """One step under the run's controls; False once the run has ended (take-off or its last
        sample)."""
        from mtc_mujoco.engines.mujoco.quiet import mujoco

        if self.reason is not None:
            return False
        from mtc_mujoco.engines.mujoco.controller import control_sequence

        t = self.data.time
        control = control_sequence(self.params, np.array([t]), self.plan.drive)
        self.data.ctrl[0] = float(control[0, 0])
        mujoco.mj_step(self.model, self.data)
        self.steps += 1
        # mj_step computes the sensors of the state at t, then integrates to t + dt: the same
        # samples the batch run's take-off rule reads.
        if self.scenario == "free":
            reaction = self.data.sensordata[self._reaction]
            angle = self.data.sensordata[self._angle]
            margins = takeoff_margins(self.params, reaction, angle)
            for margin, reason in zip(margins, REASONS, strict=True):
                if margin <= 0.0:
                    self.reason, self.end_time_s = reason, t
                    return False
        if self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            self.reason, self.end_time_s = "diverged", t
            return False
        if self.data.time >= self.end_s - 1e-9:
            self.reason, self.end_time_s = "end of run", self.data.time
            return False
        return True

    def tendon_force_N(self) -> float:
        """The Achilles tendon's force now, from MuJoCo's own spring law."""
        from mtc_mujoco.engines.mujoco.measure import _tendon_force

        length = self.data.ten_length[self.tendon]
        return float(_tendon_force(self.model, length))

    def colour_tendon(self) -> None:
        """Colour and width of the Achilles tendon from its force, as in the clips."""
        force = self.tendon_force_N()
        self.model.tendon_rgba[self.tendon] = tendon_rgba(force)
        self.model.tendon_width[self.tendon] = self.base_width * (1.0 + force / FORCE_COLOR_MAX_N)


def view(spec: RunSpec | str | None = None, options: ViewOptions | None = None, /,
         **fields: Any) -> dict[str, Any]:
    """Run the scenario live in MuJoCo's viewer; return how it ended.

    ``spec``: the MuJoCo run, a `RunSpec` or the scenario's name with the spec's fields among
    ``fields`` (params, duration_s, timestep_s, counter_movement, drive, `Parameters`
    fields), as for `simulate`; ``options`` (a `ViewOptions`, or its fields among ``fields``):
    slowdown, how many times slower than the wall clock the simulation runs, and
    close_at_end. Returns {"scenario", "reason" ("plantarflexion_limit", "toe_reaction_zero",
    "end of run", "window closed" or "diverged"), "end_time_s" (simulation time), "steps",
    "slowdown"}.
    """
    from mtc_mujoco.engines.registry import make_plan

    mine, run = ViewOptions.split(fields)
    plan = make_plan(RunSpec.of(spec, "mujoco", **run))
    return view_plan(plan, ViewOptions.make(options, **mine))


def view_plan(plan: RunPlan, options: ViewOptions | None = None, /,
              **fields: Any) -> dict[str, Any]:
    """`view` of a plan made by `make_plan` (its engine MuJoCo)."""
    chosen = ViewOptions.make(options, **fields)
    slowdown, close_at_end = chosen.slowdown, chosen.close_at_end
    if plan.engine != "mujoco":
        raise ArgumentError(f"<plan> is a {plan.engine} plan; the viewer runs MuJoCo")
    scenario = plan.scenario
    slowdown = check_slowdown(slowdown)
    check_view_gl()
    import glfw
    import mujoco.viewer

    glfw.ERROR_REPORTING = "log"  # GLFW's errors to its logger (debug), not warnings on stderr

    run = LiveRun(plan)
    side = run.model.camera("side").id
    before = set(threading.enumerate())
    handle = mujoco.viewer.launch_passive(
        run.model, run.data, show_left_ui=False, show_right_ui=False
    )
    # The viewer draws in a daemon thread that close() only asks to stop; it must be gone
    # before the model and data it reads are freed (else a segmentation fault at exit).
    window_threads = [t for t in threading.enumerate() if t not in before]
    try:
        handle.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        handle.cam.fixedcamid = side
        start = time.perf_counter()
        running = True
        while running and handle.is_running():
            target_s = (time.perf_counter() - start) / slowdown
            with handle.lock():
                while running and run.data.time < target_s:
                    running = run.step()
                run.colour_tendon()
            handle.sync()
            time.sleep(FRAME_S)
        if run.reason is None:
            run.reason, run.end_time_s = "window closed", run.data.time
        log.debug("%s scenario: %s at t = %.4f s", scenario, run.reason, run.end_time_s)
        while not close_at_end and handle.is_running():
            handle.sync()
            time.sleep(FRAME_S)
    finally:
        handle.close()
        for thread in window_threads:
            thread.join(timeout=30.0)
    return {
        "scenario": scenario,
        "reason": run.reason,
        "end_time_s": run.end_time_s,
        "steps": run.steps,
        "slowdown": slowdown,
    }
