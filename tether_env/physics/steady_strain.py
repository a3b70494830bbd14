"""Equal-mass steady-spin tension and strain at any orientation (continuous form of Eqs 14-30).

For mu_i = 1/3 every orientation beta_1 of the equilateral triangle is an instantaneous
equilibrium, and the normalised tension of tether j is

    k_j = [w^2 + n3 (1/2 + 3 cos(2 (beta_1 - phi_j)))] / 9,   phi = (30, 90, 150) deg,

(w the inertial spin [Omega], n3 = (a/R)^3), with mean over a turn (w^2 + n3/2) / 9; the strain
of a tether of unstretched length l0 under k is eps = k l0 / (C - k l0) (Eq 16, corrected).
The derivation is in :mod:`tether_env.analysis.continuous_spin`, which wraps these functions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# beta_1 at which tether j (1-2, 2-3, 3-1) carries its maximum tension (Eqs 21, 26, 30).
PEAK_ANGLE_RAD = np.radians(np.array([30.0, 90.0, 150.0]))


@njit(cache=True, error_model="numpy")
def equal_mass_tension(inertial_spin, beta1_rad, tidal_factor, j):
    """k_j (dimensionless) of tether ``j`` for equal masses at orientation ``beta1_rad`` [rad]."""
    phase = 2.0 * (beta1_rad - PEAK_ANGLE_RAD[j])
    return (inertial_spin * inertial_spin + tidal_factor * (0.5 + 3.0 * math.cos(phase))) / 9.0


@njit(cache=True, error_model="numpy")
def mean_equal_mass_tension(inertial_spin, tidal_factor):
    """Mean of k_j over a turn, (w^2 + n3 / 2) / 9."""
    return (inertial_spin * inertial_spin + 0.5 * tidal_factor) / 9.0


@njit(cache=True, error_model="numpy")
def strain_from_tension(tension, unstretched_length_m, stiffness_m):
    """Strain eps = k l0 / (C - k l0) of a tether with normalised tension k (Eq 16, corrected)."""
    kl = tension * unstretched_length_m
    return kl / (stiffness_m - kl)


@njit(cache=True, error_model="numpy")
def unstretched_from_stretched(stretched_length_m, tension, stiffness_m):
    """Unstretched length l0 = l / (1 + k l / C) [m] of a tether of stretched length l [m] under
    normalised tension k (the inverse of Eq 17, corrected; used to close Eq 43)."""
    return stretched_length_m / (1.0 + tension * stretched_length_m / stiffness_m)


@njit(cache=True, error_model="numpy")
def steady_strains(stiffness_m, lengths, inertial_spin, beta1_rad, tidal_factor, out):
    """Equal-mass steady-spin strain of each tether into ``out`` (3,) at the current orientation;
    returns the mean steady strain eps_bar (the mean tension's strain, averaged over tethers)."""
    kbar = mean_equal_mass_tension(inertial_spin, tidal_factor)
    mean = 0.0
    for j in range(3):
        k = equal_mass_tension(inertial_spin, beta1_rad, tidal_factor, j)
        out[j] = strain_from_tension(k, lengths[j], stiffness_m)
        mean += strain_from_tension(kbar, lengths[j], stiffness_m) / 3.0
    return mean


@njit(cache=True, error_model="numpy")
def equal_mass_tensions_v(inertial_spin, beta1_rad, tidal_factor, out):
    """:func:`equal_mass_tension` over flat arrays (N,) into ``out`` (N, 3)."""
    for n in range(inertial_spin.shape[0]):
        for j in range(3):
            out[n, j] = equal_mass_tension(inertial_spin[n], beta1_rad[n], tidal_factor[n], j)


@njit(cache=True, error_model="numpy")
def strains_from_tensions_v(tension, unstretched_length_m, stiffness_m, out):
    """:func:`strain_from_tension` over flat arrays (N,) into ``out`` (N,)."""
    for n in range(tension.shape[0]):
        out[n] = strain_from_tension(tension[n], unstretched_length_m[n], stiffness_m[n])
