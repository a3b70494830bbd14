"""The reward ranks policies like the success metric, and the 'deploy short' shortcut is closed."""

import functools

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy

SEEDS = 2_000  # held-out range used by the tests
N = 24


def _evaluate(env_id, make_policy, n=N, **env_kwargs):
    """(mean return, success rate) of ``make_policy(env)`` on N held-out seeds. A baseline's
    result is computed once per process: the reward tests of every version compare against the
    same few (the evaluation is a function of its arguments: fixed seeds, deterministic laws)."""
    return _evaluated(env_id, make_policy, n, tuple(sorted(env_kwargs.items())))


@functools.cache
def _evaluated(env_id, make_policy, n, env_kwargs):
    env_kwargs = dict(env_kwargs)
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **env_kwargs)
    policy = make_policy(venv.unwrapped)
    obs, _ = venv.reset(seed=SEEDS)
    done = np.zeros(n, dtype=bool)
    ret, success = np.zeros(n), np.zeros(n)
    while not done.all():
        action, _ = policy.predict(obs)
        obs, reward, term, trunc, info = venv.step(action)
        ret += np.where(done, 0.0, reward)
        end = (term | trunc) & ~done
        if end.any():
            success[end] = info["is_success"][end]
        done |= end
    return ret.mean(), success.mean()


class ParkOffsetPolicy(SmoothShapingPolicy):
    """'Deploy short': drive the length offset to its clip and keep it there."""

    def rates(self, obs):
        return -np.sign(self.delta) * np.ones((obs.shape[0], 3)) * 1e9


@pytest.mark.parametrize(
    "env_id", ["tether_env/Deploy-v1", "tether_env/Retrieve-v1", "tether_env/Deploy-v0"]
)
def test_mean_return_orders_baselines_like_success_rate(env_id):
    results = [
        _evaluate(env_id, cls) for cls in (SineLawPolicy, SmoothShapingPolicy, ShapingDamperPolicy)
    ]
    returns, successes = zip(*results, strict=False)
    assert successes[0] < successes[1] < successes[2], successes
    assert returns[0] < returns[1] < returns[2], returns


@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v1", "tether_env/Deploy-v0"])
def test_parking_the_offset_at_its_clip_scores_below_smooth_shaping(env_id):
    park_return, park_success = _evaluate(env_id, ParkOffsetPolicy)
    smooth_return, _ = _evaluate(env_id, SmoothShapingPolicy)
    assert park_success == 0.0
    assert park_return < smooth_return
