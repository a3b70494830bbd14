"""The v1 reward's requirements: slack penalised at once, surviving never below failing, bounded
cost of exploration noise, no gain from saturating the action or parking the offset."""

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from tests.envs.test_reward import ParkOffsetPolicy, _evaluate
from tether_env.envs.config import RewardWeights, TaskConfig

V1_SOFT = ("tether_env/Deploy-v1", "tether_env/Retrieve-v1")


class ConstantPolicy:
    """Saturate every reel-rate offset at ``value``."""

    def __init__(self, value: float):
        self.value = value

    def __call__(self, env):
        return self

    def predict(self, obs):
        shape = (3,) if np.ndim(obs) == 1 else (np.shape(obs)[0], 3)
        return np.full(shape, self.value, np.float32), None


class NoisyDamper(ShapingDamperPolicy):
    """The damper plus white Gaussian action noise of std ``sigma`` (seeded)."""

    sigma = 0.3

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = super().predict(observation, state, episode_start, deterministic)
        rng = getattr(self, "_rng", None) or np.random.default_rng(0)
        self._rng = rng
        return np.clip(action + rng.normal(0.0, self.sigma, action.shape), -1, 1), state


def final_length_penalty(last_info, task):
    """L_final from the episode's final lengths, computed here from its definition."""
    lf = np.asarray(task.final_lengths_m)
    off = np.abs(last_info["final_lengths_m"] - lf)
    rel = off / np.abs(lf - np.asarray(task.initial_lengths_m))
    outside = np.minimum(1.0, off / (task.success_length_tolerance * lf))
    return task.reward.final_length * rel.mean() + task.reward.tolerance * outside.mean()


def _rollout(env_id, policy, seed, options=None, **kwargs):
    """Per-step infos and rewards of one episode; ``policy(env)`` or a predictor."""
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed, options=options)
    predictor = policy(env.unwrapped) if isinstance(policy, type) else policy
    infos, rewards = [], []
    while True:
        obs, reward, terminated, truncated, info = env.step(predictor.predict(obs)[0])
        infos.append(info)
        rewards.append(reward)
        if terminated or truncated:
            return infos, np.array(rewards), env.unwrapped.task


@pytest.mark.parametrize("env_id", V1_SOFT)
def test_the_first_slack_substep_ends_the_episode_with_the_slack_penalty(env_id):
    infos, rewards, task = _rollout(env_id, SineLawPolicy, 2_000_000)
    last = infos[-1]
    assert last["termination_reason"] == "slack" and last["cost"] == 1.0
    assert last["reward_slack"] == -task.reward.slack
    assert all(i["cost"] == 0.0 for i in infos[:-1])  # no earlier slack substep went unnoticed
    assert not last["is_success"] and last["slack_fraction"] > 0.0


@pytest.mark.parametrize("env_id", V1_SOFT)
@pytest.mark.parametrize("policy_cls", [NoisyDamper, SmoothShapingPolicy, ConstantPolicy(-1.0)])
def test_every_step_is_nonnegative_before_the_length_term(env_id, policy_cls):
    """Bounded per-step terms: noise, saturation and ripple cost at most alive per step, so a step
    survived never lowers the return (the length term aside, bounded by the next test)."""
    for seed in (2_000_001, 2_000_002):
        infos, _, task = _rollout(env_id, policy_cls, seed)
        per_step = task.control_interval_deg
        for info in infos:
            survived = info["reward_alive"] + info["reward_ripple"] + info["reward_effort"]
            survived += info["reward_saturation"]
            assert 0.0 <= survived <= task.reward.alive * per_step + 1e-12
            assert info["reward_ripple"] >= -task.reward.ripple * per_step - 1e-12


@pytest.mark.parametrize("env_id", V1_SOFT)
def test_the_length_term_telescopes_to_the_final_length_error(env_id):
    infos, _, task = _rollout(env_id, ShapingDamperPolicy, 2_000_003)
    last = infos[-1]
    assert last["termination_reason"] == "horizon"
    total = sum(i["reward_final_length"] for i in infos)
    assert total == pytest.approx(-final_length_penalty(last, task), rel=1e-9, abs=1e-12)


def test_failing_costs_more_than_any_length_error_to_come():
    """From any state, the worst a survivor can still lose on length (the offset ends at its
    limit) is less than the failure penalty: measured with the parked offset, checked by config."""
    infos, _, task = _rollout("tether_env/Deploy-v1", ParkOffsetPolicy, 2_000_004)
    worst = -min(np.cumsum([i["reward_final_length"] for i in infos]))
    bound = task.reward.final_length * task.offset_limit_fraction + task.reward.tolerance
    assert worst <= bound + 1e-9
    assert worst < task.reward.slack and worst < task.reward.collapse
    with pytest.raises(ValueError, match="reward.slack must be >="):
        TaskConfig(version=1, reward={"slack": 10.0})
    with pytest.raises(ValueError, match="reward.alive must be >="):
        TaskConfig(version=1, reward={"alive": 0.05})


@pytest.mark.parametrize("env_id", V1_SOFT)
def test_surviving_from_any_step_scores_above_failing_there(env_id):
    """Every suffix of a surviving episode's rewards beats the failure penalty paid at that step."""
    for policy_cls in (ShapingDamperPolicy, SmoothShapingPolicy):
        for seed in (2_000_005, 2_000_006, 2_000_007):
            infos, rewards, task = _rollout(env_id, policy_cls, seed)
            if infos[-1]["termination_reason"] != "horizon":
                continue
            suffix = np.cumsum(rewards[::-1])[::-1]
            assert suffix.min() > -min(task.reward.slack, task.reward.collapse)
    assert _evaluate(env_id, SineLawPolicy)[0] < _evaluate(env_id, ShapingDamperPolicy)[0]


@pytest.mark.parametrize("env_id", V1_SOFT)
@pytest.mark.parametrize("value", [-1.0, 1.0])
def test_saturating_the_action_scores_below_every_tracking_baseline(env_id, value):
    saturated, success = _evaluate(env_id, ConstantPolicy(value))
    assert success == 0.0
    for baseline in (SineLawPolicy, SmoothShapingPolicy, ShapingDamperPolicy):
        assert saturated < _evaluate(env_id, baseline)[0]


def test_v1_weights_are_the_version_defaults_and_merge_overrides():
    task = TaskConfig(version=1, reward={"success": 30.0})
    assert task.reward == RewardWeights.for_version(1, success=30.0)
    assert TaskConfig(version=0).reward == RewardWeights.for_version(0)  # v0 unchanged
