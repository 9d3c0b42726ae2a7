"""Every MJCF file compiles and steps 0.1 s with no MuJoCo warning; parameters reach the model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.engines.mujoco.mjcf_files import mjcf_dir
from mtc_mujoco.engines.mujoco.model import build_model

MJCF_FILES = sorted(mjcf_dir().glob("*.xml"))


def test_there_are_model_and_scene_files():
    assert {p.name for p in MJCF_FILES} == {"mtc_leg.xml", "scene.xml"}


@pytest.mark.parametrize("path", MJCF_FILES, ids=lambda p: p.name)
def test_file_compiles_and_steps_without_warnings(path):
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
    while data.time < 0.1:
        mujoco.mj_step(model, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos))


def test_every_element_is_named():
    model = mujoco.MjModel.from_xml_path(str(mjcf_dir() / "mtc_leg.xml"))
    kinds = [
        (mujoco.mjtObj.mjOBJ_BODY, model.nbody, 1),  # body 0 is the world
        (mujoco.mjtObj.mjOBJ_JOINT, model.njnt, 0),
        (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom, 0),
        (mujoco.mjtObj.mjOBJ_SITE, model.nsite, 0),
        (mujoco.mjtObj.mjOBJ_TENDON, model.ntendon, 0),
        (mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu, 0),
        (mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor, 0),
        (mujoco.mjtObj.mjOBJ_EQUALITY, model.neq, 0),
    ]
    for kind, count, first in kinds:
        for i in range(first, count):
            assert mujoco.mj_id2name(model, kind, i), f"unnamed {kind.name} {i}"


@pytest.mark.parametrize("scenario", ["paper", "free"])
def test_built_models_step_without_warnings(scenario):
    model = build_model(scenario)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
    while data.time < 0.1:
        mujoco.mj_step(model, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)


def test_parameters_are_applied_through_mjspec(params):
    model = build_model("paper", toe_to_ankle_m=0.12, toe_to_heel_m=0.22, body_mass_kg=60.0)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    # Lever arms exactly l1 and l2 from the toe (site positions are exact: 1e-12).
    assert_allclose(data.site("ankle").xpos, [-0.12, 0, 0], atol=1e-12)
    assert_allclose(data.site("heel").xpos, [-0.22, 0, 0], atol=1e-12)
    # The muscle-tendon line is vertical: knee site directly above the heel.
    assert_allclose(data.site("knee").xpos[0], -0.22, atol=1e-12)
    # The tibia carries the body, the 0.5 kg ankle pin and the paper scenario's 0.5 kg junction
    # bead (both hang from it).
    assert_allclose(model.body_subtreemass[model.body("tibia").id], 60.0 + 0.5 + 0.5, rtol=1e-12)
    # The weight follows the mass, W = m g = 600 N under Table 1's 10 m/s^2; a weight given with
    # it is kept, gravity = W / m.
    assert_allclose(-model.opt.gravity[2], 10.0, rtol=1e-12)
    held = build_model("paper", body_mass_kg=60.0, body_weight_N=400.0)
    assert_allclose(-held.opt.gravity[2] * 60.0, 400.0, rtol=1e-12)


def test_scenarios_differ_only_in_the_force_plate_inertia(params):
    paper, free = build_model("paper"), build_model("free")
    hinge = paper.joint("toe_hinge").dofadr[0]
    assert paper.dof_armature[hinge] == params.force_plate_inertia_kg_m2
    assert free.dof_armature[hinge] == 0.0


def test_keyframe_starts_in_the_consistent_state(params):
    model = build_model("paper")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    tid = model.tendon("achilles").id
    x0 = data.ten_length[tid] - model.tendon_lengthspring[tid, 1]
    # Tendon stretched to carry F(0) = 1300 N, moving at F'(0) / (g' + k_m).
    assert_allclose(model.tendon_stiffnesspoly[tid, 0] * x0**2, 1300.0, rtol=1e-9)
    k = 2 * params.tendon_quadratic_stiffness_N_per_m2 * x0 + 10.0
    assert_allclose(data.ten_velocity[tid], 1300 * 5.5 / k, rtol=1e-9)
    assert_allclose(data.ctrl[0], 1300.0)


def test_unknown_scenario_is_refused():
    with pytest.raises(ValueError, match="unknown scenario 'sideways'"):
        build_model("sideways")
