"""Which satellites each tether joins, and the quantities that follow from it alone.

Tether j (0-based) joins satellites ``TETHER_ENDS[j]`` = (1-2, 2-3, 3-1 in the paper's numbering,
Eqs 1-3); the satellite opposite tether j is ``OPPOSITE[j]``. Every module that loops over tethers
reads these, and the strain, strain rate and in-plane inertia are defined here once, as compiled
scalar functions that the kernel, the env core, the state helpers and the analysis all call.

Units: positions [m], velocities [m per 1/Omega], lengths [m], rates d/dtheta as noted.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TETHER_ENDS = ((0, 1), (1, 2), (2, 0))
TETHER_A = np.array([a for a, _ in TETHER_ENDS])
TETHER_B = np.array([b for _, b in TETHER_ENDS])
OPPOSITE = np.array([3 - a - b for a, b in TETHER_ENDS])


@njit(cache=True, error_model="numpy", inline="always")
def separation(pos, j):
    """(dx, dy, dz, |d|) of d = rho_b - rho_a along tether j, from positions ``pos`` (3, 3) [m]."""
    a = TETHER_A[j]
    b = TETHER_B[j]
    dx = pos[b, 0] - pos[a, 0]
    dy = pos[b, 1] - pos[a, 1]
    dz = pos[b, 2] - pos[a, 2]
    return dx, dy, dz, math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, error_model="numpy")
def tether_strains(pos, lengths, out):
    """Strain eps_j = |rho_b - rho_a| / l_j0 - 1 of each tether into ``out`` (3,); negative = slack.

    ``pos`` (3, 3) [m], ``lengths`` (3,) unstretched lengths l_j0 [m].
    """
    for j in range(3):
        dist = separation(pos, j)[3]
        out[j] = dist / lengths[j] - 1.0


@njit(cache=True, error_model="numpy")
def tether_strain_rates(pos, vel, lengths, rates, theta_dot, out):
    """d eps_j / d theta [1/rad] of each tether into ``out`` (3,).

    The relative speed along the tether over l_j0, minus the reel's share (1 + eps) l_j0' / l_j0;
    ``vel`` are d/dt [m Omega], ``rates`` d l_j0 / d theta [m/rad], ``theta_dot`` d theta/dt.
    """
    for j in range(3):
        a = TETHER_A[j]
        b = TETHER_B[j]
        dx, dy, dz, dist = separation(pos, j)
        dv = (
            dx * (vel[b, 0] - vel[a, 0])
            + dy * (vel[b, 1] - vel[a, 1])
            + dz * (vel[b, 2] - vel[a, 2])
        )
        out[j] = (dv / dist / theta_dot - dist * rates[j] / lengths[j]) / lengths[j]


@njit(cache=True, error_model="numpy")
def inertia_sum(mu, lengths):
    """sum_i mu_i r_i^2 = sum_j mu_a mu_b l_j^2 (paper Eq 60) [m^2], the in-plane moment of inertia
    per unit system mass of a triangle with side lengths ``lengths`` (3,) [m]."""
    total = 0.0
    for j in range(3):
        total += mu[TETHER_A[j]] * mu[TETHER_B[j]] * lengths[j] * lengths[j]
    return total


@njit(cache=True, error_model="numpy")
def spin_rate_after_inertia_change(spin_rate, inertia_before, inertia_after):
    """beta' after the in-plane inertia changes, by conservation of spin angular momentum (Eq 63):
    (1 + beta'_f) I_f = (1 + beta'_0) I_i. Rates relative to the orbital frame, dimensionless."""
    return inertia_before / inertia_after * (1.0 + spin_rate) - 1.0


@njit(cache=True, error_model="numpy")
def inverse_length_sums(lengths, out):
    """sum over the tethers at satellite i of 1 / l_j0 [1/m] into ``out`` (3,)."""
    for i in range(3):
        out[i] = 0.0
    for j in range(3):
        inv = 1.0 / lengths[j]
        out[TETHER_A[j]] += inv
        out[TETHER_B[j]] += inv
