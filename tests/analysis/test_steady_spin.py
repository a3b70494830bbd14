"""Steady-spin tensions and design limits vs the paper's printed numbers and a direct force
balance (tests/analysis/force_balance.py)."""

import numpy as np
import pytest

from tests.analysis.force_balance import (
    eq42_lengths,
    put_on_axis,
    solve_tensions,
    triangle_positions,
    vertex_foot_lengths,
)
from tether_env.analysis import (
    critical_spin_rate,
    critical_stiffness,
    critical_stiffness_ratio,
    max_steady_spin_tensions,
    steady_spin_tensions,
)
from tether_env.analysis.steady_spin import principal_orientation_tensions

EQUAL = (1 / 3, 1 / 3, 1 / 3)
UNEQUAL = [(2 / 6, 1 / 6, 3 / 6), (1 / 5, 2 / 5, 2 / 5), (3 / 5, 1 / 5, 1 / 5), (0.5, 0.3, 0.2)]
ANGLES = (0, 30, 60, 90, 120, 150)

# Eqs 14-15, 21-30: k_j = [(1 + beta')^2 + c_j] / 9, constants c_j per beta_1e.
PRINTED_EQUAL_MASS_CONSTANTS = {
    0: (2.0, -2.5, 2.0),
    30: (3.5, -1.0, -1.0),
    60: (2.0, 2.0, -2.5),
    90: (-1.0, 3.5, -1.0),
    120: (-2.5, 2.0, 2.0),
    150: (-1.0, -1.0, 3.5),
}


@pytest.mark.parametrize("beta1", ANGLES)
@pytest.mark.parametrize("spin_rate", [0.6, 3.0, -4.0])
def test_equal_mass_coefficients_match_eqs_14_to_30(beta1, spin_rate):
    expected = ((1 + spin_rate) ** 2 + np.array(PRINTED_EQUAL_MASS_CONSTANTS[beta1])) / 9
    np.testing.assert_allclose(steady_spin_tensions(EQUAL, spin_rate, beta1), expected, rtol=1e-14)


@pytest.mark.parametrize("beta1", ANGLES)
@pytest.mark.parametrize("spin_rate", [0.6, 2.5, -3.0])
def test_equal_masses_exact_force_balance_at_all_angles(beta1, spin_rate):
    pos = triangle_positions(EQUAL, [900.0] * 3, beta1)
    k, residual = solve_tensions(EQUAL, pos, spin_rate)
    assert residual < 1e-12
    np.testing.assert_allclose(steady_spin_tensions(EQUAL, spin_rate, beta1), k, rtol=1e-10)


@pytest.mark.parametrize("mu", UNEQUAL)
@pytest.mark.parametrize("beta1", [0, 90, 180, -90])
def test_unequal_masses_exact_at_principal_orientations_of_eq42_triangle(mu, beta1):
    pos = triangle_positions(mu, eq42_lengths(mu, 1000.0, 800.0), beta1)
    k, residual = solve_tensions(mu, pos, 1.7)
    assert residual < 1e-12
    np.testing.assert_allclose(steady_spin_tensions(mu, 1.7, beta1), k, rtol=1e-10)


@pytest.mark.parametrize("mu", UNEQUAL)
@pytest.mark.parametrize("beta1", [30, 60, 120, 150])
def test_unequal_masses_rotated_eq42_triangle_is_not_a_balance(mu, beta1):
    # The gravity-gradient torque on the rotated triangle is non-zero: no tensions balance it,
    # so the printed Eqs 44-53 cannot be the tensions of this configuration.
    pos = triangle_positions(mu, eq42_lengths(mu, 1000.0, 1000.0), beta1)
    _, residual = solve_tensions(mu, pos, 0.6)
    assert residual > 0.03


@pytest.mark.parametrize("mu", UNEQUAL)
@pytest.mark.parametrize("beta1", ANGLES)
def test_printed_formulas_are_exact_for_their_vertex_on_axis_configuration(mu, beta1):
    # beta1 -> (satellite on an axis, axis), read off Eqs 35-53.
    vertex, axis = {
        0: (0, "vertical"),
        30: (2, "horizontal"),
        60: (1, "vertical"),
        90: (0, "horizontal"),
        120: (2, "vertical"),
        150: (1, "horizontal"),
    }[beta1]
    lengths = vertex_foot_lengths(mu, vertex, 1000.0, 700.0)
    pos = put_on_axis(triangle_positions(mu, lengths), vertex, axis)
    k, residual = solve_tensions(mu, pos, 1.2)
    assert residual < 1e-12
    np.testing.assert_allclose(steady_spin_tensions(mu, 1.2, beta1), k, rtol=1e-10)


