"""The OpenSim model of the mechanism, built with the `opensim` Python API from `Parameters`.

The same mechanism as `mjcf/mtc_leg.xml` and the free bond graph, in OpenSim's convention: Y up,
X forward, Z to the right (the hinge axis), the toe A at the origin; the package's frame (x
forward, z up, y to the left) is OpenSim's (X, -Z, Y). OpenSim's own components: the PinJoint
``toe_hinge`` (coordinate ``toe_plantarflexion``, positive when the heel rises), the SliderJoints
``tibia_slide`` and ``ankle_slot``, the CustomJoint ``junction_txty`` of the bead; the loop closed
by a PointOnLineConstraint; the tendon an ExpressionBasedPointToPointForce; the muscle a spring
and a prescribed actuator (Eq. 1 or a drive table), or for the Hill muscle a
DeGrooteFregly2016Muscle (`engines.opensim.muscle`); the weight a PrescribedForce with gravity
zero, as in the paper's graph. The start (`core.geometry.free_start`) is stored as the
coordinates' defaults; the model written (`write_osim`) also carries the plantar-flexion limit
(`limits`). Each choice and its reason: the docs' OpenSim model page.
"""

from __future__ import annotations

import math
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from mtc_mujoco.core.drive import EQUATION_ONE, Drive, TableDrive
from mtc_mujoco.core.errors import UnsupportedRun
from mtc_mujoco.core.files import replacing
from mtc_mujoco.core.geometry import FOOT_PLATE_HALF_THICKNESS_M, FreeStart, free_start
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.engines.opensim.limits import add_plantarflexion_limit, coordinate_ranges
from mtc_mujoco.engines.opensim.quiet import osim

SCENARIOS = ("paper", "free")
COORDINATES = ("toe_plantarflexion", "tibia_ty", "ankle_slot_tx", "junction_tx", "junction_ty")
# Frames: a PinJoint turns about its joint frame's z, a SliderJoint moves along its x.
PIN_ABOUT_MINUS_Z = (math.pi, 0.0, 0.0)  # body-fixed XYZ rotation: joint z -> world -Z
SLIDE_ALONG_Y = (0.0, 0.0, math.pi / 2)  # joint x -> world +Y
# Display sizes as in the MJCF (the inertia of the bodies on sliders never enters: they do not turn)
PLATE_HALF_WIDTH_M = 0.04
BODY_SPHERE_RADIUS_M = 0.07
BEAD_RADIUS_M = 0.012
PIN_RADIUS_M = 0.014


