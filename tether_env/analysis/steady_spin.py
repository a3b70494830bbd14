"""Steady-spin tensions and the taut-tether design limits (paper Eqs 14-15, 21-36, 44-56).

Nomenclature (paper -> code): mu_i -> ``mass_ratios[i-1]`` (m_i/m); beta'_e -> ``spin_rate``
(d beta/d theta, relative to the rotating orbital frame, so the inertial spin is w = 1 + beta' in
units of the orbital rate Omega); beta_1e -> ``beta1_deg``; lambda_j/l_j -> normalised tension
k_j = T_j/(m Omega^2 l_j) (dimensionless); C = EA/(m Omega^2) -> ``stiffness_m`` (m); C_t = C/l_0.
Tether 1 joins satellites 1-2, tether 2 joins 2-3, tether 3 joins 3-1.

Assumptions throughout: circular orbit, motion in the orbital plane, rigid spin (r_i' = beta_i'' =
0), point masses, massless tethers, gravity gradient to O(1/R^3).

Every printed tension formula is one of two "principal orientation" results. With satellite v on
the local vertical (its opposite tether then lies along the local horizontal),

    adjacent tethers (v, a):  k = mu_v mu_a (w^2 + 2)
    opposite tether (a, b):   k = mu_a mu_b [w^2 - 1 - 3 mu_v / (1 - mu_v)]

and with satellite v on the local horizontal (opposite tether along the local vertical),

    adjacent tethers (v, a):  k = mu_v mu_a (w^2 - 1)
    opposite tether (a, b):   k = mu_a mu_b [w^2 + 2 + 3 mu_v / (1 - mu_v)].

Both are exact force balances when the foot of the perpendicular from v onto the opposite tether
is the mass centre of a and b (Eq 42 for v = 1), i.e. when the triangle's principal axes are the
local vertical and horizontal. The tabulated angles beta_1e = 0, 30, ..., 150 deg are where this
happens for an equal-mass equilateral triangle; see ``steady_spin_tensions`` for where it holds
for unequal masses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from tether_env import _validation as check
from tether_env.physics.topology import OPPOSITE, TETHER_ENDS

TABULATED_ANGLE_STEP_DEG = 30.0
ANGLE_MULTIPLE_TOL = 1e-9

# beta_1e / 30 deg -> (satellite on an axis (0-based), axis, paper equations). Equal masses: the
# satellites sit at beta_1e, beta_1e + 120, beta_1e + 240 deg from the local vertical.
_ORIENTATIONS = (
    (0, "vertical", "Eqs 14-15 / 35-36"),
    (2, "horizontal", "Eqs 21-22 / 44-45"),
    (1, "vertical", "Eqs 23-24 / 46-47"),
    (0, "horizontal", "Eqs 25-26 / 48-49"),
    (2, "vertical", "Eqs 27-28 / 50-51"),
    (1, "horizontal", "Eqs 29-30 / 52-53"),
)


def principal_orientation_tensions(
    mu: np.ndarray, inertial_spin_sq: float, vertex: int, axis: str
) -> np.ndarray:
    """Normalised tensions k_j (shape (3,)) with satellite ``vertex`` on the ``axis``.

    ``inertial_spin_sq`` is w^2 = (1 + beta')^2. Exact when the triangle is in the principal
    orientation described in the module docstring.
    """
    adjacent_term = inertial_spin_sq + 2.0 if axis == "vertical" else inertial_spin_sq - 1.0
    shift = 3.0 * mu[vertex] / (1.0 - mu[vertex])
    opposite_term = (
        inertial_spin_sq - 1.0 - shift if axis == "vertical" else inertial_spin_sq + 2.0 + shift
    )
    k = np.empty(3)
    for j, (a, b) in enumerate(TETHER_ENDS):
        k[j] = mu[a] * mu[b] * (opposite_term if OPPOSITE[j] == vertex else adjacent_term)
    return k


def _orientation_index(beta1_deg: float) -> int:
    beta = check.finite_float("beta1_deg", beta1_deg)
    steps = beta / TABULATED_ANGLE_STEP_DEG
    if abs(steps - round(steps)) > ANGLE_MULTIPLE_TOL * max(1.0, abs(steps)):
        raise ValueError(
            "beta1_deg must be a multiple of 30 deg (the paper tabulates 0, 30, ..., 150 and the "
            f"tensions repeat every 180 deg), got {beta1_deg!r}"
        )
    return int(round(steps)) % len(_ORIENTATIONS)


def steady_spin_tensions(
    mass_ratios: Sequence[float], spin_rate: float, beta1_deg: float
) -> np.ndarray:
    """Normalised tether tensions k_j = lambda_j/l_j in the steady spin, paper Eqs 14-53.

    Args:
        mass_ratios: (mu_1, mu_2, mu_3), each > 0, summing to 1.
        spin_rate: beta'_e, spin relative to the orbital frame in units of the orbital rate.
        beta1_deg: beta_1e, angle of satellite 1 from the local vertical, a multiple of 30 deg
            (period 180 deg).

    Returns:
        Array (3,) of k_j = T_j / (m Omega^2 l_j), dimensionless, for tethers 1 (1-2), 2 (2-3),
        3 (3-1). Negative means the tether would have to push (it goes slack).

    Assumptions: circular orbit, in-plane, rigid spin. The printed index conventions of Eqs 35,
    45, 46, 48, 51, 52 ("k" picks the second mass) were checked and are used as printed.

    Exactness (checked against a direct 6x3 force balance in tests/analysis):
      * Equal masses, equilateral triangle: exact at all six angles (the in-plane inertia is
        isotropic, so every orientation is a balance).
      * Unequal masses, triangle obeying Eq 42: exact at beta_1e = 0 and 90 deg (the triangle's
        principal orientations). At 30, 60, 120, 150 deg the rotated Eq-42 triangle has a
        non-zero product of inertia, the gravity-gradient torque is non-zero and no tension set
        balances it (l_10 = l_20, beta' = 0.6: relative least-squares residual 4-5 % of the
        load for mu = (2/6, 1/6, 3/6), 8-12 % for (1/5, 2/5, 2/5) and (3/5, 1/5, 1/5)); the
        printed values are then the tensions of the
        *different* configuration in which satellite 3 (30, 120 deg) or 2 (60, 150 deg) sits on
        the axis with its foot at the mass centre of the other two. That configuration coincides
        with the rotated Eq-42 triangle only for special shapes, e.g. equal masses.
    """
    mu = check.mass_ratios(mass_ratios)
    w = 1.0 + check.finite_float("spin_rate", spin_rate)
    vertex, axis, _ = _ORIENTATIONS[_orientation_index(beta1_deg)]
    return principal_orientation_tensions(mu, w * w, vertex, axis)


def _critical_inertial_spin(mu: np.ndarray) -> float:
    """Smallest |w| = |1 + beta'| keeping every tether taut in every orientation (Eq 54)."""
    return max(math.sqrt(1.0 + 3.0 * m / (1.0 - m)) for m in mu)


def critical_spin_rate(mass_ratios: Sequence[float], retrograde: bool = False) -> float:
    """Critical spin rate beta'_cr for a taut steady spin, paper Eqs 33, 54, 56.

    Prograde: beta' > sqrt(1 + 3 mu_i/(1 - mu_i)) - 1 for all i (Eq 54; 0.581 for equal masses,
    Eq 33). Retrograde: beta' < -sqrt(1 + 3 mu_i/(1 - mu_i)) - 1 (Eq 56; -2.581). The binding i is
    the heaviest satellite: its opposite tether is along the horizontal when it is on the vertical.
    Dimensionless (units of the orbital rate, relative to the orbital frame). Circular orbit,
    in-plane, rigid spin.
    """
    w_cr = _critical_inertial_spin(check.mass_ratios(mass_ratios))
    return -w_cr - 1.0 if retrograde else w_cr - 1.0


def max_steady_spin_tensions(mass_ratios: Sequence[float], spin_rate: float) -> np.ndarray:
    """Maximum over the spin of each tether's normalised tension k_j, shape (3,).

    Tether j peaks when it lies along the local vertical with the opposite satellite o on the
    horizontal: k_j,max = mu_a mu_b [w^2 + 2 + 3 mu_o/(1 - mu_o)] (Eqs 21, 26, 30, 44, 49, 53).
    """
    mu = check.mass_ratios(mass_ratios)
    w = 1.0 + check.finite_float("spin_rate", spin_rate)
    k = np.empty(3)
    for j, (a, b) in enumerate(TETHER_ENDS):
        o = OPPOSITE[j]
        k[j] = mu[a] * mu[b] * (w * w + 2.0 + 3.0 * mu[o] / (1.0 - mu[o]))
    return k


def critical_stiffness(
    mass_ratios: Sequence[float], spin_rate: float, unstretched_lengths_m: float | Sequence[float]
) -> float:
    """Minimum C = EA/(m Omega^2), in metres, for finite strain in every tether, Eqs 32, 34, 55.

    C > k_j,max l_j0 for j = 1, 2, 3 (see ``max_steady_spin_tensions``), so the function returns
    max_j k_j,max l_j0.

    Correction: printed Eq 55 has 3 mu_j/(1 - mu_j) inside the bracket for tether j (j, k) = (1,2),
    (2,3), (3,1); Eqs 44, 49, 53 show the maximum of tether j involves the satellite *opposite*
    it: tether 1 -> mu_3, tether 2 -> mu_1, tether 3 -> mu_2. The corrected form is used. Both agree
    for equal masses (Eq 34: C > (w^2 + 7/2) l_0 / 9). Circular orbit, in-plane, rigid spin.

    Args:
        mass_ratios: (mu_1, mu_2, mu_3).
        spin_rate: beta'_e.
        unstretched_lengths_m: l_j0 in m, scalar (all equal) or 3 values.
    """
    lengths = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    return float(np.max(max_steady_spin_tensions(mass_ratios, spin_rate) * lengths))


def critical_stiffness_ratio(mass_ratios: Sequence[float], spin_rate: float) -> float:
    """(C_t)_cr = C_cr / l_0 for equal tether lengths l_0, dimensionless (Eq 34; 0.67 at
    beta' = 0.6 for equal masses). Corrected Eq 55 for unequal masses."""
    return float(np.max(max_steady_spin_tensions(mass_ratios, spin_rate)))
