"""No path builds a task or its weights blind to the task version: a ``RewardWeights`` leaves the
weights it does not set to the version (as ``TaskConfig`` leaves its fields), and
``TaskConfig.with_version`` moves a task to another version where ``dataclasses.replace`` would
keep the old version's values under the new number."""

from __future__ import annotations

from dataclasses import fields, replace

import gymnasium as gym
import numpy as np
import pytest

from tether_env.envs import RewardWeights, TaskConfig
from tether_env.envs.tasks import NEWEST_VERSION, TASK_VERSIONS, task_weights_row

VERSIONS = list(TASK_VERSIONS)


def test_a_bare_reward_weights_is_no_versions_weights():
    bare = RewardWeights()
    assert bare.given() == {} and not bare.is_complete()
    assert all(bare != RewardWeights.for_version(v) for v in VERSIONS)
    with pytest.raises(ValueError, match=r"left to the task version.*RewardWeights.for_version"):
        task_weights_row(0, bare, 1.0)
    assert all(RewardWeights.for_version(v).is_complete() for v in VERSIONS)
    with pytest.raises(ValueError, match=r"reward.slack must be >= 0"):
        RewardWeights(slack=-1.0)  # a weight it sets is still checked


@pytest.mark.parametrize("version", VERSIONS)
def test_the_weights_a_task_is_given_are_filled_from_its_version(version):
    assert TaskConfig(version=version, reward=RewardWeights()) == TaskConfig(version=version)
    partial = TaskConfig(version=version, reward=RewardWeights(effort=0.015)).reward
    assert partial == RewardWeights.for_version(version, effort=0.015)
    assert partial == TaskConfig(version=version, reward={"effort": 0.015}).reward
    full = RewardWeights.for_version(version, ripple=0.06)  # every weight set: taken as given
    assert TaskConfig(version=version, reward=full).reward == full


def test_an_env_given_partial_weights_rewards_as_its_dict():
    a = gym.make("tether_env/Deploy-v2", reward=RewardWeights(effort=0.015)).unwrapped
    b = gym.make("tether_env/Deploy-v2", reward={"effort": 0.015}).unwrapped
    assert a.task == b.task
    rewards = []
    for env in (a, b):
        env.reset(seed=5)
        rewards.append([env.step(np.zeros(env.action_space.shape))[1] for _ in range(20)])
    np.testing.assert_array_equal(*rewards)


@pytest.mark.parametrize("version", VERSIONS)
def test_with_version_is_the_new_versions_task_with_the_changes_carried(version):
    assert TaskConfig().with_version(version) == TaskConfig.for_version(version)
    assert TaskConfig.for_version(version).with_version(version) == TaskConfig(version=version)
    changed = TaskConfig(damping=0.25, reward={"effort": 0.015}).with_version(version)
    assert changed == TaskConfig.for_version(version, damping=0.25, reward={"effort": 0.015})
    back = changed.with_version(NEWEST_VERSION)
    assert back == TaskConfig(damping=0.25, reward={"effort": 0.015})


def test_replace_keeps_the_old_versions_values_and_with_version_does_not():
    """The trap ``with_version`` avoids: ``replace`` passes every field, so v2's values stay
    (v2's 0.8 rad step, not v0's 0.5) under the number 0."""
    v2 = TaskConfig()
    kept = replace(v2, version=0, reward=RewardWeights.for_version(0))
    assert kept.version == 0 and kept.phase_per_step_rad == v2.phase_per_step_rad == 0.8
    moved = v2.with_version(0)
    assert moved == TaskConfig(version=0) and moved.phase_per_step_rad == 0.5
    assert moved.reward == RewardWeights.for_version(0)
    names = {f.name for f in fields(TaskConfig)} - {"version", "reward"}
    assert {n for n in names if getattr(kept, n) != getattr(moved, n)}  # replace is not it
