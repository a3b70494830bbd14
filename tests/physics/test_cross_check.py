"""Independent formulation: the rotating-frame equations with the true anomaly as the independent
variable, integrated by scipy's DOP853, must agree with the kernel (inertial frame, time, SRKN)."""

import numpy as np
from scipy.integrate import solve_ivp

from tether_env.physics import (
    FormationParams,
    SineLaw,
    equilibrium_state,
    paper_coordinates,
    simulate,
    state_from_paper,
    steady_spin_unstretched_l30,
)
from tether_env.physics.state import to_orbital_frame

PAIRS = ((0, 1), (1, 2), (2, 0))


def rotating_frame_rhs(theta, y, params, law):
    """d/dtheta of (rho, rho') in the orbital frame (x vertical, y along-track, z normal)."""
    e, mu, c = params.eccentricity, params.mu, params.stiffness_m
    rho, drho = y[:9].reshape(3, 3), y[9:].reshape(3, 3)
    p = 1.0 + e * np.cos(theta)
    rate = p * p / (1 - e * e) ** 1.5  # dtheta/dt
    rate_deriv = -2 * e * np.sin(theta) * p / (1 - e * e) ** 1.5  # d(rate)/dtheta
    accel_rate = rate * rate_deriv  # d^2 theta / dt^2
    n3 = (p / (1 - e * e)) ** 3
    vel = rate * drho  # d rho/dt in the rotating frame
    acc = n3 * (3 * rho[:, 0:1] * np.array([1.0, 0, 0]) - rho)
    lengths = law.lengths(theta)
    for j, (a, b) in enumerate(PAIRS):
        d = rho[b] - rho[a]
        dist = np.linalg.norm(d)
        eps = dist / lengths[j] - 1
        if eps > 0:
            f = c * eps * d / dist
            acc[a] += f / mu[a]
            acc[b] -= f / mu[b]
    omega = np.array([0, 0, rate])
    omega_dot = np.array([0, 0, accel_rate])
    acc = (
        acc
        - 2 * np.cross(omega, vel)
        - np.cross(omega_dot, rho)
        - np.cross(omega, np.cross(omega, rho))
    )
    dd = (acc - accel_rate * drho) / (rate * rate)
    return np.concatenate([drho.ravel(), dd.ravel()])


def test_kernel_agrees_with_rotating_frame_solve_ivp():
    params = FormationParams(mass_ratios=(0.4, 0.25, 0.35), stiffness_m=1e6, eccentricity=0.1)
    theta0 = 0.7
    l30 = steady_spin_unstretched_l30(params, 2.0, 1000.0, 900.0, theta0, orbit_consistent=True)
    eq = equilibrium_state(params, 2.0, (1000.0, 900.0, l30), theta0, orbit_consistent=True)
    c = paper_coordinates(eq.position_m[None], eq.velocity[None], np.array([theta0]), 0.1)
    lengths = (1000.0, 900.0, l30)
    state = state_from_paper(
        params,
        c["r"][0, :2],
        c["beta"][0, :2],
        [0.01, -0.02],
        [0.0, 0.0],
        [2.0, 2.0],
        [0.03, -0.02],
        lengths,
        theta0,
    )
    law = SineLaw(lengths, (1020.0, 890.0, l30 * 1.01), 2.0, start_anomaly_rad=theta0)
    end = theta0 + 0.1 * 2 * np.pi
    traj = simulate(params, state, end, reel=law, output_step_deg=6.0, steps_per_orbit=40000)
    assert traj.stats.slack_fraction == 0.0

    pos, vel = to_orbital_frame(
        state.position_m[None], state.velocity[None], np.array([theta0]), 0.1
    )
    order = [1, 2, 0]  # paper axes (normal, vertical, along) -> (vertical, along, normal)
    rate0 = (1 + 0.1 * np.cos(theta0)) ** 2 / (1 - 0.01) ** 1.5
    y0 = np.concatenate([pos[0][:, order].ravel(), (vel[0][:, order] / rate0).ravel()])
    sol = solve_ivp(
        rotating_frame_rhs,
        (theta0, end),
        y0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-9,
        t_eval=traj.anomaly,
        args=(params, law),
    )
    assert sol.success
    rho = sol.y[:9].T.reshape(-1, 3, 3)
    lengths_t = law.lengths(sol.t)
    ref = np.stack([np.linalg.norm(rho[:, b] - rho[:, a], axis=-1) for a, b in PAIRS], -1)
    ref_strain = ref / lengths_t - 1
    err = np.max(np.abs(traj.strain - ref_strain)) / np.max(np.abs(ref_strain))
    assert err < 1e-6, err
