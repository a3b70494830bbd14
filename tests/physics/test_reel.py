"""Reel laws: the paper's Eqs 57-58 and the smooth alternatives."""

import numpy as np
import pytest
from scipy.integrate import trapezoid

from tether_env.physics import ConstantLengths, CosineLaw, QuinticLaw, ReelRateOffset, SineLaw


def test_sine_law_is_eq57_and_starts_at_full_rate():
    law = SineLaw(500.0, 1000.0, 2.0, start_anomaly_rad=0.3)
    theta = np.linspace(0.3, 0.3 + 4 * np.pi, 50)
    np.testing.assert_allclose(
        law.lengths(theta)[:, 0], 500 + 500 * np.sin((theta - 0.3) / 8.0), rtol=1e-14
    )
    np.testing.assert_allclose(law.rates(0.3 + 1e-12)[0], 500 / 8.0, rtol=1e-9)  # Eq 58
    np.testing.assert_allclose(law.lengths(0.3 + 4 * np.pi + 1.0), 1000.0)
    np.testing.assert_allclose(law.rates(0.3 + 4 * np.pi + 1.0), 0.0)
    np.testing.assert_allclose(law.lengths(0.0), 500.0)


@pytest.mark.parametrize("cls", [CosineLaw, QuinticLaw])
def test_smooth_laws_start_and_end_at_rest(cls):
    law = cls(1000.0, 500.0, 1.0)
    span = 2 * np.pi
    np.testing.assert_allclose(law.rates(np.array([1e-9, span - 1e-9])), 0.0, atol=1e-6)
    np.testing.assert_allclose(law.lengths(span), 500.0)
    # the rate integrates to the length change
    theta = np.linspace(0, span, 20001)
    integral = trapezoid(law.rates(theta)[:, 0], theta)
    assert integral == pytest.approx(-500.0, rel=1e-6)


def test_constant_lengths_and_offset():
    law = ConstantLengths((900.0, 1000.0, 1100.0))
    np.testing.assert_allclose(law.lengths(np.array([0.0, 5.0])), [[900, 1000, 1100]] * 2)
    off = ReelRateOffset((1.0, 0, 0), (2.0, 0, 0), (4.0, 0, 0), anomaly_rad=1.0)
    np.testing.assert_allclose(off.lengths(1.5)[0], 1.0 + 2.0 * 0.5 + 2.0 * 0.25)
