"""Gymnasium environments (registered on ``import tether_env`` in the ``tether_env`` namespace)."""

from .config import RewardWeights, Scenario, TaskConfig
from .formation_env import TetherFormationEnv

__all__ = ["RewardWeights", "Scenario", "TaskConfig", "TetherFormationEnv"]
