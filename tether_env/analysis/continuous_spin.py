"""Equal-mass steady-spin tension at any orientation (continuous form of paper Eqs 14-30).

For mu_i = 1/3 the in-plane inertia of the equilateral triangle is isotropic, so every orientation
beta_1 is an instantaneous equilibrium. Writing the load diag(w^2 + 2 n3, w^2 - n3) as an isotropic
part plus 3 n3 e_v e_v^T, the tension of tether j is

    k_j = [w^2 + n3 (1/2 + 3 cos(2 (beta_1 - phi_j)))] / 9,   phi = (30, 90, 150) deg,

with w the inertial spin rate and n3 = (a/R)^3 (1 on a circular orbit). At beta_1 = 0, 30, ..., 150
deg this reproduces the paper's tabulated coefficients (2, -5/2, 2), (7/2, -1, -1), ... exactly.
The mean over a turn is (w^2 + n3/2)/9.
"""

from __future__ import annotations

import numpy as np

# beta_1 at which tether j (1-2, 2-3, 3-1) carries its maximum tension (Eqs 21, 26, 30).
PEAK_ANGLE_RAD = np.radians([30.0, 90.0, 150.0])


def equal_mass_tension(inertial_spin, beta1_rad, tidal_factor=1.0) -> np.ndarray:
    """k_j = lambda_j / l_j (..., 3) for equal masses at orientation ``beta1_rad`` (broadcasts).

    Args:
        inertial_spin: w, inertial spin rate in units of Omega (1 + beta' on a circular orbit).
        beta1_rad: angle of satellite 1 from the local vertical [rad].
        tidal_factor: n3 = (a/R)^3.
    """
    w2 = np.asarray(inertial_spin, dtype=np.float64)[..., None] ** 2
    n3 = np.asarray(tidal_factor, dtype=np.float64)[..., None]
    phase = 2.0 * (np.asarray(beta1_rad, dtype=np.float64)[..., None] - PEAK_ANGLE_RAD)
    return (w2 + n3 * (0.5 + 3.0 * np.cos(phase))) / 9.0


def strain_from_tension(tension, unstretched_lengths_m, stiffness_m) -> np.ndarray:
    """Strain eps = k l0 / (C - k l0) of a tether with normalised tension k (Eq 16, corrected)."""
    kl = np.asarray(tension) * np.asarray(unstretched_lengths_m)
    return (
        kl / (np.asarray(stiffness_m)[..., None] - kl)
        if np.ndim(stiffness_m)
        else kl / (stiffness_m - kl)
    )
