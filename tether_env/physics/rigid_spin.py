"""Tensions of a rigidly spinning triangle of any shape and masses (the general form of Eqs 14-30).

A rigid triangle spinning at the inertial rate w [Omega] about the orbit normal, at true anomaly
theta, needs on satellite i the force (per unit system mass m Omega^2, positions r_i [m] about the
mass centre, in the orbital plane)

    f_i = -mu_i [(w^2 - n3) r_i + 3 n3 (r_i . v) v] + mu_i alpha J r_i,

v the local vertical (cos theta, sin theta) in inertial X-Y, n3 = (a/R)^3 the tidal factor, J the
rotation by +90 deg and alpha the angular acceleration that the gravity-gradient torque imposes
(zero in the principal orientations and for an isotropic triangle). Tether j (satellites a, b)
pulls a towards b with k_j (r_b - r_a), k_j = T_j / (m Omega^2 l_j) the normalised tension of the
paper. The forces on satellites 1 and 2 give four equations in (k_1, k_2, k_3, alpha); the third
satellite's follow from the momentum balance. Nothing here assumes equal masses, equal lengths or
Eq 42: for mu_i = 1/3 and an equilateral triangle the result is
:func:`tether_env.physics.steady_strain.equal_mass_tension` at every orientation, and for an Eq 42
triangle with satellite 1 on the vertical it is Eqs 35-36 (both tested).

The pure spin term alone gives k_j = mu_a mu_b w^2 whatever the shape (the centripetal pull of
each satellite towards the mass centre), so only the tidal term can slacken a tether.

Units: positions [m], w and alpha in Omega and Omega^2, k dimensionless.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .steady_strain import strain_from_tension
from .topology import TETHER_A, TETHER_B


@njit(cache=True, error_model="numpy")
def _solve4(a, b):
    """Solve the 4 x 4 system ``a x = b`` in place (Gaussian elimination, partial pivoting);
    returns x in ``b``, or NaNs when ``a`` is singular (a degenerate triangle)."""
    n = 4
    for col in range(n):
        piv = col
        for r in range(col + 1, n):
            if abs(a[r, col]) > abs(a[piv, col]):
                piv = r
        if abs(a[piv, col]) < 1e-300:
            b[:] = np.nan
            return
        if piv != col:
            for c in range(n):
                a[col, c], a[piv, c] = a[piv, c], a[col, c]
            b[col], b[piv] = b[piv], b[col]
        for r in range(col + 1, n):
            f = a[r, col] / a[col, col]
            for c in range(col, n):
                a[r, c] -= f * a[col, c]
            b[r] -= f * b[col]
    for r in range(n - 1, -1, -1):
        s = b[r]
        for c in range(r + 1, n):
            s -= a[r, c] * b[c]
        b[r] = s / a[r, r]


@njit(cache=True, error_model="numpy")
def rigid_spin_tensions(pos, mu, inertial_spin, theta, tidal_factor, out):
    """Normalised tensions k_j (3,) of the rigid spin into ``out``; returns alpha [Omega^2].

    ``pos`` (3, >=2) inertial positions about the mass centre [m] (only X, Y are read: the
    orbital plane), ``mu`` (3,) mass ratios, ``inertial_spin`` w [Omega], ``theta`` the true
    anomaly [rad] (the local vertical), ``tidal_factor`` n3 (1 on a circular orbit).
    """
    a = np.zeros((4, 4))
    b = np.zeros(4)
    vx, vy = math.cos(theta), math.sin(theta)
    w2 = inertial_spin * inertial_spin
    for i in range(2):
        x, y = pos[i, 0], pos[i, 1]
        along_v = x * vx + y * vy
        b[2 * i] = -mu[i] * ((w2 - tidal_factor) * x + 3.0 * tidal_factor * along_v * vx)
        b[2 * i + 1] = -mu[i] * ((w2 - tidal_factor) * y + 3.0 * tidal_factor * along_v * vy)
        a[2 * i, 3] = mu[i] * y  # - mu_i alpha (J r_i)_x = + mu_i alpha y_i
        a[2 * i + 1, 3] = -mu[i] * x
        for j in range(3):
            ta, tb = TETHER_A[j], TETHER_B[j]
            if i == ta:
                a[2 * i, j] = pos[tb, 0] - pos[ta, 0]
                a[2 * i + 1, j] = pos[tb, 1] - pos[ta, 1]
            elif i == tb:
                a[2 * i, j] = pos[ta, 0] - pos[tb, 0]
                a[2 * i + 1, j] = pos[ta, 1] - pos[tb, 1]
    _solve4(a, b)
    for j in range(3):
        out[j] = b[j]
    return b[3]


@njit(cache=True, error_model="numpy")
def rigid_steady_strains(stiffness_m, lengths, pos, mu, inertial_spin, theta, tidal_factor, out):
    """Steady strain of each tether of the rigid spin through ``pos`` into ``out`` (3,); returns
    eps_bar, the mean over tethers of the strain of mu_a mu_b (w^2 + n3/2) (the turn-averaged
    tension; (w^2 + n3/2)/9 for equal masses, as in ``steady_strain.steady_strains``).

    ``lengths`` (3,) unstretched lengths [m], ``stiffness_m`` C [m]; the other arguments as in
    :func:`rigid_spin_tensions`.
    """
    rigid_spin_tensions(pos, mu, inertial_spin, theta, tidal_factor, out)
    mean = 0.0
    for j in range(3):
        pair = mu[TETHER_A[j]] * mu[TETHER_B[j]]
        kbar = pair * (inertial_spin * inertial_spin + 0.5 * tidal_factor)
        out[j] = strain_from_tension(out[j], lengths[j], stiffness_m)
        mean += strain_from_tension(kbar, lengths[j], stiffness_m) / 3.0
    return mean


@njit(cache=True, error_model="numpy")
def triangle_positions(mu, lengths, beta1, out):
    """Positions (3, 3) [m] about the mass centre of the triangle with sides ``lengths`` (tether
    1: satellites 1-2, 2: 2-3, 3: 3-1) with satellite 1 at ``beta1`` [rad] from the local vertical
    at theta = 0 (inertial X), satellites 1, 2, 3 counter-clockwise; returns False (and NaNs)
    when the sides violate the triangle inequality."""
    l1, l2, l3 = lengths[0], lengths[1], lengths[2]
    # satellite 1 at the origin, 2 on +x, 3 above: |r3 - r1| = l3, |r3 - r2| = l2
    x3 = (l1 * l1 + l3 * l3 - l2 * l2) / (2.0 * l1)
    h2 = l3 * l3 - x3 * x3
    if not h2 > 0.0:
        out[:] = np.nan
        return False
    px = np.array([0.0, l1, x3])
    py = np.array([0.0, 0.0, math.sqrt(h2)])
    cx = mu[0] * px[0] + mu[1] * px[1] + mu[2] * px[2]
    cy = mu[0] * py[0] + mu[1] * py[1] + mu[2] * py[2]
    # rotate so that satellite 1 lies at beta1 from +X
    ang = math.atan2(py[0] - cy, px[0] - cx)
    rot = beta1 - ang
    c, s = math.cos(rot), math.sin(rot)
    for i in range(3):
        dx, dy = px[i] - cx, py[i] - cy
        out[i, 0] = c * dx - s * dy
        out[i, 1] = s * dx + c * dy
        out[i, 2] = 0.0
    return True


@njit(cache=True, error_model="numpy")
def min_rigid_spin_tension(mu, lengths, spin_rate, tidal_factor, n_angles):
    """The least k_j / (mu_a mu_b) over tethers and ``n_angles`` orientations in [0, pi) of the
    rigid triangle whose spin relative to the orbital frame is ``spin_rate`` at its fastest
    orientation; -inf if it cannot turn through every orientation.

    The spin varies along a turn by the pitch energy integral of a circular orbit,
    beta'(beta)^2 = beta'_max^2 - 3 n3 (Y_max - Y(beta)) / I, with Y = sum mu_i y_i^2 the second
    moment along the local vertical and I = sum mu_i r_i^2 (the gravity gradient speeds the
    triangle up as its long axis turns towards the vertical). Taking ``spin_rate`` as the
    fastest value is the worst case for a triangle whose spin is known at one orientation only.
    """
    pos = np.empty((3, 3))
    y2 = np.empty(n_angles)
    inertia = 0.0
    for n in range(n_angles):
        if not triangle_positions(mu, lengths, math.pi * n / n_angles, pos):
            return -np.inf
        y2[n] = mu[0] * pos[0, 0] ** 2 + mu[1] * pos[1, 0] ** 2 + mu[2] * pos[2, 0] ** 2
        if n == 0:
            for i in range(3):
                inertia += mu[i] * (pos[i, 0] ** 2 + pos[i, 1] ** 2)
    y_max = np.max(y2)
    k = np.empty(3)
    least = np.inf
    for n in range(n_angles):
        rate_sq = spin_rate * spin_rate - 3.0 * tidal_factor * (y_max - y2[n]) / inertia
        if rate_sq < 0.0:
            return -np.inf
        w = 1.0 + math.copysign(math.sqrt(rate_sq), spin_rate)
        triangle_positions(mu, lengths, math.pi * n / n_angles, pos)
        rigid_spin_tensions(pos, mu, w, 0.0, tidal_factor, k)
        for j in range(3):
            least = min(least, k[j] / (mu[TETHER_A[j]] * mu[TETHER_B[j]]))
    return least
