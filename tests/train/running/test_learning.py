"""RL learns the v1 task from scratch: a small PPO budget beats the open-loop sine law."""

from __future__ import annotations

import gymnasium as gym
import pytest

from agents import SineLawPolicy, load_agent
from tether_env.evaluation import TEST_SEED, run_episodes, summarize
from train.running.run import RunSpec, train

EPISODES = 32
BUDGET = 300_000  # ~1 min at 5k env steps/s; the main job trains 3M


@pytest.mark.slow
def test_ppo_from_scratch_beats_the_sine_law_on_deploy_v1(tmp_path):
    env_id = "tether_env/Deploy-v1"
    spec = RunSpec(
        env_id=env_id,
        algo="ppo",
        timesteps=BUDGET,
        seed=11,
        out=str(tmp_path / "run"),
        progress_bar=False,
        report=False,
        verbose=0,
    )
    run_dir = train(spec)
    agent = load_agent(run_dir / "model.zip")
    assert agent.config["from_scratch"] is True
    ours = summarize(run_episodes(env_id, agent, EPISODES, TEST_SEED, trace=False)[0])
    sine = SineLawPolicy(gym.make(env_id).unwrapped)
    base = summarize(run_episodes(env_id, sine, EPISODES, TEST_SEED, trace=False)[0])
    assert ours["return_mean"] > base["return_mean"] + 100.0, (ours, base)
    assert ours["success_rate"] > base["success_rate"], (ours, base)
