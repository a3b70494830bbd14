"""Taut steady spin of a triangle of any shape: the tensions, the critical spin and the test of a
reconfiguration target (the generalisation of Eqs 14-30, 54 and 63-64 to unequal lengths).

The paper's steady spins are the equilateral triangle (every orientation, equal masses) and the
Eq 42 triangle in its principal orientations. A triangle of three unequal sides has unequal
principal moments, so the gravity gradient torques it: the rigid spin speeds up and slows down
along a turn (the pitch energy integral of a circular orbit) and the tensions carry the angular
acceleration. :func:`min_steady_spin_tension` takes both into account
(:func:`tether_env.physics.rigid_spin.min_rigid_spin_tension`): the least tension over every
orientation of the turn. Nomenclature as in :mod:`tether_env.analysis.steady_spin`; lengths in
m, tether 1: satellites 1-2, 2: 2-3, 3: 3-1. Assumptions: circular orbit, in-plane, rigid,
point masses, massless tethers; the tensions use the given (unstretched) lengths as the
geometry, as Eq 61 does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from tether_env import _validation as check
from tether_env.analysis.deployment import spin_rate_after_length_change
from tether_env.physics.rigid_spin import (
    min_rigid_spin_tension,
    rigid_spin_tensions,
    triangle_positions,
)

# Orientations per half turn over which the least tension is taken (the tensions have period
# pi; the least over this grid is within ~(pi/N)^2 of the true least).
ORIENTATIONS_PER_HALF_TURN = 180
CRITICAL_SPIN_BRACKET = (0.0, 20.0)
CRITICAL_SPIN_TOL = 1e-9


def triangle_is_valid(lengths_m: Sequence[float], flatness_margin: float = 0.0) -> bool:
    """Whether every side is shorter than (1 - ``flatness_margin``) x the sum of the other two
    (``flatness_margin`` = 0: the triangle inequality)."""
    lengths = check.triple("lengths_m", lengths_m)
    others = lengths.sum() - lengths
    return bool(np.all(lengths < (1.0 - flatness_margin) * others))


def steady_spin_tensions_any(
    mass_ratios: Sequence[float], lengths_m: Sequence[float], spin_rate: float, beta1_deg: float
) -> np.ndarray:
    """k_j (3,) of the rigid spin at ``spin_rate`` (beta', orbital rates) with satellite 1 at
    ``beta1_deg`` from the local vertical, satellites 1-2-3 counter-clockwise; circular orbit.

    For equal masses and equal lengths this is Eqs 14-30 at every angle, for an Eq 42 triangle
    at beta_1 = 0 it is Eqs 35-36. ``ValueError`` naming ``lengths_m`` for a non-triangle.
    """
    mu = check.mass_ratios(mass_ratios)
    lengths = check.triple("lengths_m", lengths_m)
    beta1 = math.radians(check.finite_float("beta1_deg", beta1_deg))
    pos = np.empty((3, 3))
    if not triangle_positions(mu, lengths, beta1, pos):
        raise ValueError(f"lengths_m must form a triangle, got {lengths.tolist()!r}")
    out = np.empty(3)
    rigid_spin_tensions(pos, mu, 1.0 + check.finite_float("spin_rate", spin_rate), 0.0, 1.0, out)
    return out


def min_steady_spin_tension(
    mass_ratios: Sequence[float], lengths_m: Sequence[float], spin_rate: float
) -> float:
    """The least k_j / (mu_a mu_b) over the tethers and a whole turn of the rigid spin whose
    fastest rate is ``spin_rate`` (beta'); > 0 means every tether stays taut, -inf that the
    triangle cannot turn through the gravity gradient (it would librate). Dimensionless.

    For equal masses and lengths this is w^2 - 5/2 (Eq 33 at zero: beta'_cr = 0.581)."""
    mu = check.mass_ratios(mass_ratios)
    lengths = check.triple("lengths_m", lengths_m)
    spin = check.finite_float("spin_rate", spin_rate)
    return float(min_rigid_spin_tension(mu, lengths, spin, 1.0, ORIENTATIONS_PER_HALF_TURN))


def triangle_critical_spin_rate(mass_ratios: Sequence[float], lengths_m: Sequence[float]) -> float:
    """The least prograde beta' at which the rigid spin of the triangle keeps every tether taut
    through a whole turn (Eq 54 for any shape; 0.581 for an equal-mass equilateral triangle, Eq
    33). Bisection of :func:`min_steady_spin_tension`, which rises with the spin."""
    mu = check.mass_ratios(mass_ratios)
    lengths = check.triple("lengths_m", lengths_m)
    if not triangle_is_valid(lengths):
        raise ValueError(f"lengths_m must form a triangle, got {lengths.tolist()!r}")
    low, high = CRITICAL_SPIN_BRACKET
    n = ORIENTATIONS_PER_HALF_TURN
    if min_rigid_spin_tension(mu, lengths, high, 1.0, n) <= 0.0:
        raise ValueError(f"no spin rate below {high} keeps lengths_m={lengths.tolist()!r} taut")
    while high - low > CRITICAL_SPIN_TOL:
        mid = 0.5 * (low + high)
        if min_rigid_spin_tension(mu, lengths, mid, 1.0, n) > 0.0:
            high = mid
        else:
            low = mid
    return high


def reconfiguration_spin_margin(
    mass_ratios: Sequence[float],
    spin_rate: float,
    initial_lengths_m: Sequence[float],
    final_lengths_m: Sequence[float],
) -> float:
    """The largest factor by which the final inertial spin 1 + beta'_f (Eq 63, angular momentum
    kept through the length change) could shrink with every tether of the final triangle still
    taut through a turn: > 1 means the target is taut, 1.05 that 5 % of spin is to spare."""
    final_spin = spin_rate_after_length_change(
        mass_ratios, spin_rate, initial_lengths_m, final_lengths_m
    )
    critical = triangle_critical_spin_rate(mass_ratios, final_lengths_m)
    return (1.0 + final_spin) / (1.0 + critical)


def reconfiguration_is_taut(
    mass_ratios: Sequence[float],
    spin_rate: float,
    initial_lengths_m: Sequence[float],
    final_lengths_m: Sequence[float],
    spin_margin: float = 0.0,
) -> bool:
    """Whether the final triangle stays taut through a turn at its Eq 63 spin divided by 1 +
    ``spin_margin`` (:func:`reconfiguration_spin_margin` > 1 + ``spin_margin``, without the
    bisection: one evaluation of the least tension)."""
    mu = check.mass_ratios(mass_ratios)
    final = check.triple("final_lengths_m", final_lengths_m)
    final_spin = spin_rate_after_length_change(mu, spin_rate, initial_lengths_m, final)
    slowed = (1.0 + final_spin) / (1.0 + spin_margin) - 1.0
    n = ORIENTATIONS_PER_HALF_TURN
    return bool(min_rigid_spin_tension(mu, final, slowed, 1.0, n) > 0.0)
