import gymnasium as gym
import pytest

import tether_env

# the current version of the soft tasks, and Deploy-v0 (frozen; its results must reproduce)
SOFT_IDS = ("tether_env/Deploy-v1", "tether_env/Retrieve-v1", "tether_env/Deploy-v0")
V1_IDS = tuple(i for i in tether_env.ENV_IDS if i.endswith("-v1"))
ALL_IDS = tether_env.ENV_IDS


def steps_of(env_id: str, soft_steps: int) -> int:
    """``soft_steps`` control steps of a 1 deg task as the same stretch of true anomaly in
    ``env_id``'s own control interval (a stiff id's 0.1 deg: ten times the steps)."""
    return round(soft_steps / gym.spec(env_id).kwargs["control_interval_deg"])


@pytest.fixture
def deploy_env():
    env = gym.make("tether_env/Deploy-v1")
    yield env
    env.close()
