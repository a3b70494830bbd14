"""Bad inputs raise ValueError naming the parameter."""

import math

import pytest

from tether_env.analysis import (
    breathing_frequency,
    critical_spin_rate,
    critical_stiffness,
    deployment_critical_spin_rate,
    equilibrium_strains,
    spin_rate_after_length_change,
    steady_spin_tensions,
    third_tether_length,
)

EQUAL = (1 / 3, 1 / 3, 1 / 3)


@pytest.mark.parametrize(
    "bad",
    [(0.5, 0.5, 0.0), (0.5, 0.6, -0.1), (0.3, 0.3, 0.3), (0.5, 0.5), (math.nan, 0.5, 0.5), "abc"],
)
def test_bad_mass_ratios(bad):
    with pytest.raises(ValueError, match="mass_ratios"):
        critical_spin_rate(bad)


def test_mass_ratio_sum_tolerance():
    critical_spin_rate((1 / 3, 1 / 3, 1 / 3 + 5e-10))
    with pytest.raises(ValueError, match="sum to 1"):
        critical_spin_rate((1 / 3, 1 / 3, 1 / 3 + 5e-9))


@pytest.mark.parametrize("beta1", [45.0, 10.0, math.nan, math.inf])
def test_bad_beta1(beta1):
    with pytest.raises(ValueError, match="beta1_deg"):
        steady_spin_tensions(EQUAL, 1.0, beta1)


def test_periodic_and_negative_multiples_of_30_are_accepted():
    assert (steady_spin_tensions(EQUAL, 1.0, -30) == steady_spin_tensions(EQUAL, 1.0, 150)).all()


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: steady_spin_tensions(EQUAL, math.inf, 0), "spin_rate"),
        (lambda: critical_stiffness(EQUAL, 0.6, -1.0), "unstretched_lengths_m"),
        (lambda: critical_stiffness(EQUAL, 0.6, [1.0, 2.0]), "unstretched_lengths_m"),
        (lambda: equilibrium_strains(EQUAL, 1.0, 1000.0, 0.0), "stiffness_m"),
        (lambda: equilibrium_strains(EQUAL, 1.0, 1000.0, math.nan), "stiffness_m"),
        (lambda: third_tether_length(EQUAL, 1.0, 0.0, 1000.0, 1e8), "l10_m"),
        (lambda: third_tether_length(EQUAL, 1.0, 1000.0, -5.0, 1e8), "l20_m"),
        (lambda: spin_rate_after_length_change(EQUAL, 1.0, 0.0, 1.0), "initial_lengths_m"),
        (lambda: deployment_critical_spin_rate(EQUAL, 1.0, math.inf), "final_lengths_m"),
        (lambda: breathing_frequency(EQUAL, 1e8, 1000.0, math.nan), "spin_rate"),
    ],
)
def test_bad_scalars_name_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
