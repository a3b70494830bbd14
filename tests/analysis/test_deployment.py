"""Spin change under deployment/retrieval (Eq 63) and critical initial spin (Eqs 64-65)."""

import numpy as np
import pytest

from tests.analysis.force_balance import eq42_lengths, triangle_positions
from tether_env.analysis import (
    critical_spin_rate,
    deployment_critical_spin_rate,
    spin_rate_after_length_change,
)

EQUAL = (1 / 3, 1 / 3, 1 / 3)
MIXED = (2 / 6, 1 / 6, 3 / 6)


def _moment_of_inertia(mu, lengths):
    pos = triangle_positions(mu, lengths)
    return float(np.sum(np.asarray(mu) * np.sum(pos**2, axis=1)))


@pytest.mark.parametrize("mu", [EQUAL, MIXED, (0.5, 0.3, 0.2)])
def test_eq63_conserves_angular_momentum_of_the_actual_triangle(mu):
    initial = eq42_lengths(mu, 500.0, 600.0)
    final = eq42_lengths(mu, 1300.0, 1000.0)
    beta_f = spin_rate_after_length_change(mu, 4.0, initial, final)
    h0 = _moment_of_inertia(mu, initial) * (1 + 4.0)
    hf = _moment_of_inertia(mu, final) * (1 + beta_f)
    assert hf == pytest.approx(h0, rel=1e-12)


def test_eq63_paper_deployment_case():
    # 500 m -> 1 km, beta'_0 = 10: the moment of inertia grows 4x, so 1 + beta'_f = 11/4.
    assert spin_rate_after_length_change(EQUAL, 10.0, 500.0, 1000.0) == pytest.approx(1.75)
    assert spin_rate_after_length_change(EQUAL, 1.75, 1000.0, 500.0) == pytest.approx(10.0)


def test_eq64_paper_value():
    assert round(deployment_critical_spin_rate(EQUAL, 500.0, 1000.0), 2) == 5.32


@pytest.mark.parametrize("retrograde", [False, True])
def test_eq64_65_is_the_spin_that_ends_exactly_critical(retrograde):
    initial, final = [800.0, 700.0, 600.0], [1600.0, 1500.0, 1300.0]
    beta0 = deployment_critical_spin_rate(MIXED, initial, final, retrograde)
    beta_f = spin_rate_after_length_change(MIXED, beta0, initial, final)
    assert beta_f == pytest.approx(critical_spin_rate(MIXED, retrograde), rel=1e-12)


def test_eq65_retrograde_sign_for_paper_case():
    # -(4 sqrt(5/2)) - 1 = -7.32: spinning backwards needs a larger magnitude, not a sign flip.
    assert deployment_critical_spin_rate(EQUAL, 500.0, 1000.0, retrograde=True) == pytest.approx(
        -4 * np.sqrt(2.5) - 1
    )


def test_retrieval_reduces_to_eq54():
    assert deployment_critical_spin_rate(MIXED, 1000.0, 500.0) == pytest.approx(
        critical_spin_rate(MIXED)
    )
    assert deployment_critical_spin_rate(MIXED, 1000.0, 500.0, True) == pytest.approx(
        critical_spin_rate(MIXED, True)
    )
