"""What the single and the vector env share: spaces, argument checks and the formation state.

:class:`~tether_env.envs.formation_env.TetherFormationEnv` and
:class:`~tether_env.envs.vector_env.TetherFormationVectorEnv` build their spaces, validate their
arguments (task kwargs, actions, render mode, seeds) and read a row's physics ``(params, state)``
through these functions, so the two envs cannot differ in them.
"""

from __future__ import annotations

import numbers
from dataclasses import fields
from typing import Any

import numpy as np
from gymnasium import spaces

from ..physics import FormationParams, FormationState
from . import core, reset
from .batch import EpisodeBatch
from .config import TaskConfig
from .tasks import NEWEST_VERSION

RENDER_MODES = (None, "rgb_array")


def observation_space(task: TaskConfig) -> spaces.Box:
    """The normalised float32 observation space of ``task`` (entries saturate at +-OBS_LIMIT)."""
    n = core.obs_size(task.action_dim, task.version, task.family)
    return spaces.Box(-core.OBS_LIMIT, core.OBS_LIMIT, (n,), np.float32)


def action_space(task: TaskConfig) -> spaces.Box:
    return spaces.Box(-1.0, 1.0, (task.action_dim,), np.float32)


def make_task(kwargs: dict[str, Any]) -> TaskConfig:
    """Build a TaskConfig from env kwargs; ``reward`` may be a dict of weights."""
    valid = {f.name for f in fields(TaskConfig)}
    unknown = sorted(set(kwargs) - valid)
    if unknown:
        raise TypeError(f"unknown env argument(s) {unknown}; valid arguments are {sorted(valid)}")
    # every value not given comes from the version's module (released versions are frozen there),
    # none from the class defaults; a ``reward`` dict is merged over the version's weights
    kwargs = dict(kwargs)
    return TaskConfig.for_version(kwargs.pop("version", NEWEST_VERSION), **kwargs)


def validate_action(action, dim: int, batch: int | None = None) -> np.ndarray:
    """float64 action array, clipped to [-1, 1]; non-finite or mis-shaped actions raise."""
    arr = np.asarray(action, dtype=np.float64)
    shape = (dim,) if batch is None else (batch, dim)
    if arr.shape != shape:
        raise ValueError(f"action must have shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"action must be finite, got {action!r}")
    clipped = np.maximum(arr, -1.0)  # np.clip, without its Python wrapper (a new array)
    return np.minimum(clipped, 1.0, out=clipped)


def check_render_mode(render_mode: str | None) -> str | None:
    """``render_mode`` if it is one of :data:`RENDER_MODES`; ``ValueError`` naming it if not."""
    if render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
    return render_mode


def as_seed(seed: numbers.Integral | None, name: str = "seed") -> int | None:
    """``seed`` as a Python int (any integer type, e.g. ``np.int64``) or None; ``TypeError``
    naming ``name`` for anything else (Gymnasium's seeding takes Python ints only)."""
    if seed is None:
        return None
    if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
        return int(seed)
    raise TypeError(f"{name} must be an integer or None, got {seed!r}")


def _get_task(env) -> TaskConfig:
    return env._task


def _set_task(env, task: TaskConfig) -> None:
    if hasattr(env, "_batch"):  # validates (type, spaces) before anything changes
        reset.use_task(env._batch, task)
    env._task = task


# The ``task`` attribute of an env that holds an ``EpisodeBatch`` in ``_batch`` (single env; the
# vector env can take the same line).
TASK_PROPERTY = property(
    _get_task,
    _set_task,
    doc="""The env's :class:`TaskConfig`. Assigning one (a scenario curriculum does, between
    resets) applies everything it determines (scenario draws, row constants, reward weights, the
    ripple history's length) from each row's next reset on; a task that would change the
    observation or action space raises ``ValueError`` at once (``reset.use_task``).""",
)


def formation_state(batch: EpisodeBatch, i: int) -> tuple[FormationParams, FormationState]:
    """(params, state) of row ``i``: copies, so the caller cannot change the episode.

    ``params`` are the episode's physical parameters (masses, C, e, damping) and ``state`` the
    satellites' inertial positions [m] and velocities [m Omega], true anomaly, time and the
    unstretched lengths now (reel law plus offset) [m]; ``physics.simulate(params, state, ...)``
    continues the free motion from here and ``physics.paper_coordinates`` gives r, beta, eta.
    Call it after ``reset``; a state that went non-finite raises ``ValueError``.
    """
    prm = batch.prm[i]
    lengths, rates = np.empty(3), np.empty(3)
    core.unstretched_lengths(prm, batch.ctrl[i], batch.theta[i], lengths, rates)
    params = FormationParams(
        mass_ratios=tuple(prm[core.PRM["mu"]]),
        stiffness_m=float(prm[core.PRM_COL.c]),
        eccentricity=float(prm[core.PRM_COL.e]),
        damping=float(prm[core.PRM_COL.damping]),
    )
    state = FormationState(
        batch.pos[i].copy(),
        batch.vel[i].copy(),
        float(batch.theta[i]),
        float(batch.time[i]),
        lengths,
    )
    return params, state
