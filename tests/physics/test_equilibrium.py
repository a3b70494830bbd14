"""Steady-spin equilibrium: closed forms (Eqs 14-30), force balance, and simulation."""

import numpy as np
import pytest

from tether_env.errors import InfeasibleConfigurationError
from tether_env.physics import (
    FormationParams,
    SlackStartWarning,
    angular_momentum,
    equilibrium_state,
    paper_coordinates,
    perturbed_equilibrium_state,
    simulate,
    steady_spin_unstretched_l30,
)
from tether_env.physics.equilibrium import steady_spin_geometry, steady_spin_tension_coefficients
from tether_env.physics.topology import TETHER_ENDS

TWO_PI = 2 * np.pi
# Equal masses: lambda_j/l_j = [(1 + beta')^2 + c_j] / 9 (Eqs 14-15 and 21-30), rows beta1 = 0..150.
PAPER_COEFFS = {
    0: (2.0, -2.5, 2.0),
    30: (3.5, -1.0, -1.0),
    60: (2.0, 2.0, -2.5),
    90: (-1.0, 3.5, -1.0),
    120: (-2.5, 2.0, 2.0),
    150: (-1.0, -1.0, 3.5),
}


def test_equal_mass_equilibrium_matches_eqs_14_to_17():
    params = FormationParams(stiffness_m=1e8)
    state = equilibrium_state(params, 0.6, (1000.0,) * 3)
    k = (1.6**2 + np.array(PAPER_COEFFS[0])) / 9.0
    expected = k * 1000.0 / (1e8 - k * 1000.0)  # Eq 16
    # agreement to roundoff of |d|/l0 - 1 and the O(strain) shape change (isosceles stretch)
    np.testing.assert_allclose(state.strain(), expected, rtol=1e-6, atol=1e-15)


def test_force_balance_residual_is_zero_for_unequal_masses():
    mu = np.array([2 / 6, 1 / 6, 3 / 6])
    pos = steady_spin_geometry(mu, (1000.0, 1000.0))
    k = steady_spin_tension_coefficients(mu, pos, 2.0, 1.0)
    force = np.zeros((3, 2))
    for j, (a, b) in enumerate(TETHER_ENDS):
        force[a] += k[j] * (pos[b] - pos[a])
        force[b] -= k[j] * (pos[b] - pos[a])
    demand = -mu[:, None] * pos * np.array([4.0 + 2.0, 4.0 - 1.0])
    np.testing.assert_allclose(force, demand, atol=1e-12 * np.abs(demand).max())
    # paper Eqs 35-36: k1 = mu1 mu2 (w^2 + 2), k3 = mu1 mu3 (w^2 + 2),
    # k2 = mu2 mu3 (w^2 - 1 - 3 mu1/(mu2+mu3))
    np.testing.assert_allclose(
        k,
        [
            mu[0] * mu[1] * 6.0,
            mu[1] * mu[2] * (3.0 - 3 * mu[0] / (mu[1] + mu[2])),
            mu[0] * mu[2] * 6.0,
        ],
        rtol=1e-10,
    )


def test_simulated_strains_match_closed_form_at_each_beta1(paper_params, paper_state):
    """Fig 3: the strain as satellite 1 passes beta1 = 0, 30, ..., 150 deg matches Eqs 14-30."""
    traj = simulate(paper_params, paper_state, 2 * TWO_PI, output_step_deg=0.05)
    beta1 = np.degrees(traj.beta[:, 0])
    spin = 1.0 + np.mean(traj.beta_rate[:, 0])
    for angle, coeffs in PAPER_COEFFS.items():
        target = angle + 180.0  # second half-turn (2 orbits = 432 deg of beta1): no start effect
        idx = int(np.argmin(np.abs(beta1 - target)))
        k = (spin**2 + np.array(coeffs)) / 9.0
        closed = k * 1000.0 / (1e8 - k * 1000.0)
        # the breathing ripple is a few per cent of the mean strain (measured ~1e-7 absolute)
        np.testing.assert_allclose(traj.strain[idx], closed, atol=0.01 * closed.max())


def test_unequal_masses_need_eq43_length():
    params = FormationParams(mass_ratios=(2 / 6, 1 / 6, 3 / 6), stiffness_m=1e8)
    l30 = steady_spin_unstretched_l30(params, 1.2, 1000.0, 1000.0)
    # Eq 42 (stretched ~ unstretched at C_t = 1e5): l3^2 = l1^2 + (mu2 - mu3)/(mu2 + mu3) l2^2
    assert l30 == pytest.approx(np.sqrt(1e6 * (1 - 2 / 4)), rel=1e-4)
    state = equilibrium_state(params, 1.2, (1000.0, 1000.0, l30))
    assert np.all(state.strain() > 0)
    with pytest.raises(InfeasibleConfigurationError, match="Eq 43"):
        equilibrium_state(params, 1.2, (1000.0, 1000.0, 1000.0))


