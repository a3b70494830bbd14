import numpy as np
import pytest

from tether_env.analysis import steady_spin_tensions
from tether_env.analysis.continuous_spin import equal_mass_tension


@pytest.mark.parametrize("beta1", [0, 30, 60, 90, 120, 150, 210])
@pytest.mark.parametrize("spin", [0.6, 2.0, 7.0])
def test_continuous_form_reproduces_tabulated_equations(beta1, spin):
    expected = steady_spin_tensions((1 / 3, 1 / 3, 1 / 3), spin, beta1)
    np.testing.assert_allclose(
        equal_mass_tension(1 + spin, np.radians(beta1)), expected, rtol=1e-12
    )


def test_continuous_form_is_a_force_balance_between_tabulated_angles():
    from tests.analysis.force_balance import solve_tensions, triangle_positions

    mu = (1 / 3, 1 / 3, 1 / 3)
    positions = triangle_positions(mu, (1000.0, 1000.0, 1000.0), beta1_deg=17.0)
    k_ref, residual = solve_tensions(mu, positions, 0.8)
    assert residual < 1e-12
    np.testing.assert_allclose(equal_mass_tension(1.8, np.radians(17.0)), k_ref, rtol=1e-9)
