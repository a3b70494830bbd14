"""Long random-action soak: no NaN, no exception, no memory growth."""

import tracemalloc

import gymnasium as gym
import numpy as np
import pytest

from tests.envs.conftest import ALL_IDS
from tether_env.envs.batch import max_episode_steps

# v0 episodes run to the horizon whatever the actions (a step soak); in v1 random actions end an
# episode at the first slack substep, within 1-3 steps, so the same steps are mostly resets (a
# reset soak, ~1 ms each): fewer steps still cross thousands of episodes.
SOAK_STEPS = {"v0": 100_000, "v1": 10_000}


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_random_action_soak(env_id):
    env = gym.make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    steps = SOAK_STEPS[env_id.rsplit("-", 1)[1]]
    actions = rng.uniform(-1, 1, (steps, 3))
    episodes = 0
    tracemalloc.start()
    baseline = None
    for k in range(steps):
        obs, reward, term, trunc, _ = env.step(actions[k])
        if not (np.all(np.isfinite(obs)) and np.isfinite(reward)):
            raise AssertionError(f"non-finite output at step {k}")
        if term or trunc:
            env.reset()
            episodes += 1
        if k == steps // 10:
            baseline = tracemalloc.get_traced_memory()[0]
    growth = tracemalloc.get_traced_memory()[0] - baseline
    tracemalloc.stop()
    # every episode ends by its horizon at the latest, so the soak crossed at least this many resets
    assert episodes >= steps // max_episode_steps(env.unwrapped.task) - 1, episodes
    assert growth < 1_000_000, growth