def test_equilibrium_is_rigid_rotation_with_satellite_1_on_vertical(paper_params):
    state = equilibrium_state(paper_params, 0.8, (1000.0,) * 3)
    c = paper_coordinates(state.position_m[None], state.velocity[None], np.zeros(1), 0.0)
    assert c["beta"][0, 0] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(c["beta_rate"][0], 0.8, rtol=1e-12)
    np.testing.assert_allclose(c["r_rate"][0], 0.0, atol=1e-9)
    np.testing.assert_allclose(c["eta"][0], 0.0, atol=1e-12)


def test_below_critical_spin_starts_slack_with_warning(paper_params):
    with pytest.warns(SlackStartWarning, match="Eq 54"):
        state = equilibrium_state(paper_params, 0.5, (1000.0,) * 3)
    assert state.strain()[1] < 0 < state.strain()[0]


def test_orbit_consistent_start_balances_perigee():
    params = FormationParams(stiffness_m=1e8, eccentricity=0.2)
    paper_start = equilibrium_state(params, 0.6, (1000.0,) * 3)
    consistent = equilibrium_state(params, 0.6, (1000.0,) * 3, orbit_consistent=True)
    # at perigee theta_dot = (1+e)^2/(1-e^2)^1.5 > 1: the consistent start is more stretched
    assert np.all(consistent.strain() > paper_start.strain())


def test_unperturbed_start_is_the_equilibrium(paper_params):
    base = equilibrium_state(paper_params, 0.6, (1000.0,) * 3)
    same = perturbed_equilibrium_state(paper_params, 0.6, (1000.0,) * 3)
    np.testing.assert_allclose(same.position_m, base.position_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(same.velocity, base.velocity, rtol=0, atol=1e-9)
    assert same.anomaly_rad == base.anomaly_rad and same.time == base.time


def test_perturbations_land_in_the_paper_coordinates():
    params = FormationParams(stiffness_m=1e8, eccentricity=0.01)
    state = perturbed_equilibrium_state(
        params,
        0.8,
        (1000.0,) * 3,
        orbit_consistent=True,
        spin_rate_error=(0.01, -0.02),
        out_of_plane_rate=(0.05, 0.03),
    )
    c = paper_coordinates(state.position_m[None], state.velocity[None], np.zeros(1), 0.01)
    np.testing.assert_allclose(c["beta_rate"][0, :2], (0.81, 0.78), rtol=0, atol=1e-12)
    np.testing.assert_allclose(c["eta_rate"][0, :2], (0.05, 0.03), rtol=0, atol=1e-12)
    np.testing.assert_allclose(c["eta"][0], 0.0, atol=1e-15)
    np.testing.assert_allclose(c["r_rate"][0, :2], 0.0, atol=1e-9)
    # the centre of mass stays at the origin, at rest
    np.testing.assert_allclose(params.mu @ state.position_m, 0.0, atol=1e-9)
    np.testing.assert_allclose(params.mu @ state.velocity, 0.0, atol=1e-9)


def test_tilt_is_a_rotation_about_the_vertical(paper_params):
    flat = perturbed_equilibrium_state(paper_params, 0.6, (1000.0,) * 3)
    tilted = perturbed_equilibrium_state(paper_params, 0.6, (1000.0,) * 3, tilt_rad=0.1)
    c, s = np.cos(0.1), np.sin(0.1)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    np.testing.assert_allclose(tilted.position_m, flat.position_m @ rot.T, atol=1e-9)
    np.testing.assert_allclose(tilted.strain(), flat.strain(), atol=1e-15)
    h_flat = angular_momentum(paper_params, flat)
    np.testing.assert_allclose(angular_momentum(paper_params, tilted), rot @ h_flat, rtol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"spin_rate_error": (0.1, 0.2, 0.3)}, "spin_rate_error must be a finite scalar or pair"),
        ({"out_of_plane_rate": np.nan}, "out_of_plane_rate must be a finite"),
        ({"tilt_rad": np.inf}, "tilt_rad must be a finite"),
    ],
)
def test_perturbed_start_bad_inputs_raise(paper_params, kwargs, match):
    with pytest.raises(ValueError, match=match):
        perturbed_equilibrium_state(paper_params, 0.6, (1000.0,) * 3, **kwargs)
