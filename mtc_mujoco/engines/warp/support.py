"""What MuJoCo Warp is here and what it can run: loading warp and mujoco_warp (an optional
extra) with the package's kernel cache, the devices, the per-step kernels, and which model
fields may differ between the worlds of one batch (`mujoco_warp.put_model(batch_sizes=...)`).
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, MissingDependency
from mtc_mujoco.engines.mujoco.quiet import mujoco

WARP_EXTRA = "pip install 'mtc_mujoco[warp]'"
# dof_length weights the velocity norm of sleeping only (sleep is off in this model) and is not
# batchable in mujoco_warp 4.0; it differs with the foot's size.
IGNORED_FIELDS = frozenset({"dof_length"})


class WarpUnsupported(ArgumentError):
    """The model or the variants use something MuJoCo Warp cannot run; the message says what."""


# --------------------------------------------------------------------------------------------
# Loading warp (optional extra) and its kernels
# --------------------------------------------------------------------------------------------
def kernel_cache_dir() -> Path:
    """Where warp keeps compiled kernels: $WARP_CACHE_PATH if set, else ~/.cache/mtc_mujoco/warp."""
    env = os.environ.get("WARP_CACHE_PATH")
    return Path(env) if env else Path.home() / ".cache" / "mtc_mujoco" / "warp"


@functools.cache
def load_warp() -> tuple[ModuleType, ModuleType]:
    """(warp, mujoco_warp), initialised once with the kernel cache; one-line error if absent."""
    try:
        import warp as wp
    except ImportError:
        raise MissingDependency(
            f"<backend> warp needs MuJoCo Warp, which is not installed; {WARP_EXTRA}"
        ) from None
    cache = kernel_cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    wp.config.kernel_cache_dir = str(cache)  # read by wp.init(), so set first
    # Module loads are logged at INFO, "no CUDA driver" at WARNING; `warp_devices` says which
    # devices there are, so only errors are printed.
    wp.config.log_level = wp.LOG_ERROR
    try:
        import mujoco_warp as mjw
    except ImportError:
        raise MissingDependency(
            f"<backend> warp needs mujoco_warp, which is not installed; {WARP_EXTRA}"
        ) from None
    wp.init()
    return wp, mjw


def warp_devices() -> list[str]:
    """The devices warp can run on here: "cpu" and every "cuda:N"."""
    wp, _ = load_warp()
    return [str(d) for d in wp.get_devices()]


def check_device(device: str) -> None:
    """Refuse, in one line, a device warp does not have here."""
    devices = warp_devices()
    if device not in devices:
        raise ArgumentError(
            f"warp device {device!r} is not available here; choose one of {', '.join(devices)}"
        )


def kernels() -> tuple[Any, Any, Any]:
    """The per-step kernels (their module imports warp, an optional extra)."""
    load_warp()
    from mtc_mujoco.engines.warp import kernels as warp_kernels
    return warp_kernels.set_ctrl, warp_kernels.record, warp_kernels.advance


# --------------------------------------------------------------------------------------------
# Which model fields differ between variants
# --------------------------------------------------------------------------------------------
def _spec_fields(cls: Any) -> tuple[set[str], set[str]]:
    """(array fields of a mujoco_warp dataclass, those with a per-world leading dimension '*')."""
    arrays: set[str] = set()
    batched: set[str] = set()
    for f in dataclasses.fields(cls):
        shape = getattr(f.type, "shape", None)
        if isinstance(shape, tuple) and shape:
            arrays.add(f.name)
            if shape[0] == "*":
                batched.add(f.name)
    return arrays, batched


def differing_fields(models: list[mujoco.MjModel]) -> tuple[list[str], list[str]]:
    """(model fields, option fields) that differ between the compiled variants.

    Raises WarpUnsupported when one of them cannot have a value per world in mujoco_warp.
    """
    _, mjw = load_warp()
    arrays, batched = _spec_fields(mjw.Model)
    _, opt_batched = _spec_fields(mjw.Option)
    base = models[0]
    model_out: list[str] = []
    refused: list[str] = []
    for name in sorted(arrays):
        value = getattr(base, name, None)
        # Keyframes are not used on the device: each world's start state is uploaded itself.
        if not isinstance(value, np.ndarray) or name in IGNORED_FIELDS or name.startswith("key_"):
            continue
        if any(not np.array_equal(getattr(m, name), value) for m in models[1:]):
            (model_out if name in batched else refused).append(name)
    opt_out: list[str] = []
    for name in ("timestep", "gravity", "wind", "magnetic", "density", "viscosity"):
        value = getattr(base.opt, name)
        if any(not np.array_equal(getattr(m.opt, name), value) for m in models[1:]):
            (opt_out if name in opt_batched else refused).append("opt." + name)
    if refused:
        raise WarpUnsupported(
            f"MuJoCo Warp cannot vary {', '.join(refused)} between worlds of one batch; run "
            "these variants with <backend> cpu"
        )
    return model_out, opt_out


def put_model_checked(mjm: mujoco.MjModel, nworld: int = 1, fields: Sequence[str] = ()) -> Any:
    """`mujoco_warp.put_model` with `fields` per world; its NotImplementedError (a feature
    MuJoCo Warp lacks) becomes a one-line WarpUnsupported naming the feature."""
    _, mjw = load_warp()
    try:
        return mjw.put_model(mjm, batch_sizes={f: nworld for f in fields})
    except NotImplementedError as error:
        raise WarpUnsupported(
            f"MuJoCo Warp does not support this model ({error}); use <backend> cpu"
        ) from None
