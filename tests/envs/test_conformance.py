"""Gymnasium and SB3 conformance, docstrings, spaces."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from tests.envs.conftest import ALL_IDS
from tether_env.envs import TetherFormationEnv


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id):
    sb3_check = pytest.importorskip("stable_baselines3.common.env_checker").check_env
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check(env.unwrapped, warn=True)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_make_vec_uses_the_native_vector_env(env_id):
    from tether_env.envs.vector_env import TetherFormationVectorEnv

    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, TetherFormationVectorEnv)
    obs, _ = venv.reset(seed=0)
    expected = 39 if env_id.endswith("-v1") else 33
    assert obs.shape == (3, expected) and obs.dtype == np.float32


def test_docstring_has_gymnasium_sections():
    doc = TetherFormationEnv.__doc__
    for section in (
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ):
        assert section in doc
    assert "| index |" in doc  # tables


def test_value_slope_mode_has_six_actions():
    for env_id, size in (("tether_env/Deploy-v0", 36), ("tether_env/Deploy-v1", 42)):
        env = gym.make(env_id, action_mode="value_slope")
        assert env.action_space.shape == (6,)
        obs, _ = env.reset(seed=0)
        assert obs.shape == (size,)
        obs, *_ = env.step(np.zeros(6))
        assert np.all(np.isfinite(obs))


def test_unknown_constructor_kwarg_lists_valid_ones():
    with pytest.raises(TypeError, match="valid arguments are"):
        gym.make("tether_env/Deploy-v0", stiffnes_m=1e6)
    with pytest.raises(ValueError, match="action_mode must be one of"):
        gym.make("tether_env/Deploy-v0", action_mode="ramp")
    with pytest.raises(ValueError, match="control_interval_deg must be > 0"):
        gym.make("tether_env/Deploy-v0", control_interval_deg=0.0)
