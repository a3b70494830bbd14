"""The SB3 VecEnv adapter: same-step autoreset with terminal observations; SB3 trains on it."""

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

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
            assert obs[i, 19] == pytest.approx(1.0)  # the returned observation starts a new one
            assert "is_success" in infos[i]
            done_seen = True
            break
    assert done_seen


def test_adapter_rejects_unknown_ids_and_ppo_learns_on_it():
    with pytest.raises(ValueError, match="valid ids"):
        TetherSB3VecEnv("tether_env/Nope-v0")
    env = TetherSB3VecEnv("tether_env/Deploy-v0", num_envs=4, seed=0)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, verbose=0)
    model.learn(128)
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (4, 3)
