"""Integrator oracles: order of convergence, conservation laws, centre of mass."""

import numpy as np
import pytest

from tether_env.physics import (
    FormationParams,
    angular_momentum,
    equilibrium_state,
    jacobi_integral,
    simulate,
    state_from_paper,
)
from tether_env.physics.kernel import DRIFT, KICK

TWO_PI = 2 * np.pi


def test_splitting_coefficients_are_consistent():
    assert DRIFT.sum() == pytest.approx(1.0, abs=1e-15)
    assert KICK.sum() == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(DRIFT, DRIFT[::-1])
    np.testing.assert_allclose(KICK, KICK[::-1])


def _perturbed_unequal_state(params, spin=1.5):
    from tether_env.physics import steady_spin_unstretched_l30

    l30 = steady_spin_unstretched_l30(params, spin, 1000.0, 900.0, orbit_consistent=True)
    eq = equilibrium_state(params, spin, (1000.0, 900.0, l30), orbit_consistent=True)
    traj = simulate(params, eq, 1e-3, output_step_deg=1.0)
    r, beta = traj.r[0, :2], traj.beta[0, :2]
    return state_from_paper(
        params,
        r * (1 + 1e-6),
        beta,
        [2e-5, -1e-5],
        [0.0, 0.0],
        [spin, spin + 1e-4],
        [0.01, -0.005],
        (1000.0, 900.0, l30),
    )


@pytest.mark.parametrize("e", [0.0, 0.1])
def test_fourth_order_convergence(e):
    params = FormationParams(mass_ratios=(0.3, 0.3, 0.4), stiffness_m=1e7, eccentricity=e)
    state = _perturbed_unequal_state(params)
    end = 0.25 * TWO_PI
    ref = simulate(params, state, end, output_step_deg=15, steps_per_orbit=64000)
    errors = []
    for n in (4000, 8000, 16000):
        traj = simulate(params, state, end, output_step_deg=15, steps_per_orbit=n)
        errors.append(np.max(np.abs(traj.strain - ref.strain)))
        assert traj.stats.slack_fraction == 0.0  # smooth forces: the order is meaningful
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    # order 4: halving the step divides the error by 2**4 = 16
    assert np.all(ratios > 13) and np.all(ratios < 19), (errors, ratios)


def test_jacobi_integral_conserved_over_ten_orbits(paper_params, paper_state):
    traj = simulate(paper_params, paper_state, 10 * TWO_PI, output_step_deg=30)
    j0 = jacobi_integral(paper_params, paper_state)
    drift = [
        abs(jacobi_integral(paper_params, traj.state(k)) - j0) / abs(j0)
        for k in range(0, traj.anomaly.size, 12)
    ]
    assert max(drift) < 1e-10


def test_centre_of_mass_stays_at_origin():
    params = FormationParams(mass_ratios=(0.3, 0.3, 0.4), stiffness_m=1e7, eccentricity=0.1)
    state = _perturbed_unequal_state(params)
    traj = simulate(params, state, TWO_PI, output_step_deg=10)
    cm = np.einsum("i,nik->nk", params.mu, traj.inertial_position_m)
    cm_vel = np.einsum("i,nik->nk", params.mu, traj.inertial_velocity)
    assert np.max(np.abs(cm)) < 1e-9
    assert np.max(np.abs(cm_vel)) < 1e-9


def test_angular_momentum_conserved_without_gravity_gradient():
    params = FormationParams(mass_ratios=(0.3, 0.3, 0.4), stiffness_m=1e7, gravity_gradient=False)
    state = _perturbed_unequal_state(FormationParams(mass_ratios=(0.3, 0.3, 0.4), stiffness_m=1e7))
    traj = simulate(params, state, 2 * TWO_PI, output_step_deg=30)
    h0 = angular_momentum(params, state)
    h = np.array([angular_momentum(params, traj.state(k)) for k in range(traj.anomaly.size)])
    assert np.max(np.abs(h - h0)) / np.linalg.norm(h0) < 1e-12


