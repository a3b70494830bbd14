"""Controllers for the tether_env tasks: classical baselines and trained (SB3) agents."""

from .baselines import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy

__all__ = ["ShapingDamperPolicy", "SineLawPolicy", "SmoothShapingPolicy"]
