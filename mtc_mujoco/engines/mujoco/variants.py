"""Variants without a compile: the numbers of `model.build_spec` written into a copy of one
compiled model.

A few choices change the model's structure (`structure`: the Hill muscle's actuator types and
activation state, the Thelen tendon's spline pieces); the other fields are numbers only. A
variant is its structure's template with its numbers rewritten and the position-dependent
constants recomputed by `mj_setConst`. Every model field then equals the spec compile's bit
for bit (`diff_models`; a test holds them equal) except stat.center / extent / meansize, which
only place the renderer's camera. What a copy and its write cost against a compile: the docs'
MuJoCo model page."""

from __future__ import annotations

import copy
import functools
from typing import Any

import numpy as np

from mtc_mujoco.core.drive import Drive
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.validation import ArgumentError
from mtc_mujoco.engines.mujoco.hill import HILL_DYNAMICS_FIELDS, HILL_FIELDS, write_hill_fields
from mtc_mujoco.engines.mujoco.model import build_model, free_keyframe
from mtc_mujoco.engines.mujoco.quiet import mujoco
from mtc_mujoco.engines.mujoco.steps import junction_mass_kg
from mtc_mujoco.engines.mujoco.structure import (
    Structure,
    batch_structure,
    representative,
    structure,
)
from mtc_mujoco.engines.mujoco.thelen_spline import write_thelen_fields
from mtc_mujoco.engines.mujoco.variant_fields import ModelIndex, write_body_fields


@functools.lru_cache(maxsize=16)
def template(key: Structure, scene: bool = False) -> mujoco.MjModel:
    """The structure compiled once at its representative parameters; never mutated (copy it)."""
    if not isinstance(key, tuple):
        raise ArgumentError(f"<key> must be a Structure (structure(params, scenario)), got {key!r}")
    key = Structure(*key)
    return build_model(key.scenario, representative(key), scene=scene)


@functools.lru_cache(maxsize=16)
def model_index(key: Structure, scene: bool = False) -> ModelIndex:
    """Ids of the named geoms, bodies, sites, joints, tendons and sensors of a structure's model."""
    return ModelIndex(template(key, scene))


# The model arrays `apply_batch` writes, whole rows (a field's other entries keep the template's
# values, which no variant of the structure changes); the Hill muscle's beyond these.
WRITTEN_FIELDS = (
    "geom_size", "geom_pos", "body_mass", "body_ipos", "body_inertia", "body_pos", "site_pos",
    "dof_armature", "tendon_stiffness", "tendon_stiffnesspoly", "tendon_lengthspring",
    "key_qpos", "key_qvel", "key_ctrl", "actuator_ctrlrange",
)


def written_fields(key: Structure) -> tuple[str, ...]:
    """The model arrays `apply_batch` writes into a copy of this structure's template."""
    if key.muscle_model != "hill":
        return WRITTEN_FIELDS
    return WRITTEN_FIELDS + HILL_FIELDS + (HILL_DYNAMICS_FIELDS if key.activation_dynamics else ())


def apply_parameters(model: mujoco.MjModel, data: mujoco.MjData, plan: RunPlan) -> None:
    """Write what `spec_for(plan.params, plan.scenario, timestep_s=plan.timestep_s).compile()`
    would hold into `model`.

    `model` is a copy of `template(structure(plan.params, plan.scenario))` (any earlier
    variant's numbers are overwritten); `data` any MjData of that structure, used as scratch by
    `mj_setConst`.
    """
    apply_batch([model], data, [plan])


def apply_batch(models: list[mujoco.MjModel], data: mujoco.MjData, plans: list[RunPlan]) -> None:
    """`apply_parameters` for each (model, plan) pair: every written field's values for all
    the variants computed at once in numpy (the operations of a one-by-one write, so the same
    bits), then one whole-row write per field and model, `mj_setConst`, and the statistics.
    The plans share one scenario and `structure` (ValueError if not), the models its
    template's copies."""
    if not plans:
        return
    scenario = plans[0].scenario
    if any(plan.scenario != scenario for plan in plans):
        raise ValueError("apply_batch writes variants of one scenario; batch them apart")
    params_list = [plan.params for plan in plans]
    drives = [plan.drive for plan in plans]
    key = batch_structure(params_list, scenario)
    ix, base = model_index(key), template(key)
    fields = {name: np.array([getattr(base, name)] * len(models)) for name in written_fields(key)}
    scalars = _variant_scalars(params_list, scenario, key, drives)
    write_body_fields(fields, ix, scalars, scenario)
    _write_keyframe(fields, ix, params_list, scalars, key, drives)
    if key.thelen_tendon:
        write_thelen_fields(fields, ix, scalars["laws"])
    if key.muscle_model == "hill":
        write_hill_fields(fields, ix, params_list, scenario, drives)
    _check_copies(models, data, base)
    rows = [(name, list(values)) for name, values in fields.items()]  # each variant's row
    for i, (m, plan) in enumerate(zip(models, plans, strict=True)):
        opt = m.opt
        opt.gravity[:] = (0.0, 0.0, -plan.params.gravity_m_per_s2)
        opt.timestep = plan.timestep_s
        for name, values in rows:
            getattr(m, name)[:] = values[i]
        mujoco.mj_setConst(m, data)
        # mj_setConst leaves mjStatistic alone: the compiler's meaninertia (trace of M(qpos0) /
        # nv, which scales the constraint solver's tolerance) and meanmass are rewritten here
        # (np.sum's own reduction, without its wrapper).
        stat = m.stat
        stat.meaninertia = float(np.add.reduce(m.dof_M0)) / m.nv
        stat.meanmass = float(np.add.reduce(m.body_mass[1:])) / (m.nbody - 1)


