"""The env against the physics API, and the manoeuvre's physics claims."""

import gymnasium as gym
import numpy as np
import pytest

from tests.envs.info_checks import assert_info_equal
from tether_env.analysis import spin_rate_after_length_change
from tether_env.envs import core
from tether_env.envs.reset import initial_state
from tether_env.physics import SineLaw, simulate
from tether_env.physics.orbit import anomaly_rate


@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v0", "tether_env/RetrieveStiff-v0"])
def test_zero_action_reproduces_the_sine_law_of_the_physics_api(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=3)
    scenario = env.scenario
    params, state = initial_state(scenario)
    spo = int(env._batch.prm[0, core.PRM_COL.steps_per_orbit])
    n_steps = 50
    strains = []
    for _ in range(n_steps):
        env.step(np.zeros(3))
        strains.append(env.formation_state()[1].strain())
    law = SineLaw(scenario.initial_lengths_m, scenario.final_lengths_m, scenario.duration_orbits)
    dtheta = env.task.control_interval_deg
    traj = simulate(
        params,
        state,
        np.radians(n_steps * dtheta),
        reel=law,
        output_step_deg=dtheta,
        steps_per_orbit=spo,
    )
    # same law, same kernel, same steps; only the anomaly grid differs in the last bit (the env adds
    # dtheta per step, simulate multiplies), which the slack dynamics amplify to ~1e-11
    strains = np.array(strains)
    np.testing.assert_allclose(strains, traj.strain[1:], rtol=0, atol=1e-7 * np.abs(strains).max())


def test_action_saturates_the_length_offset():
    env = gym.make("tether_env/Deploy-v0").unwrapped
    env.reset(seed=0, options={"nominal": True})
    for _ in range(200):
        obs, *_ = env.step(-np.ones(3))
    offset = obs[core.OBS_BASE["offset"]]
    np.testing.assert_allclose(offset, -1.0, atol=1e-6)  # exactly at -limit, not beyond


def test_out_of_range_finite_action_is_clipped():
    a = gym.make("tether_env/Deploy-v0").unwrapped
    b = gym.make("tether_env/Deploy-v0").unwrapped
    a.reset(seed=4)
    b.reset(seed=4)
    oa, ra, *_, ia = a.step(np.array([5.0, -7.0, 0.3]))
    ob, rb, *_, ib = b.step(np.array([1.0, -1.0, 0.3]))
    np.testing.assert_array_equal(oa, ob)
    assert ra == rb
    assert_info_equal(ia, ib)


def test_episode_lasts_tau_plus_settle_orbits():
    deploy_env = gym.make("tether_env/Deploy-v0")  # v0: the sine law's slack does not end it
    deploy_env.reset(seed=0, options={"duration_orbits": 1.0, "nominal": True})
    steps = 0
    while True:
        *_, terminated, truncated, info = deploy_env.step(np.zeros(3))
        steps += 1
        if terminated or truncated:
            break
    assert steps == 900  # (1 + 1.5) orbits x 360 steps of 1 deg
    assert info["termination_reason"] == "horizon"
    sc = deploy_env.unwrapped.scenario
    eq63 = spin_rate_after_length_change(
        sc.mass_ratios, sc.spin_rate, sc.initial_lengths_m, sc.final_lengths_m
    )
    assert info["predicted_final_spin_rate"] == pytest.approx(eq63, rel=1e-12)
    assert np.isfinite(info["final_spin_rate"])


# Measured with the damper (taut), nominal scenarios, tau = 1 orbit: the final beta'_1 is within
# 0.6 % (Deploy-v0) and 0.9 % (Retrieve-v0) of Eq 63 in inertial spin 1 + beta'; the rest is the
# gravity-gradient modulation of a non-rigid spin. The open-loop sine law goes slack and misses
# by 2.8 % (Deploy-v0).
EQ63_INERTIAL_SPIN_REL_TOL = 0.02


