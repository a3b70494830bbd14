"""Seed streams: every run seed spawns its own sub-env seeds, disjoint from every other run's,
from the EvalCallback's and from the held-out range, and the training envs really use them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from tether_env.evaluation import HELD_OUT_SEED
from train.running.seeds import check_train_seed, eval_callback_seed, sub_env_seeds

ENV_ID = "tether_env/Deploy-v1"


def test_sub_env_seeds_are_the_seed_sequence_children():
    children = np.random.SeedSequence(7).spawn(20)
    expected = [int(c.generate_state(1, np.uint64)[0]) for c in children]
    assert sub_env_seeds(7, 16) == expected[:16]
    assert sub_env_seeds(7, 4, first=16) == expected[16:]  # the first resume's block


def test_two_run_seeds_share_no_sub_env_stream():
    runs = {seed: set(sub_env_seeds(seed, 16)) for seed in range(200)}
    assert all(len(streams) == 16 for streams in runs.values())
    assert len(set().union(*runs.values())) == 200 * 16
    # the old convention (seed + i) shared 15 of 16 streams between seeds 0 and 1
    assert not runs[0] & runs[1]
    evals = set().union(*(sub_env_seeds(eval_callback_seed(s), 32) for s in range(200)))
    held_out = set(range(HELD_OUT_SEED, HELD_OUT_SEED + 10_000))
    assert not evals & set().union(*runs.values()) and not held_out & (evals | runs[0])


def test_train_seeds_stay_below_the_eval_callback_entropies():
    assert check_train_seed(999_999) == 999_999
    for bad in (-1, 1_000_000):
        with pytest.raises(ValueError, match="--seed must lie in"):
            check_train_seed(bad)


def first_obs(seeds: list[int]) -> np.ndarray:
    env = gym.make_vec(ENV_ID, num_envs=len(seeds), vectorization_mode="vector_entry_point")
    obs, _ = env.reset(seed=seeds)
    env.close()
    return obs


def test_the_sb3_training_env_resets_on_the_spawned_seeds_after_the_model_reseeds_it():
    from train.running.envs import make_train_env

    env = make_train_env(ENV_ID, 4, 3, {"normalize": False}, None)
    env.seed(3)  # what an SB3 model does with its own seed (set_random_seed)
    np.testing.assert_array_equal(env.reset(), first_obs(sub_env_seeds(3, 4)))
    resumed = make_train_env(ENV_ID, 4, 3, {"normalize": False}, None, first=4)
    np.testing.assert_array_equal(resumed.reset(), first_obs(sub_env_seeds(3, 4, first=4)))


def test_the_sb3_model_trains_on_the_spawned_seeds(tmp_path):
    from train.running.envs import make_train_env
    from train.running.run import RunSpec, build_model, resolve

    config = resolve(RunSpec(env_id=ENV_ID, seed=5, n_envs=2, timesteps=8))
    env = make_train_env(ENV_ID, 2, 5, {"normalize": False}, None)
    build_model(config, env, tmp_path)  # the model reseeds its env with seed 5
    obs = env.reset()
    np.testing.assert_array_equal(obs, first_obs(sub_env_seeds(5, 2)))
    assert not np.array_equal(obs, first_obs([5, 6]))  # not the plain env's seed + i


def test_rllib_runners_get_their_own_block_of_children():
    from train.distributed.rllib import make_env

    env = make_env({"env_id": ENV_ID, "num_envs": 3, "seed": 11})
    for runner in (0, 2):  # RLlib resets runner w with seed + w
        obs, _ = env.reset(seed=11 + runner)
        np.testing.assert_array_equal(obs, first_obs(sub_env_seeds(11, 3, first=3 * runner)))
    env.close()
