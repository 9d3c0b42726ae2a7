"""The OpenGL backend, decided before anything imports mujoco (MuJoCo reads ``MUJOCO_GL`` once,
at its first import, and `import mujoco` raises for a value it does not know).

- Commands that draw nothing call `settle_for_non_drawing()`: an unusable ``MUJOCO_GL`` (a name
  MuJoCo does not know, or a backend whose library is missing) is unset for this process, since
  nothing will draw; a usable one is left alone.
- Renderers call `require_usable()`: an unusable value is refused in one line naming
  ``MUJOCO_GL`` and the package to install (exit 1). Then `choose_gl_backend()` probes EGL, then
  OSMesa, each in a subprocess (so a failed probe cannot spoil this process's import), if
  ``MUJOCO_GL`` is unset, and `check_gl()` proves the chosen one in a subprocess. If ``mujoco``
  was already imported without ``MUJOCO_GL`` (it then picked GLFW, which needs a display),
  `make_renderer` swaps in the chosen headless context class before creating the renderer.
"""

from __future__ import annotations

import ctypes.util
import logging
import os
import platform
import subprocess
import sys
from typing import TYPE_CHECKING

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.outputs.defaults import BACKENDS  # the headless backends the renderers use

if TYPE_CHECKING:  # imported at run time only once the backend is chosen
    import mujoco

log = logging.getLogger(__name__)

# Values MuJoCo 4 accepts on Linux (mujoco/rendering/classic/gl_context.py), and those that
# turn its GL off.
DISABLED = ("disable", "disabled", "off", "false", "0")
KNOWN = ("", "enable", "enabled", "on", "true", "1", "glfw", "glx", "egl", "osmesa")
# backend -> (shared library PyOpenGL loads, Debian package that ships it)
LIBRARIES = {
    "egl": ("EGL", "libegl1 libgl1-mesa-dri"),
    "osmesa": ("OSMesa", "libosmesa6"),
    "glx": ("GL", "libgl1 libglx-mesa0"),
    "glfw": ("GL", "libgl1 libglx-mesa0"),
}
GL_FIX = (
    "install EGL (apt-get install libegl1 libgl1-mesa-dri) or OSMesa (apt-get install "
    "libosmesa6), or set MUJOCO_GL to a backend that works here"
)

_PROBE = """
import os, sys
os.environ['MUJOCO_GL'] = sys.argv[1]
import mujoco
model = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size="1"/></worldbody></mujoco>')
with mujoco.Renderer(model, 32, 32) as renderer:
    renderer.update_scene(mujoco.MjData(model))
    renderer.render()
"""


class GLUnavailable(RunFailure):
    """No OpenGL context can be created (exit 1: the machine, not the options)."""


DISPLAY_FIX = (
    "run it under a virtual display (xvfb-run -a mtc-mujoco ..., apt-get install xvfb) or set "
    "DISPLAY to a running X server"
)


def display_fault() -> str | None:
    """Why no window can open on this machine's display, in a few words; None if one can (or
    it cannot be told: not Linux, a Wayland session, no libX11).

    Asks libX11 itself (XOpenDisplay, then XCloseDisplay): GLFW would print its own warning for
    an unreachable server, and MuJoCo's viewer would then stop in its window thread."""
    if platform.system() != "Linux":
        return None
    display = os.environ.get("DISPLAY", "")
    if not display:
        return None if os.environ.get("WAYLAND_DISPLAY") else "no display is set (DISPLAY)"
    library = ctypes.util.find_library("X11")
    if library is None:
        return None
    x11 = ctypes.CDLL(library)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(display.encode())
    if not handle:
        return f"no display is reachable at DISPLAY={display}"
    x11.XCloseDisplay(handle)
    return None


def _current() -> str:
    return os.environ.get("MUJOCO_GL", "").strip().lower()


def gl_fault(value: str | None = None, drawing: bool = True) -> str | None:
    """Why MUJOCO_GL=`value` (default: the environment's) cannot work here, in one line naming
    MUJOCO_GL and the package to install; None if it can.

    `drawing=False` asks only whether `import mujoco` will succeed (a disabled GL is fine then).
    """
    value = _current() if value is None else value.strip().lower()
    if value in DISABLED:
        if not drawing:
            return None
        return (
            f"MUJOCO_GL={value} turns MuJoCo's rendering off; unset it or set MUJOCO_GL=egl "
            "(apt-get install libegl1 libgl1-mesa-dri) or MUJOCO_GL=osmesa (apt-get install "
            "libosmesa6)"
        )
    if value not in KNOWN or platform.system() != "Linux" and value in ("glx", "egl", "osmesa"):
        return (
            f"MUJOCO_GL={value!r} is not a GL backend MuJoCo knows; set MUJOCO_GL=egl (apt-get "
            "install libegl1 libgl1-mesa-dri) or MUJOCO_GL=osmesa (apt-get install libosmesa6), "
            "or unset it"
        )
    if value in LIBRARIES and platform.system() == "Linux":
        library, package = LIBRARIES[value]
        if ctypes.util.find_library(library) is None:
            return (
                f"MUJOCO_GL={value} needs {library}, which is not installed here; install it "
                f"(apt-get install {package}) or set MUJOCO_GL to another backend"
            )
    return None


