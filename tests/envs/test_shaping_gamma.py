"""Gamma-aware potential shaping in task version 2 (``reward.shaping_gamma``).

As shipped the v2 length term is F_k = Phi_k+1 - Phi_k, whose sum telescopes undiscounted only;
with ``shaping_gamma`` = g it is g Phi_k+1 - Phi_k, for which Ng et al.'s discounted identity
sum_k g^k F_k = g^K Phi_K - Phi_0 holds on every rollout (the oracle here), Phi_K = 0 at a failure
terminal. The default (None) is today's v2 bit for bit (also the golden records).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from tether_env.envs import RewardWeights, TaskConfig
from tether_env.envs.tasks.common import length_potential

DEPLOY = "tether_env/Deploy-v2"


def _rollout(gamma, steps: int, push: bool):
    """Length-term rewards F_k and the potential Phi_K = -L after the last step (0 at a failure
    terminal). ``push``: +1 from the start (the formation collapses); else a seeded offset ramp
    with noise (offsets made and unmade, to the step limit)."""
    env = gym.make(DEPLOY, reward={"shaping_gamma": gamma}).unwrapped
    env.reset(seed=3)  # pushed, this scenario collapses at step 503
    rng = np.random.default_rng(3)
    shaping, rewards = [], []
    for k in range(steps):
        action = np.ones(3) if push else np.clip(np.sin(k / 40.0) + rng.normal(0, 0.3, 3), -1, 1)
        _, reward, terminated, _, info = env.step(action)
        shaping.append(info["reward_final_length"])
        rewards.append(reward)
        if terminated:
            failed = info["termination_reason"] not in ("horizon", "")
            break
    else:
        failed = False
    batch = env._batch
    phi_end = 0.0 if failed else -length_potential(batch.wts[0], batch.prm[0], batch.ctrl[0])
    return np.array(shaping), phi_end, failed, np.array(rewards)


@pytest.mark.parametrize("gamma", [0.9, 0.995])
@pytest.mark.parametrize("push", [False, True])
def test_discounted_shaping_telescopes(gamma, push):
    shaping, phi_end, failed, _ = _rollout(gamma, 1200, push)
    assert failed == push  # the pushed rollout ends at a failure terminal (Phi = 0 there)
    assert np.abs(shaping).max() > 1.0  # the offset moved the potential
    k = np.arange(shaping.size)
    phi_0 = 0.0  # no offset at the start
    discounted = np.sum(gamma**k * shaping)
    assert discounted == pytest.approx(gamma**shaping.size * phi_end - phi_0, rel=1e-9, abs=1e-9)
    if not push:  # and the undiscounted sum is not the potential difference: the option acts
        assert abs(np.sum(shaping) - (phi_end - phi_0)) > 1e-3


def test_default_is_the_shipped_shaping_bit_for_bit():
    """None and 1.0 give the same rollout bit for bit (1.0 Phi' is Phi' exactly), and the shipped
    v2 telescopes undiscounted: sum F_k = Phi_K - Phi_0."""
    none, phi_none, _, r_none = _rollout(None, 600, False)
    one, phi_one, _, r_one = _rollout(1.0, 600, False)
    np.testing.assert_array_equal(r_none, r_one)
    np.testing.assert_array_equal(none, one)
    assert np.sum(none) == pytest.approx(phi_none, rel=1e-9)
    assert TaskConfig().reward.shaping_gamma is None


@pytest.mark.parametrize("bad", [0.0, -0.5, 1.5, float("nan"), float("inf"), True, "x"])
def test_bad_gamma_is_refused_naming_it(bad):
    with pytest.raises(
        ValueError, match=r"reward.shaping_gamma must (lie in \(0, 1\]|be a finite)"
    ):
        RewardWeights(shaping_gamma=bad)
    with pytest.raises(ValueError, match=r"reward.shaping_gamma must"):
        gym.make(DEPLOY, reward={"shaping_gamma": bad})


@pytest.mark.parametrize("version", [0, 1])
def test_versions_without_potential_shaping_refuse_gamma(version):
    with pytest.raises(ValueError, match=rf"shaping_gamma must be None in task version {version}"):
        TaskConfig.for_version(version, reward={"shaping_gamma": 0.99})
