"""Equal-mass steady-spin tension at any orientation (continuous form of paper Eqs 14-30).

For mu_i = 1/3 the in-plane inertia of the equilateral triangle is isotropic, so every orientation
beta_1 is an instantaneous equilibrium. Writing the load diag(w^2 + 2 n3, w^2 - n3) as an isotropic
part plus 3 n3 e_v e_v^T, the tension of tether j is

    k_j = [w^2 + n3 (1/2 + 3 cos(2 (beta_1 - phi_j)))] / 9,   phi = (30, 90, 150) deg,

with w the inertial spin rate and n3 = (a/R)^3 (1 on a circular orbit). At beta_1 = 0, 30, ..., 150
deg this reproduces the paper's tabulated coefficients (2, -5/2, 2), (7/2, -1, -1), ... exactly.
The mean over a turn is (w^2 + n3/2)/9. The formulas themselves are the compiled scalar functions
of :mod:`tether_env.physics.steady_strain` (which the env core calls); this module broadcasts them.
"""

from __future__ import annotations

import numpy as np

from tether_env.physics import steady_strain


def _flat(*values) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """The broadcast shape of ``values`` and each broadcast to it as a flat float64 array."""
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in values))
    return arrays[0].shape, [np.ascontiguousarray(a).reshape(-1) for a in arrays]


def equal_mass_tension(inertial_spin, beta1_rad, tidal_factor=1.0) -> np.ndarray:
    """k_j = lambda_j / l_j (..., 3) for equal masses at orientation ``beta1_rad`` (broadcasts).

    Numpy wrapper of :func:`tether_env.physics.steady_strain.equal_mass_tension`.

    Args:
        inertial_spin: w, inertial spin rate in units of Omega (1 + beta' on a circular orbit).
        beta1_rad: angle of satellite 1 from the local vertical [rad].
        tidal_factor: n3 = (a/R)^3.
    """
    shape, (spin, beta1, tide) = _flat(inertial_spin, beta1_rad, tidal_factor)
    out = np.empty((*shape, 3))
    steady_strain.equal_mass_tensions_v(spin, beta1, tide, out.reshape(-1, 3))
    return out


def strain_from_tension(tension, unstretched_lengths_m, stiffness_m) -> np.ndarray:
    """Strain eps = k l0 / (C - k l0) of a tether with normalised tension k (Eq 16, corrected).

    Numpy wrapper of :func:`tether_env.physics.steady_strain.strain_from_tension`; ``tension`` and
    ``unstretched_lengths_m`` broadcast, an array ``stiffness_m`` (...) against their (..., 3).
    """
    c = np.asarray(stiffness_m, dtype=np.float64)
    shape, (k, l0, c) = _flat(tension, unstretched_lengths_m, c[..., None] if c.ndim else c)
    out = np.empty(shape)
    steady_strain.strains_from_tensions_v(k, l0, c, out.reshape(-1))
    return out[()]
