"""Native vector env: all sub-envs advance in one compiled, parallel call (numba ``prange``)."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..physics import FormationParams, FormationState
from . import core, interface
from .batch import EpisodeBatch
from .config import sample_scenario
from .formation_env import TetherFormationEnv
from .infos import (
    batched_episode_info,
    batched_last_info,
    batched_reset_info,
    batched_step_info,
)

_MODE_NAMES = {
    "next_step": AutoresetMode.NEXT_STEP,
    "same_step": AutoresetMode.SAME_STEP,
    "disabled": AutoresetMode.DISABLED,
}


def _autoreset_mode(value) -> AutoresetMode:
    if isinstance(value, AutoresetMode):
        return value
    if value in _MODE_NAMES:
        return _MODE_NAMES[value]
    try:
        return AutoresetMode(value)
    except ValueError:
        raise ValueError(
            f"autoreset_mode must be one of {sorted(_MODE_NAMES)} or an AutoresetMode, "
            f"got {value!r}"
        ) from None


def sub_env_seeds(seed, num_envs: int) -> list[int | None]:
    """One seed per sub-env, as ``SyncVectorEnv`` reads ``reset(seed=...)``: an integer (any
    integer type) gives ``seed + i``, a sequence one seed (or None) per sub-env, None all None."""
    if seed is None:
        return [None] * num_envs
    if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
        return [int(seed) + i for i in range(num_envs)]
    if not isinstance(seed, (Sequence, np.ndarray)) or isinstance(seed, str):
        raise TypeError(
            f"seed must be an integer, a sequence of {num_envs} integers or None, got {seed!r}"
        )
    if len(seed) != num_envs:
        raise ValueError(f"seed list must have {num_envs} entries, got {len(seed)}")
    return [interface.as_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]


class TetherFormationVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`TetherFormationEnv` stepped together.

    Sub-env i owns its own ``np_random``; ``reset(seed=s)`` seeds it with ``s + i`` (a list seeds
    each sub-env, None entries keep theirs), and ``reset(options=...)`` applies to that reset only,
    so sub-env i reproduces a single env reset with seed ``s + i`` (and the options, once) step for
    step, infos included. Autoreset follows Gymnasium's ``NEXT_STEP`` mode by default (the step
    after an episode ends returns the new episode's first observation and reset info, reward 0, and
    the action is ignored); ``autoreset_mode="same_step"`` resets at once, puts ``final_obs`` and
    ``final_info`` (the single env's last info) in the info and merges the reset info into it
    (used by the SB3 adapter); ``autoreset_mode="disabled"`` never resets: an ended sub-env keeps
    its last observation, and the caller starts its next episode with
    ``reset(options={"reset_mask": mask})`` before the next ``step`` (a step with an ended sub-env
    raises). Infos are those of the single env (:mod:`.infos`), batched as ``SyncVectorEnv``
    batches them: an array per key with a ``_key`` mask, built once per step for all rows.
    """

    task = interface.TASK_PROPERTY  # assigning a task validates it and applies it at each reset

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        parallel: bool = True,
        **kwargs: Any,
    ) -> None:
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.task = interface.make_task(kwargs)
        mode = _autoreset_mode(autoreset_mode)
        self.autoreset_mode = mode
        self.metadata = {**TetherFormationEnv.metadata, "autoreset_mode": mode}
        self.render_mode = interface.check_render_mode(render_mode)
        self.parallel = bool(parallel)
        self.single_observation_space = interface.observation_space(self.task)
        self.single_action_space = interface.action_space(self.task)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._batch = EpisodeBatch.allocate(self.num_envs, self.task)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._ended = np.zeros(self.num_envs, dtype=np.bool_)
        self._active = np.ones(self.num_envs, dtype=np.bool_)

    def reset(
        self,
        *,
        seed: numbers.Integral | Sequence[numbers.Integral | None] | None = None,
        options: dict | None = None,
    ):
        """Reset every sub-env, or those of ``options["reset_mask"]`` (Gymnasium's convention: a
        boolean array of shape ``(num_envs,)``; the other rows keep their episodes and seeds, the
        infos name the reset rows only). The other options apply to this reset only (autoresets
        take none)."""
        options = dict(options) if options else {}
        rows = self._reset_mask_rows(options.pop("reset_mask", None))
        seeds = sub_env_seeds(seed, self.num_envs)
        for i in rows:
            if seeds[i] is not None:  # as gym.Env.reset: no seed keeps the sub-env's generator
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        infos = self._reset_rows(rows, options)
        self._ended[rows] = False
        return self._obs(), infos

    def _reset_mask_rows(self, mask) -> list[int]:
        """The rows a reset applies to: all for None, else those where ``mask`` is True."""
        if mask is None:
            return list(range(self.num_envs))
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
            raise TypeError(
                f"options['reset_mask'] must be a numpy bool array, got {type(mask).__name__}"
                f"{'' if not isinstance(mask, np.ndarray) else ' of dtype ' + str(mask.dtype)}"
            )
        if mask.shape != (self.num_envs,):
            raise ValueError(
                f"options['reset_mask'] must have shape ({self.num_envs},), got {mask.shape}"
            )
        if not mask.any():
            raise ValueError("options['reset_mask'] must have at least one True entry")
        return np.flatnonzero(mask).tolist()

    def _reset_rows(self, rows, options: dict | None = None) -> dict[str, Any]:
        """Start a new episode in each of ``rows`` and return their batched reset infos: without
        options in one compiled pass, with options row by row in Python (reset options change
        the scenario); the same episodes either way."""
        if len(rows) == 0:
            return {}
        if options:
            for i in rows:
                scenario = sample_scenario(self._rngs[i], self.task, options)
                self._batch.reset_row(i, scenario, self.task)
        else:
            self._batch.reset_rows(np.asarray(rows, dtype=np.int64), self._rngs, self.task)
        return batched_reset_info(self._batch, rows)

    def step(self, actions):
        acts = interface.validate_action(actions, self.task.action_dim, self.num_envs)
        infos: dict[str, Any] = {}
        if self._ended.any():  # NEXT_STEP only: SAME_STEP ends none, DISABLED refuses
            restart = np.flatnonzero(self._ended).tolist()
            if self.autoreset_mode is AutoresetMode.DISABLED:
                raise RuntimeError(
                    f"sub-envs {restart} have ended and autoreset_mode is disabled: call "
                    "reset(options={'reset_mask': mask}) for them before step()"
                )
            infos = self._reset_rows(restart)
            np.logical_not(self._ended, out=self._active)
        else:
            self._active.fill(True)
        terminated, rewards = self._advance(acts)
        obs = self._obs()
        ended = np.flatnonzero(terminated).tolist()
        if self.autoreset_mode is AutoresetMode.SAME_STEP:
            # as SyncVectorEnv: an ended row's last info goes to final_info, its reset info to infos
            infos.update(batched_step_info(self._batch, self._active & ~terminated))
            if ended:
                final_obs = np.full(self.num_envs, None, dtype=object)
                for i in ended:
                    final_obs[i] = obs[i]
                infos["final_obs"], infos["_final_obs"] = final_obs, terminated.copy()
                infos["final_info"] = batched_last_info(self._batch, ended)
                infos["_final_info"] = terminated.copy()
                infos.update(self._reset_rows(ended))
                obs = self._obs()
        else:
            infos.update(batched_step_info(self._batch, self._active))
            infos.update(batched_episode_info(self._batch, ended))
            self._ended = terminated.copy()  # the caller may write to the array it gets
        return obs, rewards, terminated, np.zeros(self.num_envs, dtype=np.bool_), infos

    def _advance(self, acts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Step the active rows with validated actions; (terminated, rewards), 0 where inactive."""
        self._batch.step(acts, self._active, self.parallel)
        terminated = (self._batch.codes != core.END_NONE) & self._active
        rewards = np.where(self._active, self._batch.parts.sum(axis=1), 0.0)
        return terminated, rewards

    def step_rows(self, actions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`step` of every row without building the batched infos (the SB3 adapter reads
        them from the batch as lists, :func:`.infos.step_infos`): (obs, rewards, terminated).
        Ended rows stay as they ended, for :meth:`restart_rows`; no row may have ended before."""
        if self._ended.any():
            raise RuntimeError("step_rows: some sub-envs have ended; restart them first")
        acts = interface.validate_action(actions, self.task.action_dim, self.num_envs)
        self._active.fill(True)
        self._batch.step(acts, self._active, self.parallel)
        # every row is active: _advance's masks would change nothing
        return self._obs(), self._batch.parts.sum(axis=1), self._batch.codes != core.END_NONE

    def restart_rows(self, rows: list[int]) -> np.ndarray:
        """Start a new episode (no options) in each of ``rows``, as an autoreset does; every
        row's observation (their reset infos are ``infos.reset_info`` of the batch)."""
        self._batch.reset_rows(np.asarray(rows, dtype=np.int64), self._rngs, self.task)
        return self._obs()

    def _obs(self) -> np.ndarray:
        return self._batch.obs.astype(np.float32)

    def formation_state(self, i: int) -> tuple[FormationParams, FormationState]:
        """(params, state) of sub-env ``i`` now, read-only (``interface.formation_state``)."""
        if not 0 <= int(i) < self.num_envs:
            raise ValueError(f"i must lie in [0, {self.num_envs}), got {i!r}")
        return interface.formation_state(self._batch, int(i))

    def render(self):
        """The rgb_array frame of every sub-env (a tuple), or None without a render mode."""
        if self.render_mode != "rgb_array":
            return None
        return tuple(self.render_sub_env(i) for i in range(self.num_envs))

    def render_sub_env(self, i: int):
        """The rgb_array frame of sub-env ``i`` (as the single env's ``render``), or None without
        a render mode."""
        if not 0 <= int(i) < self.num_envs:
            raise ValueError(f"i must lie in [0, {self.num_envs}), got {i!r}")
        if self.render_mode != "rgb_array":
            return None
        from .render import render_frame

        return render_frame(self._batch, int(i))
