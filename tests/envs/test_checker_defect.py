"""Gymnasium's passive env checker and a refused first reset (docs/upstream_gymnasium_checker.md):
the defect is Gymnasium's (a 10-line env shows it), and this project's ids are registered without
the checker, so their users never meet it."""

from __future__ import annotations

import contextlib

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import PassiveEnvChecker
from packaging.version import Version

import tether_env

# Measured 2026-12-20 with the 10-line env below: 1.1.0 to 1.3.0 step fine, 1.4.0 breaks.
HAS_DEFECT = Version(gym.__version__) >= Version("1.4.0")


def checker_defect():
    """Where the defect exists (Gymnasium 1.4.0 on), the step after a refused first reset
    raises Gymnasium's TypeError; before it, the same calls work."""
    if HAS_DEFECT:
        return pytest.raises(TypeError, match="cannot unpack non-iterable NoneType")
    return contextlib.nullcontext()


class Refuses(gym.Env):
    """The smallest env that refuses a reset option by name."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"unknown reset option(s) {sorted(options)}")
        return np.zeros(1, np.float32), {}

    def step(self, action):
        return np.zeros(1, np.float32), 0.0, False, False, {}


def refused_reset_then_step(env) -> None:
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"typo": 1})
    env.reset(seed=0)
    env.step(env.action_space.sample())


def test_gymnasium_passive_checker_breaks_after_a_refused_first_reset():
    """The upstream defect, reproduced. When this test fails, Gymnasium has fixed it: turn the
    checker back on in tether_env/_registration.py (DISABLE_ENV_CHECKER) and say so in
    docs/troubleshooting.md."""
    if "Refuses-v0" not in gym.registry:
        gym.register("Refuses-v0", entry_point=Refuses)
    env = gym.make("Refuses-v0")
    with checker_defect():
        refused_reset_then_step(env)
    # without the checker the same calls are fine: the env is not at fault
    refused_reset_then_step(gym.make("Refuses-v0", disable_env_checker=True))


@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v2", "tether_env/Retrieve-v1"])
def test_our_ids_step_after_a_refused_first_reset(env_id):
    env = gym.make(env_id)
    assert not any(isinstance(w, PassiveEnvChecker) for w in _stack(env))
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['typo'\]"):
        env.reset(options={"typo": 1})
    env.reset(seed=0)
    obs, reward, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_the_checker_is_one_argument_away():
    """A user who wants the checker gets it back with disable_env_checker=False (and, until
    Gymnasium's fix, its defect with it)."""
    env = gym.make(tether_env.DEFAULT_ENV_ID, disable_env_checker=False)
    assert any(isinstance(w, PassiveEnvChecker) for w in _stack(env))
    with checker_defect():
        refused_reset_then_step(env)


def _stack(env) -> list:
    layers = [env]
    while hasattr(layers[-1], "env"):
        layers.append(layers[-1].env)
    return layers