def _check_copies(models: list[mujoco.MjModel], data: mujoco.MjData,
                  base: mujoco.MjModel) -> None:
    # Every model a copy of the structure's template (a Hill variant written into an Eq. 1 copy
    # would keep the force actuator's gain type) and the scratch data of its sizes (mj_setConst
    # does not check them): refused before any write, not silently rewritten.
    signature = _signature(base)
    if any(_signature(m) != signature for m in models) or (
            data.ten_length.shape[0], data.act.shape[0]) != (base.ntendon, base.na):
        raise ValueError("apply_batch: the models must be copies of the variants' structure's "
                         "template (`template(structure(params, scenario))`), data of its size")


def _signature(model: mujoco.MjModel) -> tuple:
    return model.na, model.ntendon, model.actuator_gaintype.tobytes()


def _variant_scalars(params_list: list[Parameters], scenario: str, key: Structure,
                     drives: list[Drive]) -> dict[str, Any]:
    """(B,) arrays of the numbers the writes use: lengths [m], masses [kg], the tendon law's
    polynomial (not the Thelen law's: its spline is written apart) and the stretch x0 [m]
    carrying the drive's F(0)."""
    from mtc_mujoco.core.tendon_law import tendon_law

    laws = [tendon_law(p) for p in params_list]
    x0 = [law.elongation(d.start_force_N(p))
          for law, p, d in zip(laws, params_list, drives, strict=True)]
    column: dict[str, Any] = {  # the arrays, and the laws
        name: np.array([getattr(p, name) for p in params_list], dtype=float)
        for name in ("toe_to_ankle_m", "toe_to_heel_m", "shank_length_m", "foot_mass_kg",
                     "body_mass_kg", "ankle_slot_mass_kg", "force_plate_inertia_kg_m2",
                     "tendon_slack_length_m", "muscle_stiffness_N_per_m")
    }
    column["bead_kg"] = np.array([junction_mass_kg(p, scenario) for p in params_list], dtype=float)
    column["x0"] = np.array(x0, dtype=float)  # Drive.start_elongation_m, once
    if not key.thelen_tendon:
        column["polynomial"] = np.array([law.polynomial() for law in laws], dtype=float)  # (B, 3)
    column["laws"] = laws
    return column


def _write_keyframe(f: dict, ix: ModelIndex, params_list: list[Parameters], v: dict,
                    key: Structure, drives: list[Drive]) -> None:
    """The keyframe ``start`` (state and control at t = 0) and the control range [N] (the
    drive's; the Hill muscle's are written over them by `write_hill_fields`)."""
    k, hill = ix.key, key.muscle_model == "hill"
    for i, (params, law, drive) in enumerate(zip(params_list, v["laws"], drives, strict=True)):
        if key.scenario == "free":
            f["key_qpos"][i, k], f["key_qvel"][i, k] = free_keyframe(params, drive)
        else:
            f["key_qpos"][i, k] = 0.0
            f["key_qvel"][i, k] = 0.0
            if not hill:  # junction_z: initial_tendon_velocity_m_per_s (law and x0 above)
                f["key_qvel"][i, k, 4] = float(drive.force_rate_N_per_s(params, 0.0)) / (
                    float(law.stiffness(v["x0"][i])) + params.muscle_stiffness_N_per_m
                )
        if not hill:
            f["key_ctrl"][i, k, 0] = float(drive.force_N(params, 0.0))
            f["actuator_ctrlrange"][i, ix.actuator] = drive.force_range_N(params)


def variant_model(plan: RunPlan) -> mujoco.MjModel:
    """A new model for one plan: a copy of its structure's template with its numbers written
    in (its parameters and step)."""
    key = structure(plan.params, plan.scenario)
    model = copy.copy(template(key))
    apply_parameters(model, _scratch_data(key), plan)
    return model


@functools.lru_cache(maxsize=16)
def _scratch_data(key: Structure) -> mujoco.MjData:
    # mj_setConst's workspace; its contents are never read. One per structure (not thread-safe:
    # the sweep's threads each keep their own, see mtc_mujoco.engines.mujoco.batch).
    return mujoco.MjData(template(key))


def model_arrays(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    """Every numeric array of a model and of its opt and stat structs, by name."""
    out = {}
    for owner, prefix in ((model, ""), (model.opt, "opt."), (model.stat, "stat.")):
        for name in dir(owner):
            if name.startswith("_"):
                continue
            try:
                value = getattr(owner, name)
            except Exception:  # noqa: BLE001 - some attributes refuse to be read
                continue
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                value = np.asarray(value)
            if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
                out[prefix + name] = value
    return out


def diff_models(a: mujoco.MjModel, b: mujoco.MjModel) -> dict[str, float]:
    """Fields in which two models differ: name -> largest |a - b| / max |b| (inf: other shape)."""
    fields_a, fields_b = model_arrays(a), model_arrays(b)
    out = {}
    for name, x in fields_a.items():
        y = fields_b.get(name)
        if y is None or x.shape != y.shape:
            out[name] = float("inf")
        elif x.size and not np.array_equal(x, y):
            scale = max(float(np.max(np.abs(y))), 1e-300)
            out[name] = float(np.max(np.abs(x.astype(float) - y.astype(float)))) / scale
    return out