@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v0", "tether_env/Retrieve-v0"])
def test_final_spin_matches_eq63_when_taut(env_id):
    from agents import ShapingDamperPolicy

    env = gym.make(env_id)
    obs, info = env.reset(seed=0, options={"duration_orbits": 1.0, "nominal": True})
    sc = info["scenario"]
    policy = ShapingDamperPolicy(env)
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
    assert info["slack_fraction"] == 0.0
    eq63 = spin_rate_after_length_change(
        sc.mass_ratios, sc.spin_rate, sc.initial_lengths_m, sc.final_lengths_m
    )
    assert abs(sc.spin_rate - eq63) > 5.0  # the manoeuvre changes the spin a lot
    # the measured spin is the env's own estimate (physics.frames); check it against the closed
    # form of the physics state: beta_1 = phi_1 - theta with phi_1 satellite 1's in-plane
    # inertial angle, so beta'_1 = (x vy - y vx) / ((x^2 + y^2) theta_dot) - 1
    params, state = env.unwrapped.formation_state()
    (x, y, _), (vx, vy, _) = state.position_m[0], state.velocity[0]
    theta_dot = anomaly_rate(state.anomaly_rad, params.eccentricity)
    spin = (x * vy - y * vx) / ((x * x + y * y) * theta_dot) - 1.0
    assert info["final_spin_rate"] == pytest.approx(spin, rel=1e-9)
    assert abs(info["final_spin_rate"] - eq63) <= EQ63_INERTIAL_SPIN_REL_TOL * (1.0 + eq63)


@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v1", "tether_env/Deploy-v0"])
def test_nonfinite_state_ends_the_episode_with_finite_outputs(env_id):
    """A state driven non-finite through the real step path: finite observation and reward, the
    episode ends with the reason, and the episode metrics stay finite."""
    env = gym.make(env_id).unwrapped
    env.reset(seed=1)
    env.step(np.zeros(3))
    env._batch.vel[0, 0, 0] = np.inf  # e.g. what an unresolved step would leave behind
    obs, reward, terminated, truncated, info = env.step(np.zeros(3))
    assert terminated and not truncated
    assert info["termination_reason"] == "nonfinite"
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert info["reward_collapse"] < 0.0  # failing is penalised, not NaN
    assert np.isfinite(info["ripple"]) and not info["is_success"]


def test_formation_kinematics_match_an_independent_rotation_and_hz_over_iz():
    """physics.frames.formation_kinematics (the one frame conversion, used by the env's
    observations and by paper_coordinates) against the orbital frame built from a numpy
    rotation and the rate by finite differences of the angles, and its spin against H_z / I_z,
    on a tilted eccentric state."""
    from tether_env.physics import FormationState, angular_momentum
    from tether_env.physics.frames import KINEMATICS, KINEMATICS_COL, formation_kinematics

    env = gym.make("tether_env/Deploy-v0").unwrapped
    env.reset(seed=8, options={"tilt_deg": 5.0, "eccentricity": 0.15, "out_of_plane_rate": 0.05})
    for _ in range(37):
        env.step(np.full(3, 0.2))
    b = env._batch
    e = float(b.prm[0, core.PRM_COL.e])
    mu = b.prm[0, core.PRM["mu"]]
    theta = float(b.theta[0])

    def angles(pos, th):
        c, s = np.cos(th), np.sin(th)
        vert = pos[:, 0] * c + pos[:, 1] * s
        along = -pos[:, 0] * s + pos[:, 1] * c
        return np.arctan2(along, vert), np.arcsin(pos[:, 2] / np.linalg.norm(pos, axis=1))

    kin = np.empty(KINEMATICS.size)
    formation_kinematics(b.pos[0], b.vel[0], theta, e, mu, kin)
    beta, eta = angles(b.pos[0], theta)
    assert np.mod(kin[KINEMATICS_COL.beta1] - beta[0] + np.pi, 2 * np.pi) - np.pi == pytest.approx(
        0, abs=1e-12
    )
    np.testing.assert_allclose(kin[KINEMATICS_COL.eta : KINEMATICS_COL.eta + 3], eta, atol=1e-12)
    # rates d/dtheta by central differences of the free-flight motion over +-dt
    dt = 1e-6
    rate = anomaly_rate(theta, e)
    fwd = angles(b.pos[0] + dt * b.vel[0], theta + rate * dt)
    bwd = angles(b.pos[0] - dt * b.vel[0], theta - rate * dt)
    beta_rate = (fwd[0][0] - bwd[0][0]) / (2 * rate * dt)
    eta_rate = (fwd[1] - bwd[1]) / (2 * rate * dt)
    assert kin[KINEMATICS_COL.beta1_rate] == pytest.approx(beta_rate, rel=1e-6)
    np.testing.assert_allclose(
        kin[KINEMATICS_COL.eta_rate : KINEMATICS_COL.eta_rate + 3], eta_rate, rtol=1e-5, atol=1e-9
    )
    params, _ = initial_state(env.scenario)
    state = FormationState(b.pos[0], b.vel[0], theta, float(b.time[0]), np.ones(3))
    h = angular_momentum(params, state)[2]
    inertia = np.sum(params.mu * (b.pos[0, :, 0] ** 2 + b.pos[0, :, 1] ** 2))
    assert kin[KINEMATICS_COL.spin] == pytest.approx(h / inertia, rel=1e-12)
