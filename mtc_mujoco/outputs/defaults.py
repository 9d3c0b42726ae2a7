"""The outputs' option defaults that the command line shows in its options: the headless GL
backends, the clip's frame rate and shortest length, the viewer's slowdown. Defined here, with
no import, so that the command line builds its parser without loading numpy, mujoco or
matplotlib; `gl`, `rendering` and `viewer` re-export them."""

from __future__ import annotations

BACKENDS = ("egl", "osmesa")  # the headless GL backends the renderers use (`outputs.gl`)

DEFAULT_FPS = 30.0
# A default clip lasts at least this long on screen: the paper run (0.57 s) and the free run
# (0.22 s to take-off) are over too fast to watch in real time.
MIN_CLIP_S = 3.0
# Simulation runs this many times slower than the wall clock by default: the paper run
# (0.571 s) then lasts 5.7 s on screen, the free run's push (0.224 s to take-off) 2.2 s.
DEFAULT_SLOWDOWN = 10.0
