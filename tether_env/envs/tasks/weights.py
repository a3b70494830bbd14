"""Reward weights of the task versions: the user-facing dataclass and the packed row the compiled
reward reads (one row per episode, beside the physics row ``prm``, never inside it)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ... import _validation as check
from ...physics.layout import Layout


class _VersionValue:
    """The default of every ``TaskConfig`` task field and ``RewardWeights`` weight: "the value of
    the task version's module"."""

    def __repr__(self) -> str:
        return "<the version's value>"


# Typed Any so that the fields keep their own annotations.
VERSION_VALUE: Any = _VersionValue()


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms; each task version gives them their meaning and its defaults
    (``RewardWeights.for_version(v)``; see the env docstring's Rewards section).

    A weight left out is "the task version's value" (:data:`VERSION_VALUE`), as in
    ``TaskConfig``: ``RewardWeights(slack=2.0)`` holds one weight, and a ``TaskConfig`` (or an
    env) given it fills the others from its own version's ``DEFAULT_WEIGHTS``, exactly as
    ``reward={"slack": 2.0}`` does. No weight lives in this class, so a bare ``RewardWeights()``
    is no version's weights: it cannot be packed into a reward row (:func:`weights_row` refuses
    it); ``RewardWeights.for_version(v)`` gives version ``v``'s, every field.

    Per-step weights are per degree of true anomaly (scaled by the control interval in the row),
    so an episode's return does not depend on the control interval.
    """

    slack: float = VERSION_VALUE
    ripple: float = VERSION_VALUE
    tracking: float = VERSION_VALUE
    effort: float = VERSION_VALUE
    final_length: float = VERSION_VALUE
    collapse: float = VERSION_VALUE
    success: float = VERSION_VALUE
    alive: float = VERSION_VALUE
    ripple_cap: float = VERSION_VALUE
    saturation: float = VERSION_VALUE
    tolerance: float = VERSION_VALUE
    slack_depth: float = VERSION_VALUE
    slack_depth_scale: float = VERSION_VALUE
    first_slack: float = VERSION_VALUE
    # The discount of potential-based shaping, F = shaping_gamma Phi' - Phi (task version 2 only;
    # None: F = Phi' - Phi, the shipped v2). Not a weight: it is not scaled per step.
    shaping_gamma: float | None = VERSION_VALUE

    def __post_init__(self) -> None:
        given = self.given()
        for name, value in given.items():
            if name == "shaping_gamma":
                continue
            value = check.finite_float(f"reward.{name}", value)
            if value < 0:
                raise ValueError(f"reward.{name} must be >= 0, got {value!r}")
        for name in ("ripple_cap", "slack_depth_scale"):
            if name in given:
                check.positive_float(f"reward.{name}", given[name])
        if given.get("shaping_gamma") is not None:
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

    def given(self) -> dict[str, Any]:
        """The weights this object sets, by name (all of them for ``for_version``'s)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        return {name: v for name, v in values.items() if v is not VERSION_VALUE}

    def is_complete(self) -> bool:
        """Whether every weight is set (a version's weights), not left to a task version."""
        return len(self.given()) == len(fields(self))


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
    if not weights.is_complete():
        missing = sorted(set(WEIGHT_NAMES) - set(weights.given()))
        raise ValueError(
            f"reward weights {missing} are left to the task version: build the weights with "
            f"RewardWeights.for_version({version}, ...) or give them to a TaskConfig, which "
            f"fills them from its version"
        )
    scale = control_interval_deg / REWARD_REFERENCE_INTERVAL_DEG
    row = np.zeros(N_WEIGHTS)
    row[WEIGHT_COL.version] = version
    for name in WEIGHT_NAMES:
        value = getattr(weights, name)
        if value is None:  # shaping_gamma None: F = 1.0 Phi' - Phi, which is Phi' - Phi exactly
            value = 1.0
        row[WEIGHTS[name]] = value * scale if name in per_step else value
    return row
