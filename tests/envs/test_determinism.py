"""Same seed -> same trajectory and infos; pickling; single vs vector equivalence."""

import pickle

import gymnasium as gym
import numpy as np
import pytest

from tests.envs.conftest import SOFT_IDS, steps_of
from tests.envs.info_checks import assert_info_equal
from tether_env.envs.infos import row_info

# every version's soft Deploy task, and Retrieve-v1 (v1 episodes end within a few steps, so a
# short rollout crosses many resets; v0 and v2 run on, and SHORT makes their episodes short)
IDS = (*SOFT_IDS, "tether_env/Deploy-v2", "tether_env/Reconfigure-v2", "tether_env/StationKeep-v2")
# and the stiff reconfiguration, over the same orbits in ten times the steps (the slow suite)
IDS += (pytest.param("tether_env/ReconfigureStiff-v2", marks=pytest.mark.slow),)
SHORT = {"duration_orbits_range": (0.1, 0.2), "settle_orbits": 0.1}  # <= 108 steps
OPTIONS = {"duration_orbits": 0.05, "spin_rate": 7.5}


def _rollout(env, seed, n, action_seed=0, options=None):
    """[(obs, reward, terminated, info)] of ``n`` random-action steps from ``reset(seed, options)``,
    resets (without options) included as (obs, None, None, info)."""
    rng = np.random.default_rng(action_seed)
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, None, None, info)]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append((obs, r, term, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs, None, None, info))
    return out


def _assert_same_rollout(a, b):
    assert len(a) == len(b)
    for k, ((oa, ra, ta, ia), (ob, rb, tb, ib)) in enumerate(zip(a, b, strict=True)):
        np.testing.assert_array_equal(oa, ob, err_msg=f"entry {k}")
        assert (ra, ta) == (rb, tb), k
        assert_info_equal(ia, ib, f"entry {k}")


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout_and_infos(env_id):
    a = _rollout(gym.make(env_id, **SHORT), 11, steps_of(env_id, 300), options=OPTIONS)
    b = _rollout(gym.make(env_id, **SHORT), 11, steps_of(env_id, 300), options=OPTIONS)
    _assert_same_rollout(a, b)
    resets = [info["scenario"] for _, r, _, info in a if r is None]
    assert len(resets) >= 3 and resets[0].duration_orbits == 0.05
    assert all(sc.duration_orbits != 0.05 for sc in resets[1:])  # the options were for one reset
    c = _rollout(gym.make(env_id, **SHORT), 12, 5)
    assert not np.array_equal(a[0][0], c[0][0])


def test_pickle_round_trip_mid_episode(deploy_env):
    deploy_env.reset(seed=5)
    for _ in range(20):
        deploy_env.step(np.full(3, 0.2))
    clone = pickle.loads(pickle.dumps(deploy_env))
    for _ in range(30):
        a = deploy_env.step(np.full(3, -0.1))
        b = clone.step(np.full(3, -0.1))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
        assert_info_equal(a[4], b[4])


@pytest.mark.parametrize("env_id", IDS)
def test_vector_sub_env_equals_single_env_with_same_seed(env_id):
    """Sub-env i against a single env seeded ``seed + i`` and reset with the options once, then
    without: observations, rewards, terminations and infos (row i of the batched infos) equal,
    across autoresets (NEXT_STEP: the restart step gives the reset's observation and info)."""
    n, seed = 3, 100
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **SHORT)
    singles = [gym.make(env_id, **SHORT) for _ in range(n)]
    vobs, vinfo = venv.reset(seed=seed, options=OPTIONS)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i, options=OPTIONS)
        np.testing.assert_array_equal(vobs[i], obs)
        assert_info_equal(row_info(vinfo, i), info, f"reset {i}")
    rng = np.random.default_rng(0)
    episodes = np.zeros(n, dtype=int)
    pending = np.zeros(n, dtype=bool)
    for k in range(steps_of(env_id, 400)):
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions)
        for i, env in enumerate(singles):
            if pending[i]:  # NEXT_STEP autoreset: this step returns the new episode's first obs
                obs, info = env.reset()
                pending[i] = False
                assert vrew[i] == 0.0 and not vterm[i]
            else:
                obs, rew, term, trunc, info = env.step(actions[i])
                assert vrew[i] == pytest.approx(rew, abs=0, rel=0)
                assert vterm[i] == term
                pending[i] = term or trunc
                episodes[i] += pending[i]
            np.testing.assert_array_equal(vobs[i], obs)
            assert_info_equal(row_info(vinfo, i), info, f"step {k}, sub-env {i}")
    assert (episodes >= 2).all(), episodes
