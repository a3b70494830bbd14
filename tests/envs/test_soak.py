"""Long random-action soak: no NaN, no exception, no memory growth."""

import tracemalloc

import gymnasium as gym
import numpy as np
import pytest

from tests.envs.conftest import ALL_IDS
from tether_env.envs.batch import max_episode_steps

SOAK_STEPS = 100_000


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_random_action_soak(env_id):
    env = gym.make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    actions = rng.uniform(-1, 1, (SOAK_STEPS, 3))
    episodes = 0
    tracemalloc.start()
    baseline = None
    for k in range(SOAK_STEPS):
        obs, reward, term, trunc, _ = env.step(actions[k])
        if not (np.all(np.isfinite(obs)) and np.isfinite(reward)):
            raise AssertionError(f"non-finite output at step {k}")
        if term or trunc:
            env.reset()
            episodes += 1
        if k == SOAK_STEPS // 10:
            baseline = tracemalloc.get_traced_memory()[0]
    growth = tracemalloc.get_traced_memory()[0] - baseline
    tracemalloc.stop()
    # every episode ends by its horizon, so the soak must have crossed at least this many resets
    assert episodes >= SOAK_STEPS // max_episode_steps(env.unwrapped.task) - 1, episodes
    assert growth < 1_000_000, growth
