"""Controllers for the tether_env tasks: classical baselines and trained (SB3) agents."""

from .baselines import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from .pretrained import (
    PretrainedAgent,
    PretrainedAgentError,
    available_pretrained,
    load_agent,
    load_pretrained,
)

__all__ = [
    "PretrainedAgent",
    "PretrainedAgentError",
    "ShapingDamperPolicy",
    "SineLawPolicy",
    "SmoothShapingPolicy",
    "available_pretrained",
    "load_agent",
    "load_pretrained",
]
