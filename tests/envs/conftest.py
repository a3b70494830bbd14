import gymnasium as gym
import pytest

import tether_env

SOFT_IDS = ("tether_env/Deploy-v0", "tether_env/Retrieve-v0")
ALL_IDS = tether_env.ENV_IDS


@pytest.fixture
def deploy_env():
    env = gym.make("tether_env/Deploy-v0")
    yield env
    env.close()
