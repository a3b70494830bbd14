"""The SB3 VecEnv adapter: same-step autoreset with terminal observations; SB3 trains on it."""

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

from tether_env.envs import core  # noqa: E402
from tether_env.envs.sb3 import TetherSB3VecEnv  # noqa: E402


def test_adapter_resets_in_the_same_step_and_keeps_the_terminal_observation():
    env = TetherSB3VecEnv("tether_env/Deploy-v0", num_envs=4, seed=7)
    env.set_options({"duration_orbits": 0.2, "nominal": True})
    obs = env.reset()
    assert obs.shape == (4, 33)
    done_seen = False
    for _ in range(700):  # (0.2 + 1.5) orbits = 612 steps
        obs, rewards, dones, infos = env.step(np.zeros((4, 3), dtype=np.float32))
        assert rewards.shape == (4,) and len(infos) == 4
        if dones.any():
            i = int(np.flatnonzero(dones)[0])
            terminal = infos[i]["terminal_observation"]
            assert terminal.shape == (33,)
            assert terminal[19] <= 1e-9  # no episode time left in the terminal observation
            assert obs[i, core.OBS_COL.remaining_time] == pytest.approx(
                1.0
            )  # the returned observation starts a new one
            assert "is_success" in infos[i]
            done_seen = True
            break
    assert done_seen


def test_adapter_rejects_unknown_ids():
    with pytest.raises(ValueError, match="valid ids"):
        TetherSB3VecEnv("tether_env/Nope-v0")


def test_ppo_trains_through_the_adapter():
    """One PPO update on adapter data: the rollout fills, and the update moves the policy."""
    import torch

    env = TetherSB3VecEnv("tether_env/Deploy-v0", num_envs=4, seed=0)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, verbose=0)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(128)
    assert model.num_timesteps == 128
    observations = model.rollout_buffer.observations.reshape(-1, 33)
    assert np.all(np.isfinite(observations)) and np.ptp(observations, axis=0).max() > 0
    after = list(model.policy.parameters())
    moved = [not torch.equal(a, b.detach()) for a, b in zip(before, after, strict=True)]
    assert all(moved)
    action, _ = model.predict(env.reset(), deterministic=True)
    assert env.action_space.contains(action[0])


class _Counter:
    def __init__(self):
        self.calls = 0

    def __call__(self, step=1):
        self.calls += step
        return self.calls


def test_env_method_calls_the_vector_method_once():
    env = TetherSB3VecEnv("tether_env/Deploy-v0", num_envs=4, seed=0)
    counter = _Counter()
    env.venv.count = counter
    assert env.env_method("count", 2) == [2, 2, 2, 2]
    assert counter.calls == 2
    assert env.env_method("count", indices=[3, 2, 1, 0]) == [3] * 4
    with pytest.raises(ValueError, match=r"indices=\[1\] name a subset of the 4 envs"):
        env.env_method("count", indices=[1])
    assert counter.calls == 3


def test_set_attr_honours_indices():
    env = TetherSB3VecEnv("tether_env/Deploy-v0", num_envs=4, seed=0)
    env.set_attr("marker", 5)
    assert env.get_attr("marker") == [5] * 4
    env.set_attr("marker", 6, indices=range(4))
    assert env.get_attr("marker", indices=[0]) == [6]
    with pytest.raises(ValueError, match=r"set_attr\(.marker.\): indices=0 name a subset"):
        env.set_attr("marker", 7, indices=0)
    assert env.get_attr("marker") == [6] * 4
