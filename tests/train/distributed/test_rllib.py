"""``python -m train.rllib``: one PPO iteration, checkpoint save + restore, deterministic episode.

Runs in the RLlib venv (``.venv-rllib``, see the README), collected only when named on the command
line (``conftest.py``); skipped where RLlib is not installed.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("ray.rllib")

from tether_env.envs.vector_env import TetherFormationVectorEnv  # noqa: E402
from tether_env.evaluation import run_episodes  # noqa: E402
from train.distributed.rllib import CHECKPOINT, RLlibPolicy, main, make_env  # noqa: E402

ENV_ID = "tether_env/Deploy-v1"
# one iteration: 512 env steps from 4 formations, one SGD epoch, a small network
TINY = ["--env", ENV_ID, "--timesteps", "1", "--num-envs", "4", "--train-batch-size", "512"]
TINY += ["--minibatch-size", "256", "--num-epochs", "1", "--hidden", "16", "16"]
TINY += ["--seed", "5", "--num-cpus", "2", "-v", "0"]


@pytest.fixture(scope="module")
def rllib_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("rllib") / "run"
    assert main([*TINY, "--episodes", "2", "--out", str(run_dir)]) == 0
    return run_dir


def test_rllib_run_directory_has_checkpoint_progress_and_report(rllib_run):
    for name in ("config.json", "command.txt", "run.json", "progress.jsonl", "report/results.md"):
        assert (rllib_run / name).is_file(), name
    assert (rllib_run / CHECKPOINT / "rllib_checkpoint.json").is_file()
    meta = json.loads((rllib_run / "run.json").read_text())
    assert meta["iterations"] == 1 and meta["env_steps"] >= 512 and meta["seed"] == 5
    progress = [
        json.loads(line) for line in (rllib_run / "progress.jsonl").read_text().splitlines()
    ]
    assert len(progress) == 1 and math.isfinite(progress[0]["episode_return_mean"])
    table = (rllib_run / "report/results.md").read_text()
    assert "| rllib ppo |" in table and "| shaping + damper |" in table


def test_rllib_checkpoint_restores_the_trained_module(rllib_run):
    import ray
    from ray.rllib.algorithms.algorithm import Algorithm

    from train.distributed.rllib import register

    register()
    algo = Algorithm.from_checkpoint(str(rllib_run / CHECKPOINT))
    try:
        restored = RLlibPolicy(algo.get_module(), make_env({"env_id": ENV_ID}).action_space)
        loaded = RLlibPolicy.from_checkpoint(rllib_run / CHECKPOINT, ENV_ID)
        obs = np.random.default_rng(0).normal(size=(8, restored.module.observation_space.shape[0]))
        np.testing.assert_array_equal(restored.predict(obs)[0], loaded.predict(obs)[0])
    finally:
        algo.stop()
        ray.shutdown()


def test_rllib_resume_continues_from_the_checkpoint(rllib_run):
    assert main(["--resume", str(rllib_run), "--timesteps", "1", "--episodes", "0", "-v", "0"]) == 0
    meta = json.loads((rllib_run / "run.json").read_text())
    assert meta["iterations"] == 2 and meta["resumes"] == 1 and meta["env_steps"] >= 1024
    assert len((rllib_run / "command.txt").read_text().splitlines()) == 2


def test_rllib_deterministic_episode_is_reproducible(rllib_run, monkeypatch):
    monkeypatch.chdir(rllib_run.parent)  # a relative checkpoint path works too
    policy = RLlibPolicy.from_checkpoint(f"{rllib_run.name}/{CHECKPOINT}", ENV_ID)
    first, _ = run_episodes(ENV_ID, policy, 1, 2_000_000, trace=False)
    second, _ = run_episodes(ENV_ID, policy, 1, 2_000_000, trace=False)
    assert first == second and math.isfinite(first[0]["episode_return"])
    action, _ = policy.predict(np.zeros(policy.module.observation_space.shape, np.float32))
    assert action.shape == (3,) and np.all(np.abs(action) <= 1.0)


def test_rllib_env_creator_builds_the_native_vector_env():
    venv = make_env({"env_id": ENV_ID, "num_envs": 3})
    assert isinstance(venv.unwrapped, TetherFormationVectorEnv) and venv.num_envs == 3
    venv.close()
