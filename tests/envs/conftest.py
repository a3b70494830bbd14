import gymnasium as gym
import pytest

import tether_env

# the current version of the soft tasks, and Deploy-v0 (frozen; its results must reproduce)
SOFT_IDS = ("tether_env/Deploy-v1", "tether_env/Retrieve-v1", "tether_env/Deploy-v0")
V1_IDS = tuple(i for i in tether_env.ENV_IDS if i.endswith("-v1"))
ALL_IDS = tether_env.ENV_IDS


@pytest.fixture
def deploy_env():
    env = gym.make("tether_env/Deploy-v1")
    yield env
    env.close()
