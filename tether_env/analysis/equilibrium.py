"""Reference steady-spin configuration (satellite 1 on the local vertical, beta_1e = 0):
strains, stretched lengths, the Eq 43 closure for the third tether and the geometry, paper
Eqs 16-20 and 35-43.

Nomenclature as in ``tether_env.analysis.steady_spin``: k_j = lambda_j/l_j (dimensionless),
C = EA/(m Omega^2) in m (``stiffness_m``), l_j0 unstretched and l_j stretched lengths in m.
Tether 1 joins satellites 1-2, tether 2 joins 2-3, tether 3 joins 3-1. Assumptions: circular
orbit, in-plane, rigid spin, linear-elastic tethers (T = EA eps).

Elasticity: T_j = EA eps_j and k_j = T_j/(m Omega^2 l_j) give eps_j = k_j l_j / C, hence
eps_j = k_j l_j0 / (C - k_j l_j0) (Eqs 16, 37) and l_j = l_j0 / (1 - k_j l_j0 / C). Printed Eqs 17,
38 and 43 write the factor as 1 - lambda_j/(l_j C), which is not dimensionless; the factor used
here, 1 - (lambda_j/l_j) l_j0 / C, is the one consistent with Eqs 16/37 (see docs/errata.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from tether_env import _validation as check
from tether_env.analysis.steady_spin import steady_spin_tensions
from tether_env.errors import InfeasibleConfigurationError
from tether_env.physics.steady_strain import unstretched_from_stretched

EQ42_RELATIVE_TOL = 1e-6


class EquilibriumGeometry(NamedTuple):
    """Steady-spin geometry at beta_1e = 0 (Eqs 39-41): distances from the mass centre in m and
    the angle of satellite 2 from the local vertical in deg."""

    r1_m: float
    r2_m: float
    beta2_deg: float


def _reference_tensions(mu: np.ndarray, spin_rate: float) -> np.ndarray:
    """k_j at beta_1e = 0 (Eqs 35-36), requiring every tether taut."""
    k = steady_spin_tensions(mu, spin_rate, 0.0)
    if np.any(k <= 0.0):
        raise InfeasibleConfigurationError(
            f"spin_rate={spin_rate!r} leaves tether(s) {list(np.flatnonzero(k <= 0.0) + 1)} slack "
            f"at beta_1e = 0 (normalised tensions {k.tolist()}); a taut steady spin needs "
            "|1 + spin_rate| large enough (see critical_spin_rate)"
        )
    return k


def _stretch_factor(k: np.ndarray, l0: np.ndarray, c: float) -> np.ndarray:
    """1 - k_j l_j0 / C (> 0 for a finite strain, Eq 32)."""
    factor = 1.0 - k * l0 / c
    if np.any(factor <= 0.0):
        raise InfeasibleConfigurationError(
            f"stiffness_m={c!r} is too small: tether(s) {list(np.flatnonzero(factor <= 0.0) + 1)} "
            f"need C > k_j l_j0 = {(k * l0).tolist()} m (Eq 32) for a finite strain"
        )
    return factor


def equilibrium_strains(
    mass_ratios: Sequence[float],
    spin_rate: float,
    unstretched_lengths_m: float | Sequence[float],
    stiffness_m: float,
) -> np.ndarray:
    """Tether strains eps_j (shape (3,), dimensionless) in the beta_1e = 0 steady spin, Eqs 16, 37.

    eps_j = k_j l_j0 / (C - k_j l_j0) with k_j from Eqs 35-36. The lengths should satisfy Eq 43
    (see ``third_tether_length``) for the configuration to exist when mu_2 != mu_3; the strains
    themselves do not depend on that. Raises ``InfeasibleConfigurationError`` if a tether is slack
    (k_j <= 0) or C <= k_j l_j0.
    """
    mu = check.mass_ratios(mass_ratios)
    l0 = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    c = check.positive_float("stiffness_m", stiffness_m)
    k = _reference_tensions(mu, check.finite_float("spin_rate", spin_rate))
    return k * l0 / c / _stretch_factor(k, l0, c)


def stretched_lengths(
    mass_ratios: Sequence[float],
    spin_rate: float,
    unstretched_lengths_m: float | Sequence[float],
    stiffness_m: float,
) -> np.ndarray:
    """Stretched lengths l_j = l_j0 / (1 - k_j l_j0 / C) in m, shape (3,): corrected Eqs 17, 38."""
    l0 = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    return l0 * (1.0 + equilibrium_strains(mass_ratios, spin_rate, l0, stiffness_m))


def _check_triangle(lengths: np.ndarray, name: str) -> None:
    longest = float(np.max(lengths))
    if longest >= float(np.sum(lengths)) - longest:
        raise InfeasibleConfigurationError(
            f"{name}={lengths.tolist()} violate the triangle inequality (longest side must be "
            "shorter than the sum of the other two)"
        )


def third_tether_length(
    mass_ratios: Sequence[float],
    spin_rate: float,
    l10_m: float,
    l20_m: float,
    stiffness_m: float,
) -> float:
    """Unstretched length l_30 in m that makes the beta_1e = 0 steady spin exist, Eq 43.

    Stretch tethers 1 and 2 with k_1, k_2 (Eqs 35-36), close the triangle with Eq 42,
    l_3^2 = l_1^2 + (mu_2 - mu_3)/(mu_2 + mu_3) l_2^2, and unstretch:
    l_30 = l_3 / (1 + k_3 l_3 / C).
    Uses the corrected factor 1 - k_j l_j0 / C of Eq 43 (printed 1 - lambda_j/(l_j C)). For
    mu_2 = mu_3 this gives l_30 = l_10 for any l_20 (paper, after Eq 43).

    Raises ``InfeasibleConfigurationError`` if a tether is slack, C <= k_j l_j0, l_3^2 <= 0, or
    the stretched lengths violate the triangle inequality.
    """
    mu = check.mass_ratios(mass_ratios)
    c = check.positive_float("stiffness_m", stiffness_m)
    l0_12 = np.array([check.positive_float("l10_m", l10_m), check.positive_float("l20_m", l20_m)])
    k = _reference_tensions(mu, check.finite_float("spin_rate", spin_rate))
    l1, l2 = l0_12 / _stretch_factor(k[:2], l0_12, c)
    l3_sq = l1 * l1 + (mu[1] - mu[2]) / (mu[1] + mu[2]) * l2 * l2
    if l3_sq <= 0.0:
        raise InfeasibleConfigurationError(
            f"Eq 42 gives l3^2 = {l3_sq!r} m^2 <= 0 for l10_m={l10_m!r}, l20_m={l20_m!r}, "
            f"mass_ratios={mu.tolist()}: choose l20_m shorter relative to l10_m"
        )
    l3 = math.sqrt(l3_sq)
    _check_triangle(np.array([l1, l2, l3]), "stretched lengths")
    return float(unstretched_from_stretched(l3, k[2], c))


def equilibrium_geometry(
    mass_ratios: Sequence[float], stretched_lengths_m: Sequence[float]
) -> EquilibriumGeometry:
    """r_1e, r_2e (m) and beta_2e (deg) of the beta_1e = 0 steady spin, Eqs 18-20 and 39-41.

    r_1e^2 = -mu_2 mu_3 l_2^2 + (mu_2 + mu_3)(mu_2 l_1^2 + mu_3 l_3^2)            (Eq 39)
    r_2e^2 = -mu_3 mu_1 l_3^2 + (mu_3 + mu_1)(mu_3 l_2^2 + mu_1 l_1^2)            (Eq 40)
    beta_2e = arccos[-mu_1 r_1e / ((mu_2 + mu_3) r_2e)]                        (Eq 41)

    Eqs 39-40 hold for any triangle; Eq 41 needs tether 2 horizontal, i.e. Eq 42, which is
    checked (relative tolerance 1e-6) and raises ``InfeasibleConfigurationError`` otherwise.
    beta_2e is returned in [0, 180] deg (satellite 2 on the +y side).
    """
    mu = check.mass_ratios(mass_ratios)
    l1, l2, l3 = check.triple("stretched_lengths_m", stretched_lengths_m)
    _check_triangle(np.array([l1, l2, l3]), "stretched_lengths_m")
    eq42_gap = l1 * l1 + (mu[1] - mu[2]) / (mu[1] + mu[2]) * l2 * l2 - l3 * l3
    if abs(eq42_gap) > EQ42_RELATIVE_TOL * max(l1, l2, l3) ** 2:
        raise InfeasibleConfigurationError(
            f"stretched_lengths_m={[l1, l2, l3]!r} violate Eq 42 (l1^2 + (mu2-mu3)/(mu2+mu3) l2^2 "
            f"- l3^2 = {eq42_gap!r} m^2): no steady spin with satellite 1 on the vertical"
        )
    r1 = math.sqrt(-mu[1] * mu[2] * l2**2 + (mu[1] + mu[2]) * (mu[1] * l1**2 + mu[2] * l3**2))
    r2 = math.sqrt(-mu[2] * mu[0] * l3**2 + (mu[2] + mu[0]) * (mu[2] * l2**2 + mu[0] * l1**2))
    cos_beta2 = -mu[0] * r1 / ((mu[1] + mu[2]) * r2)
    return EquilibriumGeometry(r1, r2, math.degrees(math.acos(max(-1.0, min(1.0, cos_beta2)))))
