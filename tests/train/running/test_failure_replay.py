"""Failure replay (``train.running.replay.FailureReplay``): a failed episode's scenario joins the
buffer, a new episode replays it through the reset options (the same start as a fresh env reset with
that scenario), a replay that passes leaves the buffer, the draws are the run seed's, and bad
settings are refused by name when the config is resolved."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.vec_env import VecEnvWrapper

from tether_env.envs.sb3 import TetherSB3VecEnv
from train.running.envs import SpawnedSeeds, TruncatedStarts, make_train_env
from train.running.replay import FailureReplay

ENV_ID = "tether_env/Deploy-v2"
N, STEPS = 4, 5


class MarkSlack(VecEnvWrapper):
    """Reports a slack substep (``cost`` 1) on every step of the rows in ``rows``, and none on the
    others (whatever the physics did: the test is of the bookkeeping)."""

    def __init__(self, venv, rows):
        super().__init__(venv)
        self.rows = set(rows)

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in range(self.num_envs):
            infos[i] = {**infos[i], "cost": float(i in self.rows)}
        return obs, rewards, dones, infos


def _replay(failing, share, seed=11):
    venv = SpawnedSeeds(TetherSB3VecEnv(ENV_ID, num_envs=N))
    venv.seed(seed)
    venv = MarkSlack(TruncatedStarts(venv, share=0.5, steps=STEPS), failing)
    return FailureReplay(venv, share=share, capacity=8, seed=seed)


def _scenario(env, i):
    return dataclasses.asdict(env.unwrapped.reset_infos[i]["scenario"])


def _step(env, steps):
    out = []
    for _ in range(steps):
        out.append(env.step(np.zeros((N, 3), dtype=np.float32)))
    return out


def test_a_failed_scenario_is_replayed_as_a_fresh_reset_with_it_and_leaves_once_passed():
    env = _replay(failing=[0], share=0.999)  # rows 0 and 1 are cut every STEPS steps
    env.reset()
    first = _scenario(env, 0)
    obs = _step(env, STEPS)[-1][0]
    # row 0 failed: its scenario is the buffer's only entry, and both cut rows replay it
    assert list(env.buffer.values()) == [first]
    assert env.replays == 2 and list(env.replaying[:2]) == [0, 0]
    single = gym.make(ENV_ID)
    fresh, _ = single.reset(seed=0, options=first)
    for i in (0, 1):
        assert _scenario(env, i) == first
        assert np.array_equal(obs[i], fresh)
    # row 1 then passes its replay, so the scenario leaves; row 0's failed replay is not re-added
    _step(env, STEPS)
    assert env.buffer == {} and env.replays == 2
    # the rows that run whole episodes were never touched
    assert list(env.replaying[2:]) == [-1, -1]


def test_failures_beyond_the_capacity_push_out_the_oldest():
    env = _replay(failing=[0, 1], share=0.001)
    env.reset()
    seen = []
    for _ in range(6):
        seen += [_scenario(env, 0), _scenario(env, 1)]
        _step(env, STEPS)
    assert env.replays == 0 and list(env.buffer.values()) == seen[-8:]


def test_the_same_seed_replays_the_same_episodes_and_another_seed_differs():
    def run(seed):
        env = _replay(failing=[0], share=0.5, seed=seed)
        env.reset()
        steps = _step(env, 8 * STEPS)
        return np.stack([s[0] for s in steps]), env.replays

    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1] > 0
    assert not np.array_equal(a[0], c[0])


def test_only_the_training_env_replays(tmp_path):
    run = {"failure_replay": {"share": 0.25}, "truncated_starts": {"share": 0.5, "steps": 8}}
    env = make_train_env(ENV_ID, N, seed=3, run=run, gamma=None)
    layers = []
    while hasattr(env, "venv"):
        layers.append(type(env).__name__)
        env = env.venv
    assert layers.index("FailureReplay") < layers.index("TruncatedStarts")
    assert layers.index("WholeEpisodeMonitor") < layers.index("FailureReplay")


@pytest.mark.parametrize(
    ("entry", "match"),
    [
        ({"share": 0.0}, r"failure_replay.*share must lie in \(0, 1\), got 0.0"),
        ({"share": 1.0}, r"failure_replay.*share must lie in \(0, 1\), got 1.0"),
        ({"share": 0.3, "capacity": 0}, r"failure_replay.*capacity must be an int >= 1, got 0"),
        ({"share": 0.3, "size": 4}, r"failure_replay.*size"),
    ],
)
def test_bad_settings_are_refused_by_name_when_the_config_is_resolved(tmp_path, entry, match):
    from train.running.runconfig import RunSpec, resolve

    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({"default": {"n_timesteps": 8, "failure_replay": entry}}))
    with pytest.raises(ValueError, match=match):
        resolve(RunSpec(algo="ppo", env_id=ENV_ID, config_file=str(config)))
    with pytest.raises((ValueError, TypeError), match=match.split(".*")[-1]):
        FailureReplay(SpawnedSeeds(TetherSB3VecEnv(ENV_ID, num_envs=N)), **entry)


@pytest.mark.parametrize(
    "run",
    [
        {},
        {"truncated_starts": {"share": 0.5, "steps": 8}},
        {"failure_replay": {"share": 0.25}},
        {"truncated_starts": {"share": 0.5, "steps": 8}, "failure_replay": {"share": 0.25}},
    ],
)
def test_eval_callback_can_copy_the_statistics_whatever_the_training_only_layers(run):
    """SB3's ``sync_envs_normalization`` walks both chains in lockstep (it raised on the
    training env with truncated starts and failure replay before the eval env was padded)."""
    from stable_baselines3.common.vec_env import sync_envs_normalization

    from train.running.envs import make_eval_env

    run = {**run, "normalize": {"norm_obs": True, "norm_reward": True}}
    train = make_train_env(ENV_ID, N, seed=3, run=run, gamma=0.99)
    train.reset()
    train.step(np.zeros((N, 3), dtype=np.float32))
    evaluation = make_eval_env(ENV_ID, N, seed=4, run=run, gamma=0.99)
    sync_envs_normalization(train, evaluation)
    assert np.array_equal(evaluation.obs_rms.mean, train.obs_rms.mean)
