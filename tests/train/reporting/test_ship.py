"""``train.reporting.ship.portable_archive``: a shipped SB3 archive holds no path of the machine
that trained it, and acts as the original does."""

from __future__ import annotations

import json
import zipfile

import numpy as np

from tether_env.envs.sb3 import TetherSB3VecEnv


def test_the_shipped_archive_drops_the_tensorboard_path_and_acts_the_same(tmp_path):
    from stable_baselines3 import PPO

    from train.reporting.ship import portable_archive

    env = TetherSB3VecEnv("tether_env/Deploy-v2", num_envs=2)
    log = tmp_path / "machine" / "tb"
    model = PPO("MlpPolicy", env, n_steps=8, batch_size=16, tensorboard_log=str(log), seed=3)
    model.save(tmp_path / "trained.zip")
    portable_archive(tmp_path / "trained.zip", tmp_path / "model.zip")
    with (
        zipfile.ZipFile(tmp_path / "trained.zip") as a,
        zipfile.ZipFile(tmp_path / "model.zip") as b,
    ):
        assert a.namelist() == b.namelist()
        assert json.loads(a.read("data"))["tensorboard_log"] == str(log)
        assert json.loads(b.read("data"))["tensorboard_log"] is None
        assert str(tmp_path) not in b.read("data").decode()
        for name in a.namelist():
            if name != "data":
                assert a.read(name) == b.read(name), name
    obs = env.reset()
    original = PPO.load(tmp_path / "trained.zip").predict(obs, deterministic=True)[0]
    shipped = PPO.load(tmp_path / "model.zip").predict(obs, deterministic=True)[0]
    assert np.array_equal(original, shipped)
    env.close()
