"""The in-vivo preset in the engines: the fully active muscle held isometric at its start fibre
length pulls the tendon with Peltonen et al.'s (2010) 3.5 kN, in MuJoCo and in the bond graph.

The hold: the paper scenario (plate held by the force plate's inertia, so the muscle-tendon
unit keeps its length), excitation u = 1 from the activation a0 that holds the start force, and
the start force F(0) set to the preset's isometric force, so a0 = 1: the tendon starts stretched
to 3.5 kN, the fibres at l_opt, and nothing moves. What the run checks is each engine's muscle:
its F_max, its pennation (MuJoCo's gear cos(alpha)) and the start length it maps to l_opt (MuJoCo's
lengthrange).

Why 0.5 %: the preset itself is exact (`tests/core/test_presets.py` holds the closed form to
1e-12), so what remains is the engine's own error, and the check must fail on a mis-scaled
muscle. The engines' error in a static hold is far below 0.5 %: the 0.05 kg junction bead's
weight, 0.5 N along the tendon, is 1.4e-4 of 3.5 kN, and MuJoCo's soft loop closure adds a few
1e-5 (measured: 3.6e-5 MuJoCo, 1.2e-7 the bond graph). The smallest mistakes it must catch:
a muscle scaled without its pennation pulls 4.8 % less (cos 17.8 deg = 0.952); a start fibre
length mapped 2.5 % of l_opt off lowers MuJoCo's FL by 0.5 % (FL = 1 - 8 dL^2 near l_opt). And
0.5 % is the tolerance the package holds MuJoCo's Hill muscle to on the paper scenario's tendon
force against the bond graph (`compare --muscle hill`), of which this hold is the static case;
it is a third of the rounding of Peltonen's 3.5 kN (0.05 kN, 1.4 %), a thirty-fourth of its SD.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.core.presets import PELTONEN_MAX_TENDON_FORCE_N, isometric_line_force_per_newton
from mtc_mujoco.engines.simulate import simulate

HOLD_S = 0.05  # a static hold: a short window shows it as well as a long one


@pytest.mark.parametrize("engine", ["mujoco", "bondgraph"])
def test_the_fully_active_muscle_held_at_its_start_length_pulls_3_5_kN(engine):
    preset = Parameters.preset("in-vivo")
    isometric_N = isometric_line_force_per_newton(preset) * preset.hill_max_isometric_force_N
    result = simulate("paper", engine, preset="in-vivo", hill_activation="maximal",
                      force_offset_N=isometric_N, duration_s=HOLD_S)
    ts = result.timeseries
    # fully active throughout (u = 1 from a0 = 1; 1e-9: round-off of the activation state)
    assert_allclose(ts["activation"], 1.0, rtol=0, atol=1e-9)
    # isometric: the fibres stay at l_opt (1e-4 of it: the engines' static residual is 1e-5)
    assert_allclose(ts["fibre_length_m"], preset.hill_optimal_fibre_length_m, rtol=1e-4)
    # the tendon's force over the hold: 3.5 kN within 0.5 % (the module docstring says why)
    assert_allclose(ts["tendon_force_N"], PELTONEN_MAX_TENDON_FORCE_N, rtol=5e-3)
    assert result.plan.preset == "in-vivo"
    assert np.all(np.isfinite(ts["tendon_force_N"]))
