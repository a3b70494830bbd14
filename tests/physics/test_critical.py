"""Simulated critical parameters vs the closed forms (Eqs 33, 54, 56) and the Fig 4 study, and
the shared slack/taut bisection."""

from __future__ import annotations

import pytest

from tether_env.analysis import critical_spin_rate
from tether_env.physics import (
    BoundaryNotBracketedError,
    FormationParams,
    bisect_boundary,
    simulated_critical_spin_rate,
)

LENGTH_M = 1000.0
# Equal masses: the in-plane inertia is isotropic, the spin stays uniform and the rigid-spin
# bound (Eq 33) is the simulated one up to the breathing oscillation excited by the rigid start
# (amplitude ~ beta' / (3 sqrt(C_t)) in spin; a few 1e-3 at C_t = 1e5).
EQUAL_MASS_SPIN_TOL = 0.01


def test_equal_masses_match_eq33_quick():
    found = simulated_critical_spin_rate(FormationParams(), LENGTH_M, orbits=2, tol=4e-3)
    expected = critical_spin_rate((1 / 3, 1 / 3, 1 / 3))
    assert expected - 1e-3 < found < expected + EQUAL_MASS_SPIN_TOL


@pytest.mark.slow
def test_retrograde_matches_eq33():
    found = simulated_critical_spin_rate(FormationParams(), LENGTH_M, orbits=10, bracket=(-4, -2))
    expected = critical_spin_rate((1 / 3, 1 / 3, 1 / 3), retrograde=True)
    assert expected - EQUAL_MASS_SPIN_TOL < found < expected + 1e-3


@pytest.mark.slow
def test_heaviest_satellite_on_vertical_matches_eq54():
    # mu_1 = 3/5 starts on the vertical, where the tidal torque leaves the spin fastest: the
    # binding orientation is the start and Eq 54 holds.
    mu = (3 / 5, 1 / 5, 1 / 5)
    found = simulated_critical_spin_rate(FormationParams(mass_ratios=mu), LENGTH_M, orbits=10)
    assert found == pytest.approx(critical_spin_rate(mu), abs=EQUAL_MASS_SPIN_TOL)


@pytest.mark.slow
def test_light_satellite_on_vertical_is_below_eq54():
    # mu_1 = 1/5 on the vertical is the slowest point of the non-uniform spin; the heavy
    # satellites reach the vertical spinning faster, so Eq 54 (0.732) is only sufficient and the
    # simulated limit is the mu_1 bound sqrt(1 + 3 mu_1/(1 - mu_1)) - 1 = 0.323.
    mu = (1 / 5, 2 / 5, 2 / 5)
    found = simulated_critical_spin_rate(FormationParams(mass_ratios=mu), LENGTH_M, orbits=10)
    assert found < critical_spin_rate(mu) - 0.3
    assert found == pytest.approx(1.75**0.5 - 1.0, abs=EQUAL_MASS_SPIN_TOL)


@pytest.mark.slow
def test_out_of_plane_rate_fig4():
    # Fig 4: eta'_0 = 0.2 is slack at beta'_0 = 0.6 and taut at 0.7.
    params = FormationParams()
    at_06 = simulated_critical_spin_rate(
        params, LENGTH_M, orbits=10, tol=0.01, parameter="out_of_plane_rate", spin_rate=0.6
    )
    at_07 = simulated_critical_spin_rate(
        params, LENGTH_M, orbits=10, tol=0.01, parameter="out_of_plane_rate", spin_rate=0.7
    )
    assert 0.01 < at_06 < 0.2 < at_07


def test_stiffness_ratio_infeasible_end_counts_as_slack():
    # Below (C_t)_cr (Eq 34, 0.67 at beta' = 0.6) no equilibrium exists: the low end is "slack".
    found = simulated_critical_spin_rate(
        FormationParams(),
        LENGTH_M,
        orbits=1,
        tol=0.05,
        parameter="stiffness_ratio",
        spin_rate=0.6,
        bracket=(0.5, 3e4),
    )
    assert 0.67 < found < 3e4


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"parameter": "mass"}, "parameter must be one of"),
        ({"orbits": 0}, "orbits must be > 0"),
        ({"tol": -1}, "tol must be > 0"),
        ({"bracket": (1.0, 0.5)}, "bracket must be increasing"),
        ({"bracket": (0.0,)}, "bracket must be a pair"),
        ({"parameter": "stiffness_ratio"}, "needs the keyword spin_rate"),
        ({"parameter": "stiffness_ratio", "spin_rate": 0.6, "bracket": (0, 1)}, "must be > 0"),
        ({"spin_rate": 0.6}, "searched parameter"),
        ({"speed": 1.0}, "unknown keyword"),
        ({"bracket": (1.0, 2.0), "orbits": 0.5}, "does not contain the slack/taut boundary"),
    ],
)
def test_bad_inputs_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulated_critical_spin_rate(FormationParams(), LENGTH_M, **kwargs)


def test_bad_lengths_raise():
    with pytest.raises(ValueError, match="unstretched_lengths_m"):
        simulated_critical_spin_rate(FormationParams(), (1000.0, -1.0, 1000.0))


@pytest.mark.parametrize("boundary", [0.3, 0.7123])
def test_bisect_boundary_finds_a_known_threshold(boundary):
    calls = []

    def taut(x):
        calls.append(x)
        return x >= boundary

    found = bisect_boundary(taut, 0.0, 1.0, 1e-6)
    assert boundary <= found <= boundary + 1e-6
    assert len(calls) == 2 + 20  # both ends, then log2(1 / 1e-6) halvings


def test_bisect_boundary_taut_below_returns_the_low_side():
    found = bisect_boundary(lambda x: x < 2.5, 1.0, 4.0, 1e-4)
    assert 2.5 - 1e-4 <= found < 2.5


def test_bisect_boundary_geometric_is_relative():
    found = bisect_boundary(lambda c: c >= 806.0, 1.0, 1e6, 0.01, geometric=True)
    assert 806.0 <= found <= 806.0 * 1.01


@pytest.mark.parametrize(
    ("taut", "kwargs", "match"),
    [
        (lambda x: True, {}, "both ends are taut"),
        (lambda x: False, {}, "both ends are slack"),
        (lambda x: x < 0.5, {"taut_side": "hi"}, "the taut end is lo"),
    ],
)
def test_bisect_boundary_unbracketed_raises(taut, kwargs, match):
    with pytest.raises(BoundaryNotBracketedError, match=match) as info:
        bisect_boundary(taut, 0.0, 1.0, 1e-3, what="x", **kwargs)
    assert (info.value.taut_lo, info.value.taut_hi) == (taut(0.0), taut(1.0))


def test_bisect_boundary_bad_taut_side():
    with pytest.raises(ValueError, match="taut_side must be"):
        bisect_boundary(lambda x: x > 0.5, 0.0, 1.0, 1e-3, taut_side="up")
