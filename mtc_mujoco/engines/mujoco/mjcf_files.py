"""Where the MJCF model files are: inside the installed package (`mtc_mujoco.mjcf`, mapped from
the repository's top-level `mjcf/` by `pyproject.toml`), found with importlib.resources.

Importing this module does not import mujoco, so the renderer can read the scene's cameras
before the GL backend is fixed.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

from mtc_mujoco.core.errors import RunFailure

MODEL_FILE = "mtc_leg.xml"
SCENE_FILE = "scene.xml"
_SOURCE_TREE = Path(__file__).resolve().parents[3] / "mjcf"  # a checkout run without installing


class ModelFileMissing(RunFailure):
    """An MJCF file of the package is not where the install put it (an install fault)."""


def mjcf_dir() -> Path:
    """The folder holding the package's MJCF files (a real directory on disk)."""
    try:
        root = importlib.resources.files("mtc_mujoco.mjcf")
        # mtc_mujoco.mjcf has no __init__.py, so an installed one is a namespace package and
        # files() gives a MultiplexedPath, whose str() is its repr, not a path; joining a name
        # gives a real pathlib.Path in the package's folder.
        joined = root.joinpath(MODEL_FILE)  # a Traversable: fspath refuses all but paths
        candidate = Path(os.fspath(joined)).parent if isinstance(joined, os.PathLike) else (
            _SOURCE_TREE)
    except (ModuleNotFoundError, TypeError):
        candidate = _SOURCE_TREE
    if not (candidate / MODEL_FILE).is_file() and (_SOURCE_TREE / MODEL_FILE).is_file():
        candidate = _SOURCE_TREE
    return candidate


def mjcf_path(name: str) -> Path:
    """Path of one MJCF file (`mtc_leg.xml` or `scene.xml`); raises ModelFileMissing naming the
    path and the fix when the install lacks it."""
    path = mjcf_dir() / name
    if not path.is_file():
        raise ModelFileMissing(
            f"the model file {path} is missing from the installed package; reinstall it "
            "(pip install --force-reinstall mtc_mujoco, or pip install . from the repository)"
        )
    return path


def model_xml() -> Path:
    """The mechanism, `mtc_leg.xml`."""
    return mjcf_path(MODEL_FILE)


def scene_xml() -> Path:
    """The scene (floor, lights, cameras) that includes the mechanism, `scene.xml`."""
    return mjcf_path(SCENE_FILE)