def test_angular_momentum_conserved_for_equal_masses_circular_orbit(paper_params, paper_state):
    """Equal masses on an equilateral triangle have an isotropic in-plane inertia tensor, so the
    gravity-gradient torque vanishes up to the O(strain) deformation: H is conserved (e = 0, no
    reeling)."""
    traj = simulate(paper_params, paper_state, 2 * TWO_PI, output_step_deg=10)
    h0 = angular_momentum(paper_params, paper_state)
    h = np.array([angular_momentum(paper_params, traj.state(k)) for k in range(traj.anomaly.size)])
    assert np.max(np.abs(h - h0)) / np.linalg.norm(h0) < 1e-9


def test_angular_momentum_changes_by_the_gravity_gradient_torque():
    """Unequal masses: H_z changes, and exactly by the time integral of the tidal torque."""
    params = FormationParams(mass_ratios=(0.3, 0.3, 0.4), stiffness_m=1e7)
    state = _perturbed_unequal_state(params)
    traj = simulate(params, state, TWO_PI, output_step_deg=0.25)
    h = np.array([angular_momentum(params, traj.state(k))[2] for k in range(traj.anomaly.size)])
    # torque_z = sum mu_i (rho_i x 3 (rho_i . R) R)_z = -3 sum mu_i (rho . R)(rho . S)
    p = traj.position_m  # axes (normal, vertical, along-track)
    torque = -3.0 * np.sum(params.mu * p[..., 1] * p[..., 2], axis=-1)
    impulse = np.concatenate(
        [[0.0], np.cumsum(0.5 * (torque[1:] + torque[:-1]) * np.diff(traj.time))]
    )
    assert np.max(np.abs(h - h[0])) > 1e-4 * abs(h[0])  # the torque is real
    np.testing.assert_allclose(h - h[0], impulse, atol=1e-3 * np.max(np.abs(h - h[0])))


def test_trajectory_state_chains_runs(paper_params, paper_state):
    whole = simulate(paper_params, paper_state, 0.2, output_step_deg=5, steps_per_orbit=20000)
    half = simulate(paper_params, paper_state, 0.1, output_step_deg=5, steps_per_orbit=20000)
    rest = simulate(paper_params, half.state(), 0.2, output_step_deg=5, steps_per_orbit=20000)
    np.testing.assert_allclose(
        rest.inertial_position_m[-1], whole.inertial_position_m[-1], rtol=0, atol=1e-9
    )


@pytest.mark.parametrize("e", [0.02, 0.1, 0.5, 0.9])
def test_kepler_node_interpolation_error_is_negligible(e):
    """theta(t) between Kepler nodes (1 deg apart) is a cubic Hermite interpolant: its error must
    stay far below what the 1e-6 strain accuracy needs, at any eccentricity used."""
    from tether_env.physics.kernel import _hermite, kepler_node_spacing
    from tether_env.physics.orbit import anomaly_from_time

    worst = 0.0
    spacing = kepler_node_spacing(e)
    for t0 in np.linspace(0.0, TWO_PI, 73):
        ta, tb = anomaly_from_time(t0, e), anomaly_from_time(t0 + spacing, e)
        ra = (1 + e * np.cos(ta)) ** 2 / (1 - e * e) ** 1.5
        rb = (1 + e * np.cos(tb)) ** 2 / (1 - e * e) ** 1.5
        for x in np.linspace(0.0, 1.0, 11):
            exact = anomaly_from_time(t0 + x * spacing, e)
            approx, _ = _hermite(x, spacing, ta, ra, tb, rb)
            worst = max(worst, abs(approx - exact))
    # 1e-10 rad moves a reel law at 125 m/rad by ~1e-8 m: < 1e-5 of the stiff strain at 1 km
    assert worst < 2e-10, worst
