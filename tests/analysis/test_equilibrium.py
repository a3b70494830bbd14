"""Reference configuration (beta_1e = 0): strains, Eq 43 closure and geometry."""

import math

import numpy as np
import pytest

from tests.analysis.force_balance import solve_tensions, triangle_positions
from tether_env.analysis import (
    equilibrium_geometry,
    equilibrium_strains,
    steady_spin_tensions,
    stretched_lengths,
    third_tether_length,
)
from tether_env.errors import InfeasibleConfigurationError, TetherEnvError

EQUAL = (1 / 3, 1 / 3, 1 / 3)
MIXED = (2 / 6, 1 / 6, 3 / 6)


def test_equal_mass_strains_eq16():
    c, l0, spin_rate = 1e5, 1000.0, 0.6
    k = ((1 + spin_rate) ** 2 + np.array([2.0, -2.5, 2.0])) / 9
    np.testing.assert_allclose(
        equilibrium_strains(EQUAL, spin_rate, l0, c), k * l0 / (c - k * l0), rtol=1e-14
    )


def test_strain_is_hookes_law_of_the_stretched_length():
    # eps_j = T_j / EA with T_j = k_j l_j m Omega^2  <=>  eps_j = k_j l_j / C.
    c, l0 = 3e4, np.array([1000.0, 1000.0, 707.0])
    eps = equilibrium_strains(MIXED, 2.0, l0, c)
    lengths = stretched_lengths(MIXED, 2.0, l0, c)
    np.testing.assert_allclose(lengths, l0 * (1 + eps))
    np.testing.assert_allclose(eps, steady_spin_tensions(MIXED, 2.0, 0) * lengths / c, rtol=1e-13)


@pytest.mark.parametrize("mu", [EQUAL, MIXED, (1 / 5, 2 / 5, 2 / 5), (0.5, 0.3, 0.2)])
@pytest.mark.parametrize("c", [1e8, 5e3])
def test_eq43_closure_is_a_force_balance_with_elastic_tensions(mu, c):
    spin_rate, l10, l20 = 1.5, 1000.0, 900.0
    l30 = third_tether_length(mu, spin_rate, l10, l20, c)
    l0 = np.array([l10, l20, l30])
    lengths = stretched_lengths(mu, spin_rate, l0, c)
    pos = triangle_positions(mu, lengths)
    k, residual = solve_tensions(mu, pos, spin_rate)
    assert residual < 1e-12
    # Tensions required by the balance equal the elastic ones of the stretched tethers.
    np.testing.assert_allclose(k, c * (lengths - l0) / l0 / lengths, rtol=1e-8)
    # Satellite 1 on the vertical: its position has no horizontal component.
    assert abs(pos[0, 1]) < 1e-9 * lengths.max()


def test_eq43_equal_lower_masses_give_l30_equal_l10():
    # Paper after Eq 43: mu_2 = mu_3 -> l_30 = l_10 for any l_20.
    for l20 in (300.0, 1000.0, 1700.0):
        assert third_tether_length((0.6, 0.2, 0.2), 2.0, 1000.0, l20, 1e6) == pytest.approx(1000.0)


def test_eq43_mixed_masses_paper_case():
    # mu = (2/6, 1/6, 3/6), l_10 = l_20 = 1 km: l_3^2 = l_1^2 (1 - 1/2), so l_30 ~ 707 m.
    l30 = third_tether_length(MIXED, 1.0, 1000.0, 1000.0, 1e8)
    assert l30 == pytest.approx(1000.0 / math.sqrt(2), rel=1e-4)
    assert l30 != pytest.approx(1000.0 / math.sqrt(2), rel=1e-9)  # strain matters at 1e-5


def test_eq43_rejects_impossible_lengths():
    with pytest.raises(InfeasibleConfigurationError, match="l3"):
        third_tether_length(MIXED, 1.0, 500.0, 1000.0, 1e8)  # l3^2 < 0
    with pytest.raises(InfeasibleConfigurationError, match="stiffness_m"):
        third_tether_length(EQUAL, 1.0, 1000.0, 1000.0, 100.0)  # C < k l0
    with pytest.raises(InfeasibleConfigurationError, match="slack"):
        third_tether_length(EQUAL, 0.5, 1000.0, 1000.0, 1e8)  # below critical spin
    with pytest.raises(InfeasibleConfigurationError, match="triangle"):
        third_tether_length((0.6, 0.2, 0.2), 2.0, 1000.0, 2500.0, 1e8)
    assert issubclass(InfeasibleConfigurationError, TetherEnvError)
    assert issubclass(InfeasibleConfigurationError, ValueError)


@pytest.mark.parametrize("mu", [EQUAL, MIXED, (0.5, 0.3, 0.2)])
def test_geometry_eqs_39_to_41_match_constructed_triangle(mu):
    l0 = np.array([1000.0, 800.0, third_tether_length(mu, 1.2, 1000.0, 800.0, 1e6)])
    lengths = stretched_lengths(mu, 1.2, l0, 1e6)
    pos = triangle_positions(mu, lengths)
    geom = equilibrium_geometry(mu, lengths)
    assert geom.r1_m == pytest.approx(np.linalg.norm(pos[0]), rel=1e-12)
    assert geom.r2_m == pytest.approx(np.linalg.norm(pos[1]), rel=1e-12)
    assert geom.beta2_deg == pytest.approx(np.degrees(np.arctan2(pos[1, 1], pos[1, 0])), abs=1e-9)


def test_equal_mass_geometry_eqs_18_to_20():
    geom = equilibrium_geometry(EQUAL, [1000.0] * 3)
    assert geom.r1_m == pytest.approx(1000.0 / math.sqrt(3))
    assert geom.beta2_deg == pytest.approx(120.0)


def test_geometry_rejects_lengths_violating_eq42():
    with pytest.raises(InfeasibleConfigurationError, match="Eq 42"):
        equilibrium_geometry(MIXED, [1000.0, 1000.0, 1000.0])
