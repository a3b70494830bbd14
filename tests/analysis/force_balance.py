"""Independent oracle: solve the rigid-spin force balance directly from satellite positions.

In a circular orbit, a formation spinning rigidly at inertial rate w = 1 + beta' (units of the
orbital rate) needs, on satellite i (orbital frame: x local vertical, y local horizontal),

    sum_j k_ij (rho_j - rho_i) = -mu_i diag(w^2 + 2, w^2 - 1) rho_i,

six equations for the three normalised tensions k_j. They are solved by least squares; the
residual says whether the configuration is a true balance.
"""

from __future__ import annotations

import numpy as np

from tether_env.physics.topology import TETHER_ENDS


def triangle_positions(mu, lengths, beta1_deg=0.0):
    """Positions (3, 2) about the mass centre of a triangle with side lengths (l_12, l_23, l_31),
    satellite 1 on +x and satellite 2 at positive y before rotating by ``beta1_deg`` (x -> y)."""
    l1, l2, l3 = lengths
    # Place 1 at the origin, 2 on a ray, 3 from the law of cosines; then rotate so that 1 lies
    # on +x when seen from the mass centre.
    p1 = np.zeros(2)
    p2 = np.array([l1, 0.0])
    cx = (l1**2 + l3**2 - l2**2) / (2 * l1)
    p3 = np.array([cx, -np.sqrt(l3**2 - cx**2)])
    pos = np.array([p1, p2, p3])
    pos -= np.asarray(mu) @ pos
    ang = np.arctan2(pos[0, 1], pos[0, 0])
    pos = pos @ _rot(-ang).T
    if pos[1, 1] < 0:
        pos[:, 1] *= -1.0
    return pos @ _rot(np.radians(beta1_deg)).T


def _rot(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def solve_tensions(mu, positions, spin_rate):
    """Least-squares k (3,) and the relative residual |A k - b| / |b|."""
    w2 = (1.0 + spin_rate) ** 2
    a = np.zeros((6, 3))
    for j, (p, q) in enumerate(TETHER_ENDS):
        a[2 * p : 2 * p + 2, j] += positions[q] - positions[p]
        a[2 * q : 2 * q + 2, j] += positions[p] - positions[q]
    load = -(np.asarray(mu)[:, None] * positions * np.array([w2 + 2.0, w2 - 1.0])).ravel()
    k, *_ = np.linalg.lstsq(a, load, rcond=None)
    return k, float(np.linalg.norm(a @ k - load) / np.linalg.norm(load))


def eq42_lengths(mu, l1, l2):
    """Stretched (l1, l2, l3) satisfying Eq 42 for satellite 1 on the vertical."""
    mu1, mu2, mu3 = mu
    return np.array([l1, l2, np.sqrt(l1**2 + (mu2 - mu3) / (mu2 + mu3) * l2**2)])


def vertex_foot_lengths(mu, vertex, l_adj, l_opp):
    """Side lengths (l_12, l_23, l_31) with the foot of ``vertex`` (0-based) on its opposite side
    at the mass centre of the other two: l_va^2 - l_vb^2 = (mu_b - mu_a)/(mu_a + mu_b) l_ab^2."""
    a, b = (vertex + 1) % 3, (vertex + 2) % 3
    l_vb = np.sqrt(l_adj**2 - (mu[b] - mu[a]) / (mu[a] + mu[b]) * l_opp**2)
    side = {frozenset((vertex, a)): l_adj, frozenset((vertex, b)): l_vb, frozenset((a, b)): l_opp}
    return np.array([side[frozenset(e)] for e in TETHER_ENDS])


def put_on_axis(positions, vertex, axis):
    """Rotate ``positions`` so satellite ``vertex`` lies on +x ('vertical') or +y ('horizontal')."""
    ang = np.arctan2(positions[vertex, 1], positions[vertex, 0])
    target = 0.0 if axis == "vertical" else np.pi / 2
    return positions @ _rot(target - ang).T
