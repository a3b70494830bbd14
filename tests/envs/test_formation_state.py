"""The env's public read API for the formation (``formation_state``)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tether_env  # noqa: F401
from tether_env.envs.reset import initial_state
from tether_env.physics import SineLaw, simulate

ENV_ID = "tether_env/Deploy-v0"


def test_after_reset_it_is_the_scenario_start():
    env = gym.make(ENV_ID)
    env.reset(seed=3)
    params, state = env.unwrapped.formation_state()
    ref_params, ref_state = initial_state(env.unwrapped.scenario, env.unwrapped.task.damping)
    assert params == ref_params
    np.testing.assert_array_equal(state.position_m, ref_state.position_m)
    np.testing.assert_array_equal(state.velocity, ref_state.velocity)
    np.testing.assert_array_equal(state.unstretched_lengths_m, ref_state.unstretched_lengths_m)
    assert state.anomaly_rad == ref_state.anomaly_rad and state.time == ref_state.time


def test_it_is_read_only_and_follows_the_episode():
    env = gym.make(ENV_ID)
    env.reset(seed=4)
    _, start = env.unwrapped.formation_state()
    with pytest.raises(ValueError, match="read-only"):
        start.position_m[0, 0] = 0.0
    for _ in range(5):
        env.step(np.zeros(3, dtype=np.float32))
    params, now = env.unwrapped.formation_state()
    assert now.anomaly_rad == pytest.approx(start.anomaly_rad + 5 * np.radians(1.0))
    # the zero action is the sine law: simulating the same law from the start lands on it
    law = env.unwrapped.scenario
    reel = SineLaw(law.initial_lengths_m, law.final_lengths_m, law.duration_orbits)
    traj = simulate(params, start, now.anomaly_rad, reel=reel, output_step_deg=1.0)
    np.testing.assert_allclose(traj.state().unstretched_lengths_m, now.unstretched_lengths_m)
    # different step counts (env vs simulate defaults): integrator error ~1e-8 relative
    np.testing.assert_allclose(traj.state().position_m, now.position_m, rtol=0, atol=1e-4)


def test_vector_env_rows_match_single_envs():
    venv = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=10)
    for i in range(3):
        env = gym.make(ENV_ID)
        env.reset(seed=10 + i)
        _, single = env.unwrapped.formation_state()
        _, row = venv.unwrapped.formation_state(i)
        np.testing.assert_array_equal(row.position_m, single.position_m)
    with pytest.raises(ValueError, match=r"i must lie in \[0, 3\), got 3"):
        venv.unwrapped.formation_state(3)