def vec3(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> osim.Vec3:
    """An opensim.Vec3 of three floats (metres, or radians for frame orientations)."""
    return osim.Vec3(float(x), float(y), float(z))


def knee_in_tibia(params: Parameters) -> osim.Vec3:
    """The knee, the muscle's upper end, in the tibia's frame (above the heel at the start)."""
    return vec3(-(params.toe_to_heel_m - params.toe_to_ankle_m), params.shank_length_m, 0.0)


def check_muscle_model(params: Parameters) -> None:
    """Refuse, in one line, what this model cannot represent: a tendon law other than the
    quadratic or linear one, a Hill muscle with other curves than De Groote's
    (`engines.opensim.muscle`)."""
    hill = params.muscle_model == "hill"
    if hill and params.hill_curves != "degroote2016":
        raise UnsupportedRun(
            f"the OpenSim model's Hill muscle is a DeGrooteFregly2016Muscle, which has no "
            f"hill_curves {params.hill_curves!r}; use hill_curves degroote2016"
        )
    if params.tendon_law not in ("quadratic", "linear"):
        raise UnsupportedRun(
            f"the OpenSim model has the quadratic and linear tendon laws, not "
            f"tendon_law={params.tendon_law!r}; the bond-graph and MuJoCo engines have it"
        )


def tendon_expression(params: Parameters) -> str:
    """The Achilles law as an ExpressionBasedPointToPointForce expression of d (N, no spaces)."""
    slack = repr(float(params.tendon_slack_length_m))
    if params.tendon_law == "quadratic":
        k2 = repr(float(params.tendon_quadratic_stiffness_N_per_m2))
        return f"{k2}*max(0,d-{slack})^2"
    k = repr(1.0 / params.tendon_compliance_m_per_N)
    return f"{k}*max(0,d-{slack})"


def plate_inertia_about_com(params: Parameters, scenario: str) -> osim.Inertia:
    """The box plate's inertia about its centre (kg m^2, as MuJoCo computes it from the box:
    length along X, thickness along Y, width along Z), plus the force plate's about Z (the
    hinge axis) and Y when it is held (scenario paper)."""
    m, length = params.foot_mass_kg, params.toe_to_heel_m
    thick, width = 2.0 * FOOT_PLATE_HALF_THICKNESS_M, 2.0 * PLATE_HALF_WIDTH_M
    held = params.force_plate_inertia_kg_m2 if scenario == "paper" else 0.0
    return osim.Inertia(
        m * (width**2 + thick**2) / 12.0,
        m * (length**2 + width**2) / 12.0 + held,  # keeps the triangle inequality of a body
        m * (length**2 + thick**2) / 12.0 + held,
    )


def scenario_start(params: Parameters, scenario: str, drive: Drive = EQUATION_ONE) -> FreeStart:
    """The shared start; the paper scenario always starts from rest with the plate flat."""
    if scenario == "paper":
        params = params.replace(initial_foot_angle_rad=0.0, initial_body_velocity_m_per_s=0.0)
    return free_start(params, drive)


def _sphere(mass_kg: float, radius_m: float) -> osim.Inertia:
    i = 0.4 * mass_kg * radius_m**2
    return osim.Inertia(i, i, i)


def _planar_translation(names: tuple[str, str]) -> osim.SpatialTransform:
    """A CustomJoint transform translating along X and Y of its parent frame, no rotation.

    `set_function` copies its argument; `setFunction` with a temporary LinearFunction crashes the
    CustomJoint constructor (the object must outlive it).
    """
    transform = osim.SpatialTransform()
    for index, name, axis in ((3, names[0], vec3(1)), (4, names[1], vec3(0, 1))):
        transform_axis = transform.updTransformAxis(index)
        coordinate = osim.ArrayStr()
        coordinate.append(name)
        transform_axis.setCoordinateNames(coordinate)
        transform_axis.setAxis(axis)
        transform_axis.set_function(osim.LinearFunction(1.0, 0.0))
    return transform


def _bodies(model: osim.Model, p: Parameters, scenario: str) -> dict[str, osim.Body]:
    shank = p.shank_length_m
    bodies = {
        "foot": osim.Body(
            "foot",
            p.foot_mass_kg,
            vec3(-p.toe_to_heel_m / 2.0),
            plate_inertia_about_com(p, scenario),
        ),
        "tibia": osim.Body(
            "tibia",
            p.body_mass_kg,
            vec3(0, shank),
            _sphere(p.body_mass_kg, BODY_SPHERE_RADIUS_M),
        ),
        "ankle_pin": osim.Body(
            "ankle_pin", p.ankle_slot_mass_kg, vec3(), _sphere(p.ankle_slot_mass_kg, PIN_RADIUS_M)
        ),
        "junction": osim.Body(
            "junction", p.junction_mass_kg, vec3(), _sphere(p.junction_mass_kg, BEAD_RADIUS_M)
        ),
    }
    for body in bodies.values():
        model.addBody(body)
    return bodies


def _joints(model: osim.Model, p: Parameters, b: dict[str, osim.Body]) -> None:
    ground, pin, slide = model.getGround(), vec3(*PIN_ABOUT_MINUS_Z), vec3(*SLIDE_ALONG_Y)
    toe = osim.PinJoint("toe_hinge", ground, vec3(), pin, b["foot"], vec3(), pin)
    tibia_slide = osim.SliderJoint(
        "tibia_slide", ground, vec3(-p.toe_to_ankle_m), slide, b["tibia"], vec3(), slide
    )
    slot = osim.SliderJoint(
        "ankle_slot", b["tibia"], vec3(), vec3(), b["ankle_pin"], vec3(), vec3()
    )
    bead = osim.CustomJoint(
        "junction_txty",
        ground,
        vec3(),
        vec3(),
        b["junction"],
        vec3(),
        vec3(),
        _planar_translation(("junction_tx", "junction_ty")),
    )
    toe.updCoordinate().setName("toe_plantarflexion")
    tibia_slide.updCoordinate().setName("tibia_ty")
    slot.updCoordinate().setName("ankle_slot_tx")
    for joint in (toe, tibia_slide, slot, bead):
        model.addJoint(joint)
    closure = osim.PointOnLineConstraint(
        b["ankle_pin"], vec3(0, 0, 1), vec3(), b["foot"], vec3(-p.toe_to_ankle_m)
    )
    closure.setName("ankle_closure")
    model.addConstraint(closure)


def drive_function(p: Parameters, drive: Drive) -> osim.Function:
    """The actuator's control, minus the drive's tension: Eq. 1 as
    Sine(amplitude -A, omega, phase 0, offset -C), a table as the natural cubic spline through
    its negated samples (GCVSpline of degree 3 without smoothing interpolates them)."""
    if not isinstance(drive, TableDrive):
        return osim.Sine(-p.force_amplitude_N, p.force_frequency_rad_per_s, 0.0, -p.force_offset_N)
    return natural_spline(drive.time_s, -drive.values)


def _numbers(values: Iterable[float]) -> str:
    # repr: the shortest text that reads back to the same double
    return " " + " ".join(repr(float(v)) for v in values)


def _with_samples(block: str, x: np.ndarray, y: np.ndarray) -> str:
    """A GCVSpline's XML with its samples x, y and unit weights written in full."""
    for tag, values in (("x", x), ("y", y), ("weights", np.ones(len(x)))):
        block, count = re.subn(rf"<{tag}\s*/>|<{tag}>[^<]*</{tag}>",
                               f"<{tag}>{_numbers(values)}</{tag}>", block, count=1)
        if count != 1:
            raise RuntimeError(f"OpenSim's GCVSpline XML has no <{tag}>")
    return block


def natural_spline(x: np.ndarray, y: np.ndarray) -> osim.GCVSpline:
    """OpenSim's natural cubic spline through (x, y): a GCVSpline of degree 3 without smoothing
    (error variance 0) and with unit weights, read back from the XML OpenSim writes for an empty
    one with the samples written in (OpenSim computes the coefficients when it reads it). The
    object is handed to its controller, which owns it."""
    empty = osim.GCVSpline()
    empty.setDegree(3)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "spline.xml"
        if not empty.printToXML(str(path)):
            raise OSError(f"OpenSim could not write {path}")
        path.write_text(_with_samples(path.read_text(encoding="utf-8"), x, y), encoding="utf-8")
        spline = osim.GCVSpline.safeDownCast(osim.OpenSimObject.makeObjectFromFile(str(path)))
    if spline is None or spline.getDegree() != 3 or spline.getNumberOfPoints() != len(x):
        raise RuntimeError("OpenSim did not read the drive table's cubic GCVSpline")
    return spline


def full_precision_spline(text: str, drive: TableDrive) -> str:
    """The .osim text with the drive's GCVSpline samples (x, y, weights) at full precision."""
    match = re.search(r"<GCVSpline\b.*?</GCVSpline>", text, flags=re.DOTALL)
    if match is None:
        raise RuntimeError("the written .osim holds no GCVSpline for the drive table")
    block = _with_samples(match.group(0), drive.time_s, -drive.values)
    return text[: match.start()] + block + text[match.end():]


def _forces(model: osim.Model, p: Parameters, b: dict[str, osim.Body], scenario: str,
            duration_s: float, drive: Drive = EQUATION_ONE) -> None:
    # Force constructors take body names; forces must join two real bodies (not ground).
    achilles = osim.ExpressionBasedPointToPointForce(
        "foot", vec3(-p.toe_to_heel_m), "junction", vec3(), tendon_expression(p)
    )
    achilles.setName("achilles")
    model.addForce(achilles)
    if p.muscle_model == "hill":
        from mtc_mujoco.engines.opensim.muscle import add_muscle

        add_muscle(model, p, scenario, knee_in_tibia(p), duration_s)
    else:
        _eq1_muscle(model, p, b, drive)
    weight = osim.PrescribedForce("body_weight", b["tibia"])
    weight.setForceIsInGlobalFrame(True)
    weight.setPointIsInGlobalFrame(False)
    weight.setForceFunctions(
        osim.Constant(0.0), osim.Constant(-p.body_weight_N), osim.Constant(0.0)
    )
    weight.setPointFunctions(
        osim.Constant(0.0), osim.Constant(p.shank_length_m), osim.Constant(0.0)
    )
    model.addForce(weight)


def _eq1_muscle(model: osim.Model, p: Parameters, b: dict[str, osim.Body],
                drive: Drive = EQUATION_ONE) -> None:
    """Eq. 1's force source (an actuator driven by a Sine) and the muscle's parallel spring."""
    knee = knee_in_tibia(p)
    spring = osim.PointToPointSpring(
        b["junction"], vec3(), b["tibia"], knee, p.muscle_stiffness_N_per_m,
        drive.muscle_rest_length_m(p),
    )
    spring.setName("muscle_parallel_spring")
    model.addForce(spring)
    actuator = osim.PointToPointActuator("junction", "tibia")
    actuator.setName("contractile_element")
    actuator.setPointA(vec3())
    actuator.setPointB(knee)
    actuator.setOptimalForce(1.0)
    model.addForce(actuator)
    controller = osim.PrescribedController()
    controller.setName("drive_table" if drive.is_table else "equation_1")
    controller.addActuator(actuator)
    # the drive as a control, -F(t): Eq. 1's -(C + A sin(omega t)), or a table's spline
    controller.prescribeControlForActuator("contractile_element", drive_function(p, drive))
    model.addController(controller)


def _geometry(p: Parameters, b: dict[str, osim.Body]) -> None:
    """Display geometry only (the GUI's view): no mass, no contact."""
    plate_frame = osim.PhysicalOffsetFrame(
        "plate_geometry", b["foot"], osim.Transform(vec3(-p.toe_to_heel_m / 2.0))
    )
    b["foot"].addComponent(plate_frame)
    plate_frame.attachGeometry(
        osim.Brick(vec3(p.toe_to_heel_m / 2.0, FOOT_PLATE_HALF_THICKNESS_M, PLATE_HALF_WIDTH_M))
    )
    body_frame = osim.PhysicalOffsetFrame(
        "body_geometry", b["tibia"], osim.Transform(vec3(0, p.shank_length_m + 0.08))
    )
    b["tibia"].addComponent(body_frame)
    body_frame.attachGeometry(osim.Sphere(BODY_SPHERE_RADIUS_M))
    b["ankle_pin"].attachGeometry(osim.Sphere(PIN_RADIUS_M))
    b["junction"].attachGeometry(osim.Sphere(BEAD_RADIUS_M))


def set_default_start(model: osim.Model, params: Parameters, scenario: str,
                      drive: Drive = EQUATION_ONE) -> None:
    """Store the scenario's start as the coordinates' default values and speeds (m, rad, /s)."""
    start = scenario_start(params, scenario, drive)
    values = {
        "toe_plantarflexion": (start.foot_angle_rad, start.foot_rate_rad_per_s),
        "tibia_ty": (start.body_height_m, start.body_velocity_m_per_s),
        "ankle_slot_tx": (start.slot_x_m, start.slot_rate_m_per_s),
        "junction_tx": (start.junction_xz_m[0], start.junction_velocity_xz_m_per_s[0]),
        "junction_ty": (start.junction_xz_m[1], start.junction_velocity_xz_m_per_s[1]),
    }
    coordinates = model.updCoordinateSet()
    ranges = coordinate_ranges(params)
    for name, (value, speed) in values.items():
        coordinate = coordinates.get(name)
        coordinate.setDefaultValue(float(value))
        coordinate.setDefaultSpeedValue(float(speed))
        coordinate.setDefaultClamped(False)
        # the states the mechanism reaches over the plate's range (the GUI's sliders); not
        # enforced unclamped
        coordinate.setRangeMin(ranges[name][0])
        coordinate.setRangeMax(ranges[name][1])


def build_model(params: Parameters | None = None, scenario: str = "paper",
                drive: Drive = EQUATION_ONE, duration_s: float | None = None) -> osim.Model:
    """The OpenSim model of a scenario under ``drive`` (Eq. 1 by default); its default state is
    the scenario's consistent start. duration_s [s]: the window the Hill muscle's activation is
    prescribed over (default pi/omega; Eq. 1's Sine and the derived activation's hold at any
    time)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}")
    p = params or Parameters()
    check_muscle_model(p)
    model = osim.Model()
    model.setName(f"mtc_leg_{scenario}")
    model.setGravity(vec3())  # the weight is the PrescribedForce "body_weight"
    bodies = _bodies(model, p, scenario)
    _joints(model, p, bodies)
    _forces(model, p, bodies, scenario, duration_s or p.half_period_s, drive)
    _geometry(p, bodies)
    set_default_start(model, p, scenario, drive)
    model.finalizeConnections()
    return model


def write_osim(
    params: Parameters, scenario: str, path: str | Path, credits: str | None = None,
    duration_s: float | None = None, drive: Drive = EQUATION_ONE,
) -> Path:
    """Write the scenario's model under ``drive`` as an .osim file (atomically), with the
    plantar-flexion limit (`limits.add_plantarflexion_limit`), ``credits`` (the model's
    description: what it is and how long it is valid) and the publications it reproduces;
    duration_s as for `build_model`. Returns the path."""
    model = build_model(params, scenario, drive, duration_s)
    add_plantarflexion_limit(model, params)
    model.finalizeConnections()
    if credits is not None:
        model.set_credits(credits)
    model.set_publications(publications(params))
    with replacing(path) as (tmp,):
        if not model.printToXML(str(tmp)):
            raise OSError(f"OpenSim could not write {path}")
        if isinstance(drive, TableDrive):
            text = Path(tmp).read_text(encoding="utf-8")
            Path(tmp).write_text(full_precision_spline(text, drive), encoding="utf-8")
    return Path(path)


PAPER_CITATION = (
    "Mechanical verification of dynamic musculoskeletal model with muscle-tendon complex at "
    "jumping motion by bond graph (the toe-pivot model, Table 1 and Eq. 1)"
)
HILL_CITATIONS = (
    "De Groote F, Kinney AL, Rao AV, Fregly BJ (2016) Ann Biomed Eng 44:2922-2936 (the muscle's "
    "curves); Rajagopal A et al. (2016) IEEE Trans Biomed Eng 63:2068-2079 (the lumped triceps "
    "surae)"
)


def publications(params: Parameters) -> str:
    """The model's publications property: the paper it reproduces (and the muscle's sources)."""
    if params.muscle_model == "hill":
        return f"{PAPER_CITATION}; {HILL_CITATIONS}"
    return PAPER_CITATION
