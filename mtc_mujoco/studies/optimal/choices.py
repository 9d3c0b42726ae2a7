"""The optimal jump's goals, solvers and mesh limits, defined here with no import, so that the
command line builds its options without loading numpy (`problem` and `files` re-export them)."""

from __future__ import annotations

GOALS = ("jump_height", "takeoff_speed", "effort")
SOLVERS = ("own", "moco")  # trapezoidal collocation (CasADi and IPOPT), or OpenSim Moco
# The coarsest mesh accepted: below it the trapezoidal defects misstate the 10 ms activation
# rise and the take-off speed by more than a per cent (`tests/studies/optimal/test_optimal.py`
# halves meshes).
MIN_MESH = 20
# The finest: twenty times the default, so that a mistyped mesh is refused rather than built
# (the transcription's expressions and IPOPT's time grow with it)
MAX_MESH = 2000