def test_tensions_have_period_180_deg():
    mu = (0.5, 0.3, 0.2)
    for beta1 in ANGLES:
        np.testing.assert_array_equal(
            steady_spin_tensions(mu, 0.9, beta1), steady_spin_tensions(mu, 0.9, beta1 + 180)
        )


@pytest.mark.parametrize(
    ("mu", "retrograde", "printed"),
    [
        (EQUAL, False, 0.581),
        (EQUAL, True, -2.581),
        ((1 / 5, 2 / 5, 2 / 5), False, 0.73),
        ((3 / 5, 1 / 5, 1 / 5), False, 1.35),
        ((2 / 6, 1 / 6, 3 / 6), False, 1.0),
    ],
)
def test_critical_spin_rate_matches_paper(mu, retrograde, printed):
    decimals = len(str(printed).split(".")[1])
    assert round(critical_spin_rate(mu, retrograde), decimals) == pytest.approx(printed)


@pytest.mark.parametrize("mu", [EQUAL, *UNEQUAL])
@pytest.mark.parametrize("retrograde", [False, True])
def test_critical_spin_makes_the_weakest_tether_exactly_slack(mu, retrograde):
    # Direct check: at beta'_cr the heaviest satellite on the vertical leaves its opposite tether
    # at zero tension, and just beyond beta'_cr every principal orientation is taut.
    heavy = int(np.argmax(mu))
    lengths = vertex_foot_lengths(mu, heavy, 1000.0, 900.0)
    pos = put_on_axis(triangle_positions(mu, lengths), heavy, "vertical")
    beta_cr = critical_spin_rate(mu, retrograde)
    k, _ = solve_tensions(mu, pos, beta_cr)
    assert k[(heavy + 1) % 3] == pytest.approx(0.0, abs=1e-12)
    beyond = beta_cr + (-1e-6 if retrograde else 1e-6)
    assert min(steady_spin_tensions(mu, beyond, b).min() for b in ANGLES) > 0.0


def test_critical_stiffness_ratio_matches_paper():
    assert round(critical_stiffness_ratio(EQUAL, 0.6), 2) == 0.67
    assert critical_stiffness(EQUAL, 0.6, 1000.0) == pytest.approx(673.333333333, rel=1e-9)


def test_equal_mass_maximum_tension_over_continuous_rotation():
    # Eq 34: the maximum over every beta_1 of the direct force balance is (w^2 + 7/2)/9.
    pos0 = [triangle_positions(EQUAL, [1000.0] * 3, b) for b in np.linspace(0, 180, 721)]
    k_max = np.max([solve_tensions(EQUAL, p, 0.6)[0] for p in pos0], axis=0)
    np.testing.assert_allclose(k_max, max_steady_spin_tensions(EQUAL, 0.6), rtol=1e-12)


@pytest.mark.parametrize("mu", UNEQUAL)
def test_corrected_eq55_maximum_uses_opposite_satellite(mu):
    # Tether j is most loaded along the vertical with its opposite satellite on the horizontal;
    # the direct balance of that exact configuration gives the corrected Eq 55 bracket.
    spin_rate = 0.9
    w2 = (1 + spin_rate) ** 2
    k_max = max_steady_spin_tensions(mu, spin_rate)
    ends = ((0, 1), (1, 2), (2, 0))
    for j, (a, b) in enumerate(ends):
        opposite = 3 - a - b
        lengths = vertex_foot_lengths(mu, opposite, 1000.0, 800.0)
        pos = put_on_axis(triangle_positions(mu, lengths), opposite, "horizontal")
        k, residual = solve_tensions(mu, pos, spin_rate)
        assert residual < 1e-12
        assert k_max[j] == pytest.approx(k[j], rel=1e-10)
        # It is the largest of all principal-orientation tensions of that tether ...
        all_k = [
            principal_orientation_tensions(np.array(mu), w2, v, ax)[j]
            for v in range(3)
            for ax in ("vertical", "horizontal")
        ]
        assert k_max[j] == pytest.approx(max(all_k), rel=1e-14)
    # ... and the printed Eq 55 (3 mu_j/(1 - mu_j)) differs from it for these masses.
    printed = [mu[a] * mu[b] * (w2 + 2 + 3 * mu[a] / (1 - mu[a])) for a, b in ends]
    assert not np.allclose(printed, k_max, rtol=1e-3)


def test_critical_stiffness_uses_each_tether_length():
    mu = (2 / 6, 1 / 6, 3 / 6)
    lengths = np.array([1000.0, 1000.0, 707.0])
    expected = np.max(max_steady_spin_tensions(mu, 1.1) * lengths)
    assert critical_stiffness(mu, 1.1, lengths) == pytest.approx(expected)
    assert critical_stiffness(mu, 1.1, lengths) > critical_stiffness(mu, 1.1, 1.0) * 700.0
