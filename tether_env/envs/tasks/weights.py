"""Reward weights of the task versions: the user-facing dataclass and the packed row the compiled
reward reads (one row per episode, beside the physics row ``prm``, never inside it)."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ... import _validation as check
from ...physics.layout import Layout


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms; each task version gives them their meaning and its defaults
    (``RewardWeights.for_version(v)``; see the env docstring's Rewards section).

    Per-step weights are per degree of true anomaly (scaled by the control interval in the row),
    so an episode's return does not depend on the control interval.
    """

    slack: float = 1.0
    ripple: float = 0.05
    tracking: float = 0.02
    effort: float = 0.01
    final_length: float = 300.0
    collapse: float = 100.0
    success: float = 50.0
    alive: float = 0.0
    ripple_cap: float = 1.0
    saturation: float = 0.0
    tolerance: float = 0.0
    slack_depth: float = 0.0
    slack_depth_scale: float = 1.0
    first_slack: float = 0.0
    # The discount of potential-based shaping, F = shaping_gamma Phi' - Phi (task version 2 only;
    # None: F = Phi' - Phi, the shipped v2). Not a weight: it is not scaled per step.
    shaping_gamma: float | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "shaping_gamma":
                continue
            value = check.finite_float(f"reward.{f.name}", getattr(self, f.name))
            if value < 0:
                raise ValueError(f"reward.{f.name} must be >= 0, got {value!r}")
        check.positive_float("reward.ripple_cap", self.ripple_cap)
        check.positive_float("reward.slack_depth_scale", self.slack_depth_scale)
        if self.shaping_gamma is not None:
            gamma = self.shaping_gamma
            value = (
                None
                if isinstance(gamma, bool)
                else check.finite_float("reward.shaping_gamma", gamma)
            )
            if value is None or not 0.0 < value <= 1.0:
                raise ValueError(
                    f"reward.shaping_gamma must lie in (0, 1] (the learner's discount) or be "
                    f"None, got {gamma!r}"
                )
            object.__setattr__(self, "shaping_gamma", value)

    @classmethod
    def for_version(cls, version: int, **overrides: float) -> RewardWeights:
        """The weights of task ``version`` (its module's ``DEFAULT_WEIGHTS``, which name every
        field, so no class default is read) with ``overrides`` applied."""
        from . import task_module  # the version modules import this one

        unknown = sorted(set(overrides) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(
                f"unknown reward weight(s) {unknown}; valid weights are "
                f"{[f.name for f in fields(cls)]}"
            )
        return cls(**{**task_module(version).DEFAULT_WEIGHTS, **overrides})


def refuse_shaping_gamma(weights: RewardWeights, version: int) -> None:
    """``ValueError`` when ``shaping_gamma`` is set for a version without potential shaping."""
    if weights.shaping_gamma is not None:
        raise ValueError(
            f"reward.shaping_gamma must be None in task version {version} (only version 2 has "
            f"potential-based shaping), got {weights.shaping_gamma!r}"
        )


WEIGHT_NAMES = tuple(f.name for f in fields(RewardWeights))
# The compiled row: the task version first, then every weight (per-step ones already scaled).
WEIGHTS = Layout("Weights", [("version", 1), *((name, 1) for name in WEIGHT_NAMES)])
WEIGHT_COL = WEIGHTS.index
N_WEIGHTS = WEIGHTS.size
# Per-step weights are per degree of true anomaly at this control interval.
REWARD_REFERENCE_INTERVAL_DEG = 1.0


def weights_row(
    version: int, weights: RewardWeights, per_step: tuple[str, ...], control_interval_deg: float
) -> np.ndarray:
    """The ``WEIGHTS`` row of a task: the weights named in ``per_step`` are multiplied by the
    control interval / 1 deg (they are rates per degree), the others are per event."""
    scale = control_interval_deg / REWARD_REFERENCE_INTERVAL_DEG
    row = np.zeros(N_WEIGHTS)
    row[WEIGHT_COL.version] = version
    for name in WEIGHT_NAMES:
        value = getattr(weights, name)
        if value is None:  # shaping_gamma None: F = 1.0 Phi' - Phi, which is Phi' - Phi exactly
            value = 1.0
        row[WEIGHTS[name]] = value * scale if name in per_step else value
    return row
