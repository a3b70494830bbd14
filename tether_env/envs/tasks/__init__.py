"""Task versions: one module per version (reward, termination, extra observations, default
weights and their guarantees), compiled through one dispatch on the weights row's version.

* :mod:`.v0` - frozen: per-step slack and ripple penalties, the length error at the end.
* :mod:`.v1` - frozen: bounded terms, a telescoping length term, the first slack substep ends the
  episode, breathing-mode observations.
* :mod:`.v2` - the newest: v1's bounded terms, a graded slack duration and depth signal over whole
  slack events (the episode runs on), and the length term as potential-based shaping that a
  failure gives back.

Dynamics, scenarios, action and success are the same in every version. Each module pins every
value its ids read (``TASK_CONSTANTS``, the task constants; ``DEFAULT_WEIGHTS``, every weight),
so no class default of ``TaskConfig`` or ``RewardWeights`` reaches a released version
(``TaskConfig.for_version``; the golden records in ``tests/envs/test_golden.py`` check it).
"""

from __future__ import annotations

from types import ModuleType

from numba import njit

from . import v0, v1, v2
from .common import N_BREATHING, breathing_phase_plane, length_potential
from .weights import N_WEIGHTS, WEIGHT_COL, WEIGHTS, RewardWeights, weights_row

TASKS: tuple[ModuleType, ...] = (v0, v1, v2)  # index = version
TASK_VERSIONS = tuple(module.VERSION for module in TASKS)
NEWEST_VERSION = TASK_VERSIONS[-1]
# Read by the compiled dispatch (a tuple of bools indexed by version): each module's own flag.
_ENDS_AT_SLACK = tuple(bool(module.ENDS_AT_SLACK) for module in TASKS)

__all__ = [
    "N_WEIGHTS",
    "NEWEST_VERSION",
    "TASKS",
    "TASK_VERSIONS",
    "WEIGHTS",
    "RewardWeights",
    "W",
    "ends_at_slack",
    "observe_extra",
    "observation_fields",
    "potential",
    "reward_parts",
    "task_module",
    "task_weights_row",
]


def task_module(version: int) -> ModuleType:
    """The module of task ``version``; raises ``ValueError`` naming the valid versions."""
    if version not in TASK_VERSIONS:
        raise ValueError(f"version must be one of {TASK_VERSIONS}, got {version!r}")
    return TASKS[int(version)]


def task_weights_row(version: int, weights: RewardWeights, control_interval_deg: float):
    """The compiled weights row of a task (:data:`WEIGHTS`)."""
    return weights_row(version, weights, task_module(version).PER_STEP, control_interval_deg)


def observation_fields(version: int) -> tuple[tuple[str, int], ...]:
    """The fields task ``version`` appends after the previous action."""
    return task_module(version).OBS_FIELDS


# --- compiled dispatch -------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always")
def ends_at_slack(wts) -> bool:
    """Whether the first slack substep ends the episode (the version's ``ENDS_AT_SLACK``)."""
    return _ENDS_AT_SLACK[int(wts[WEIGHT_COL.version])]


@njit(cache=True, error_model="numpy")
def potential(wts, prm, ctrl):
    """The length potential L of the row's version now (0 for v0, which has none)."""
    if int(wts[WEIGHT_COL.version]) == 0:
        return 0.0
    return length_potential(wts, prm, ctrl)


@njit(cache=True, error_model="numpy")
def reward_parts(
    wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
):
    """This step's signed reward terms into ``parts`` (their sum is the reward)."""
    parts[:] = 0.0
    version = int(wts[WEIGHT_COL.version])
    if version == 0:
        v0.reward_parts(
            wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
        )
    elif version == 1:
        v1.reward_parts(
            wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
        )
    else:
        v2.reward_parts(
            wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
        )


@njit(cache=True, error_model="numpy")
def observe_extra(wts, pos, vel, theta, prm, work, obs, after):
    """The version's fields in ``obs``, before the ``after`` entries of the manoeuvre at the end:
    the breathing-mode phase plane in v1 (its rate in the frozen d/d theta form) and v2 (per
    time), none in v0. Not yet saturated."""
    version = int(wts[WEIGHT_COL.version])
    if version >= 1:
        base = obs.shape[0] - after - N_BREATHING
        breathing_phase_plane(pos, vel, theta, prm, work, obs, base, version >= 2)
