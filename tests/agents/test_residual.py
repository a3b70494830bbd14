"""Residual wrapper: a zero correction is exactly the base controller; corrections are bounded."""

from __future__ import annotations

import numpy as np
import pytest

from agents import ShapingDamperPolicy
from agents.residual import ResidualSpec, ResidualVecEnv, residual_action
from tether_env.envs.sb3 import TetherSB3VecEnv

ENV = "tether_env/Retrieve-v0"


def test_zero_correction_reproduces_the_damper_step_for_step():
    residual = ResidualVecEnv(TetherSB3VecEnv(ENV, num_envs=3, seed=11))
    reference = TetherSB3VecEnv(ENV, num_envs=3, seed=11)
    damper = ShapingDamperPolicy(reference.task)
    obs_r, obs_d = residual.reset(), reference.reset()
    for _ in range(40):
        obs_r, rew_r, _, _ = residual.step(np.zeros((3, 3), np.float32))
        obs_d, rew_d, _, _ = reference.step(damper.predict(obs_d)[0])
    np.testing.assert_array_equal(obs_r, obs_d)
    np.testing.assert_array_equal(rew_r, rew_d)


def test_correction_is_scaled_and_clipped():
    base = np.array([[0.0, 0.95, -0.5]])
    out = residual_action(base, np.array([[0.5, 1.0, -3.0]]), scale=0.1)
    np.testing.assert_allclose(out, [[0.05, 1.0, -0.6]])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"base": "pid"}, "damper"),
        ({"scale": 0.0}, "scale"),
        ({"scale": float("nan")}, "scale"),
    ],
)
def test_bad_specs_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ResidualSpec(**kwargs)
