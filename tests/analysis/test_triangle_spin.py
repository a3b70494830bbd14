"""The rigid spin of any triangle against the paper's closed forms and a direct force balance."""

import math

import numpy as np
import pytest

from tether_env.analysis import critical_spin_rate, steady_spin_tensions
from tether_env.analysis.continuous_spin import equal_mass_tension
from tether_env.analysis.triangle_spin import (
    min_steady_spin_tension,
    reconfiguration_is_taut,
    reconfiguration_spin_margin,
    steady_spin_tensions_any,
    triangle_critical_spin_rate,
    triangle_is_valid,
)
from tether_env.physics.rigid_spin import rigid_spin_tensions, triangle_positions
from tether_env.physics.topology import TETHER_ENDS

EQUAL = (1 / 3, 1 / 3, 1 / 3)


@pytest.mark.parametrize("beta_deg", [0.0, 17.0, 30.0, 75.0, 133.0])
def test_equal_masses_equal_lengths_give_the_continuous_form_of_eqs_14_30(beta_deg):
    k = steady_spin_tensions_any(EQUAL, (800.0,) * 3, 1.3, beta_deg)
    np.testing.assert_allclose(k, equal_mass_tension(2.3, math.radians(beta_deg)), rtol=1e-12)


def test_an_eq42_triangle_on_the_vertical_gives_eqs_35_36():
    mu = (0.36, 0.32, 0.32)  # mu_2 = mu_3: Eq 42 gives l_3 = l_1 (an isosceles triangle)
    k = steady_spin_tensions_any(mu, (900.0, 700.0, 900.0), 0.9, 0.0)
    np.testing.assert_allclose(k, steady_spin_tensions(mu, 0.9, 0.0), rtol=1e-12)


def test_the_tensions_balance_every_satellite_with_the_angular_acceleration():
    """An independent check of the 4 x 4 solve: all six force equations, the third satellite's
    included, hold for a scalene triangle of unequal masses off its principal orientation."""
    mu = np.array([0.5, 0.3, 0.2])
    pos = np.empty((3, 3))
    assert triangle_positions(mu, np.array([700.0, 950.0, 560.0]), 0.4, pos)
    np.testing.assert_allclose(mu @ pos[:, :2], 0.0, atol=1e-9)  # about the mass centre
    theta, w, n3 = 0.7, 2.1, 1.05
    k = np.empty(3)
    alpha = rigid_spin_tensions(pos, mu, w, theta, n3, k)
    v = np.array([math.cos(theta), math.sin(theta)])
    for i in range(3):
        r = pos[i, :2]
        tether = np.zeros(2)
        for j, (a, b) in enumerate(TETHER_ENDS):
            if i in (a, b):
                other = b if i == a else a
                tether += k[j] * (pos[other, :2] - r)
        inertial = -(w**2) * r + alpha * np.array([-r[1], r[0]])
        gravity = n3 * (3.0 * (r @ v) * v - r)
        np.testing.assert_allclose(tether, mu[i] * (inertial - gravity), atol=1e-9)
    assert abs(alpha) > 1e-3  # off the principal axes the gravity gradient torques it


def test_the_least_tension_and_critical_spin_reduce_to_eq_33():
    assert min_steady_spin_tension(EQUAL, (1000.0,) * 3, 1.0) == pytest.approx(4.0 - 2.5)
    assert triangle_critical_spin_rate(EQUAL, (500.0,) * 3) == pytest.approx(
        critical_spin_rate(EQUAL), abs=1e-8
    )


def test_a_long_thin_triangle_needs_more_spin_and_can_fail_to_turn_through():
    mu = EQUAL
    assert triangle_critical_spin_rate(mu, (1000.0, 1000.0, 600.0)) > critical_spin_rate(mu)
    # too slow to turn through the gravity gradient's potential: it would librate
    assert min_steady_spin_tension(mu, (1000.0, 1000.0, 520.0), 0.3) == -math.inf


def test_the_reconfiguration_test_agrees_with_the_margin():
    li, lf = (500.0,) * 3, (990.0, 930.0, 700.0)
    margin = reconfiguration_spin_margin(EQUAL, 6.0, li, lf)
    assert margin > 1.0
    assert reconfiguration_is_taut(EQUAL, 6.0, li, lf, spin_margin=0.99 * (margin - 1.0))
    assert not reconfiguration_is_taut(EQUAL, 6.0, li, lf, spin_margin=1.01 * (margin - 1.0))


def test_bad_inputs_are_refused_by_name():
    assert not triangle_is_valid((500.0, 500.0, 1000.0))
    assert not triangle_is_valid((500.0, 500.0, 960.0), flatness_margin=0.05)
    with pytest.raises(ValueError, match="lengths_m must form a triangle"):
        steady_spin_tensions_any(EQUAL, (500.0, 500.0, 1200.0), 1.0, 0.0)
    with pytest.raises(ValueError, match="lengths_m must form a triangle"):
        triangle_critical_spin_rate(EQUAL, (500.0, 500.0, 1200.0))
    with pytest.raises(ValueError, match="mass_ratios"):
        min_steady_spin_tension((0.5, 0.5, 0.5), (500.0,) * 3, 1.0)