def settle_for_non_drawing() -> None:
    """For a command that draws nothing: unset an unusable MUJOCO_GL before mujoco is imported."""
    if "mujoco" in sys.modules:
        return  # too late to matter, and the import already worked
    fault = gl_fault(drawing=False)
    if fault is not None:
        log.info("ignoring MUJOCO_GL for this command, which draws nothing (%s)", fault)
        os.environ.pop("MUJOCO_GL", None)


def require_usable() -> None:
    """For a renderer: refuse an unusable MUJOCO_GL in one line (GLUnavailable, exit 1)."""
    if os.environ.get("MUJOCO_GL") is not None and _current():
        fault = gl_fault()
        if fault is not None:
            raise GLUnavailable(fault)
    elif os.environ.get("MUJOCO_GL") is not None:
        os.environ.pop("MUJOCO_GL")  # set but empty: the same as unset, so probe below


def probe_backend(backend: str, timeout_s: float = 60.0) -> str | None:
    """None if `backend` creates a context in a fresh process, else the reason (one line)."""
    fault = gl_fault(backend)
    if fault is not None:
        return fault
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _PROBE, backend],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
    except subprocess.TimeoutExpired:
        return f"{backend}: no context within {timeout_s:g} s"
    if proc.returncode == 0:
        return None
    lines = [line for line in proc.stderr.strip().splitlines() if line.strip()]
    return f"{backend}: {lines[-1] if lines else f'exit {proc.returncode}'}"


def choose_gl_backend() -> str:
    """The backend MuJoCo will use; sets MUJOCO_GL to egl or osmesa if it is unset.

    An unusable MUJOCO_GL is refused first (`require_usable`)."""
    require_usable()
    chosen = _current()
    if chosen in ("glfw", "glx"):
        fault = display_fault()  # these draw through a display, even offscreen
        if fault is not None:
            if "mujoco" in sys.modules:  # it read MUJOCO_GL at its import: too late to change
                raise GLUnavailable(
                    f"MUJOCO_GL={chosen} draws through a display, and {fault}; unset MUJOCO_GL "
                    f"before importing mujoco (a headless backend is then chosen), or "
                    f"{DISPLAY_FIX}"
                )
            log.info("MUJOCO_GL=%s needs a display (%s); drawing headless instead", chosen, fault)
            os.environ.pop("MUJOCO_GL")
            chosen = ""
    if chosen:
        _match_pyopengl(chosen)
        return chosen
    reasons = []
    for backend in BACKENDS:
        reason = _checked(backend)
        if reason is None:
            os.environ["MUJOCO_GL"] = backend
            _match_pyopengl(backend)
            return backend
        reasons.append(reason)
    raise GLUnavailable(f"no OpenGL context ({'; '.join(reasons)}); {GL_FIX}")


def _match_pyopengl(backend: str) -> None:
    """MuJoCo's EGL and OSMesa contexts need PyOpenGL on the same platform, and MuJoCo sets
    PYOPENGL_PLATFORM only when it is unset: one inherited from another process (a parent that
    rendered with EGL) would make MUJOCO_GL=osmesa fail. Set it while PyOpenGL is not loaded."""
    if backend in BACKENDS and "OpenGL" not in sys.modules:
        if os.environ.get("PYOPENGL_PLATFORM", backend) != backend:
            log.debug(
                "PYOPENGL_PLATFORM=%s set to %s to match MUJOCO_GL",
                os.environ["PYOPENGL_PLATFORM"],
                backend,
            )
        os.environ["PYOPENGL_PLATFORM"] = backend


_PROBED: dict[str, str | None] = {}  # backend -> probe result, once per process


def _checked(backend: str) -> str | None:
    if backend not in _PROBED:
        _PROBED[backend] = probe_backend(backend)
    return _PROBED[backend]


def check_gl() -> str:
    """The chosen backend, proven in a subprocess (once per process) to create a context.

    A failed in-process context leaves MuJoCo unable to try again (the next attempt aborts the
    process), so the check happens in a child process before this one creates a renderer.
    """
    backend = choose_gl_backend()
    reason = _checked(backend)
    if reason is not None:
        raise GLUnavailable(f"no OpenGL context with MUJOCO_GL={backend} ({reason}); {GL_FIX}")
    return backend


def make_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """A mujoco.Renderer, choosing a headless backend first where that is still possible."""
    already = "mujoco" in sys.modules
    backend = check_gl()
    from mujoco.rendering.classic import gl_context

    from mtc_mujoco.engines.mujoco.quiet import mujoco

    if already and getattr(gl_context, "_MUJOCO_GL", None) == "" and backend in BACKENDS:
        # mujoco was imported before MUJOCO_GL was set and picked GLFW; use the headless class.
        if backend == "egl":
            from mujoco.egl import GLContext
        else:
            from mujoco.osmesa import GLContext
        gl_context.GLContext = GLContext
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as error:  # the GL library raises many types; name the fix in one line
        message = str(error).strip().splitlines()
        raise GLUnavailable(
            f"MUJOCO_GL={backend}: {message[-1] if message else type(error).__name__}; {GL_FIX}"
        ) from error
