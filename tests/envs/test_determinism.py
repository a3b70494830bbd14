"""Same seed -> same trajectory; pickling; single vs vector equivalence."""

import pickle

import gymnasium as gym
import numpy as np
import pytest

from tests.envs.conftest import SOFT_IDS


def _rollout(env, seed, n, action_seed=0):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append(np.append(obs, r))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs)
    return out


@pytest.mark.parametrize("env_id", SOFT_IDS)
def test_same_seed_same_rollout(env_id):
    a = _rollout(gym.make(env_id), 11, 300)
    b = _rollout(gym.make(env_id), 11, 300)
    for x, y in zip(a, b, strict=False):
        np.testing.assert_array_equal(x, y)
    c = _rollout(gym.make(env_id), 12, 5)
    assert not np.array_equal(a[0], c[0])


def test_pickle_round_trip_mid_episode(deploy_env):
    deploy_env.reset(seed=5)
    for _ in range(20):
        deploy_env.step(np.full(3, 0.2))
    clone = pickle.loads(pickle.dumps(deploy_env))
    for _ in range(30):
        a = deploy_env.step(np.full(3, -0.1))
        b = clone.step(np.full(3, -0.1))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1] == b[1]


@pytest.mark.parametrize("env_id", SOFT_IDS)
def test_vector_sub_env_equals_single_env_with_same_seed(env_id):
    n, seed = 3, 100
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    singles = [gym.make(env_id) for _ in range(n)]
    vobs, _ = venv.reset(seed=seed)
    sobs = [env.reset(seed=seed + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(vobs, np.array(sobs))
    rng = np.random.default_rng(0)
    # short episodes so autoreset is exercised: tau = 0.5 orbits is not forced, so run long enough
    ended_once = np.zeros(n, dtype=bool)
    pending = np.zeros(n, dtype=bool)
    for _ in range(1300):
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        vobs, vrew, vterm, vtrunc, _ = venv.step(actions)
        for i, env in enumerate(singles):
            if pending[i]:  # NEXT_STEP autoreset: this step returns the new episode's first obs
                obs, _ = env.reset()
                pending[i] = False
                np.testing.assert_array_equal(vobs[i], obs)
                assert vrew[i] == 0.0 and not vterm[i]
                continue
            obs, rew, term, trunc, _ = env.step(actions[i])
            np.testing.assert_array_equal(vobs[i], obs)
            assert vrew[i] == pytest.approx(rew, abs=0, rel=0)
            assert vterm[i] == term
            if term or trunc:
                pending[i] = True
                ended_once[i] = True
    assert ended_once.all()
