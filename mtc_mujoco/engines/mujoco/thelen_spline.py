"""The Thelen (2003) tendon in MuJoCo without callbacks: a spline of dead-band tendons.

MuJoCo's spatial tendon has a polynomial spring f = a y + b y^2 + c y^3 on y = (L - d)+ past a
dead band d. Several such tendons between the same two sites (heel, junction) add up to a
truncated-power cubic spline in L. With knots at 0, 1/4, 1/2, 3/4 and 1 of the toe strain, fitted
by least squares to Thelen's exponential toe under four constraints at the toe's end (force
F_toe, slope k_lin, no curvature, no third derivative) so that the sum is exactly Thelen's
straight line beyond it, the spline is monotonic and close to the curve (how close: the docs'
closed-form page).
`apply_thelen` writes it into the spec: the MJCF's "achilles" tendon is the first piece, the
others are added as invisible tendons "achilles_spline_<k>". `write_thelen_fields` writes the
same numbers (`pieces`, one arithmetic for both) into a compiled Thelen template's copies.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mtc_mujoco.core.tendon_law import THELEN_TOE_FORCE, ThelenTendon
from mtc_mujoco.engines.mujoco.quiet import mujoco

if TYPE_CHECKING:
    from mtc_mujoco.engines.mujoco.variant_fields import ModelIndex

KNOTS_PER_TOE = (0.0, 0.25, 0.5, 0.75, 1.0)
_POWERS = (1, 2, 3)


def fit(law: ThelenTendon) -> tuple[np.ndarray, np.ndarray]:
    """Knots (strain) and coefficients (n_knots, 3) of F/F0 = sum_k sum_p c_kp (e - d_k)+^p
    (read-only arrays, shared between calls)."""
    return _fit_for_strain(law.strain_at_max_force)


@functools.lru_cache(maxsize=256)
def _fit_for_strain(strain_at_max_force: float) -> tuple[np.ndarray, np.ndarray]:
    # The fit (~0.3 ms) reads only the strain: the normalised law is the same for any slack
    # length and F0, so it is solved once per strain.
    law = ThelenTendon(1.0, strain_at_max_force, 1.0)
    etoe = law.toe_strain
    knots = np.array(KNOTS_PER_TOE)  # in u = e / e_toe, well conditioned
    names = [(k, p) for k in range(len(knots)) for p in _POWERS]
    u = np.linspace(0.0, 1.0, 800)
    basis = np.stack([np.maximum(u - knots[k], 0.0) ** p for k, p in names], axis=1)
    target = law._normalised(u * etoe)

    def derivative_row(order: int) -> list[float]:
        row = []
        for k, p in names:
            z = 1.0 - knots[k]
            second = p * (p - 1) * z ** max(p - 2, 0) if p >= 2 else 0.0
            row.append([z**p, p * z ** (p - 1), second, 6.0 if p == 3 else 0.0][order])
        return row

    constraints = np.array([derivative_row(i) for i in range(4)])
    rhs = np.array([THELEN_TOE_FORCE, law.linear_slope * etoe, 0.0, 0.0])
    n = len(names)
    kkt = np.block([[2.0 * basis.T @ basis, constraints.T], [constraints, np.zeros((4, 4))]])
    solution = np.linalg.solve(kkt, np.concatenate([2.0 * basis.T @ target, rhs]))[:n]
    coefficients = np.array([solution[i] / etoe**p for i, (_, p) in enumerate(names)])
    out = knots * etoe, coefficients.reshape(len(knots), len(_POWERS))
    for array in out:
        array.flags.writeable = False
    return out


def pieces(law: ThelenTendon) -> list[tuple[list[float], list[float]]]:
    """Each piece's stiffness polynomial [N/m, N/m^2, N/m^3] and spring length (dead band) [m]."""
    knots, coefficients = fit(law)
    slack, f0 = law.slack_length_m, law.max_force_N
    return [
        ([f0 * a / slack, f0 * b / slack**2, f0 * c / slack**3], [0.0, slack * (1.0 + knot)])
        for knot, (a, b, c) in zip(knots, coefficients, strict=True)
    ]


def apply_thelen(spec: mujoco.MjSpec, law: ThelenTendon) -> None:
    """Write the spline into the spec: stiffness polynomials per metre, dead bands at slack."""
    for k, (stiffness, springlength) in enumerate(pieces(law)):
        if k == 0:
            tendon = spec.tendon("achilles")
        else:
            tendon = spec.add_tendon()
            tendon.name = f"achilles_spline_{k}"
            tendon.wrap_site("heel")
            tendon.wrap_site("junction")
            tendon.rgba = [0.0, 0.0, 0.0, 0.0]
        tendon.stiffness = stiffness
        tendon.springlength = springlength


def write_thelen_fields(fields: dict[str, np.ndarray], index: ModelIndex,
                        laws: Sequence[ThelenTendon]) -> None:
    """The spline of each law into (B, ...) arrays of the model fields (`apply_batch`): piece k
    is tendon index.t_achilles_pieces[k] (MuJoCo 4 keeps the linear coefficient in
    tendon_stiffness, the others in tendon_stiffnesspoly)."""
    for i, law in enumerate(laws):
        for t, (stiffness, springlength) in zip(index.t_achilles_pieces, pieces(law), strict=True):
            fields["tendon_stiffness"][i, t] = stiffness[0]
            fields["tendon_stiffnesspoly"][i, t] = stiffness[1:]
            fields["tendon_lengthspring"][i, t] = springlength
