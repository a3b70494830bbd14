"""Native vector env: all sub-envs advance in one compiled, parallel call (numba ``prange``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..physics import FormationParams, FormationState
from . import core
from .batch import EpisodeBatch
from .config import sample_scenario
from .formation_env import (
    TetherFormationEnv,
    action_space,
    formation_state,
    make_task,
    observation_space,
    validate_action,
)

_MODE_NAMES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP}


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


class TetherFormationVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`TetherFormationEnv` stepped together.

    Sub-env i owns its own ``np_random``; ``reset(seed=s)`` seeds it with ``s + i``, so sub-env i
    reproduces a single env reset with seed ``s + i`` step for step. Autoreset follows Gymnasium's
    ``NEXT_STEP`` mode by default (the step after an episode ends returns the new episode's first
    observation, reward 0 and the action is ignored); ``autoreset_mode="same_step"`` resets at once
    and puts ``final_obs``/``final_info`` in the info (used by the SB3 adapter).
    Infos are dicts of arrays with ``_key`` masks. Episode-end keys are those of the single env.
    """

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
        self.task = make_task(kwargs)
        mode = _autoreset_mode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(
                f"autoreset_mode must be next_step or same_step, got {autoreset_mode!r}"
            )
        self.autoreset_mode = mode
        self.metadata = {**TetherFormationEnv.metadata, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.parallel = bool(parallel)
        self.single_observation_space = observation_space(self.task)
        self.single_action_space = action_space(self.task)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._batch = EpisodeBatch.allocate(self.num_envs, self.task)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._ended = np.zeros(self.num_envs, dtype=np.bool_)
        self._active = np.ones(self.num_envs, dtype=np.bool_)
        self._options: dict | None = None

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        if seed is not None:
            seeds = (
                [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
            )
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list must have {self.num_envs} entries, got {len(seeds)}")
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self._options = options
        for i in range(self.num_envs):
            self._reset_row(i)
        self._ended[:] = False
        return self._obs(), {}

    def _reset_row(self, i: int) -> None:
        self._batch.reset_row(
            i, sample_scenario(self._rngs[i], self.task, self._options), self.task
        )

    def step(self, actions):
        acts = validate_action(actions, self.task.action_dim, self.num_envs)
        restart = self._ended.copy()
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            for i in np.flatnonzero(restart):
                self._reset_row(i)
        np.logical_not(restart, out=self._active)
        self._batch.step(acts, self._active, self.parallel)
        codes = self._batch.codes
        terminated = (codes != core.END_NONE) & self._active
        rewards = np.where(self._active, self._batch.parts.sum(axis=1), 0.0)
        infos = self._step_infos()
        ended = np.flatnonzero(terminated)
        if ended.size:
            self._add_episode_infos(infos, ended)
        obs = self._obs()
        self._ended = terminated.copy()
        if self.autoreset_mode is AutoresetMode.SAME_STEP and ended.size:
            final_obs = obs.copy()
            for i in ended:
                self._reset_row(i)
            infos["final_obs"] = final_obs
            infos["_final_obs"] = terminated.copy()
            self._ended[:] = False
            obs = self._obs()
        return obs, rewards, terminated, np.zeros(self.num_envs, dtype=np.bool_), infos

    def _step_infos(self) -> dict:
        batch, active = self._batch, self._active
        evals = np.maximum(batch.istats[:, core.S.evals], 1.0)
        slack = batch.istats[:, core.S.slack_evals] / evals
        infos: dict[str, Any] = {
            "cost": (slack > 0).astype(np.float64),
            "slack_fraction_step": slack,
        }
        parts = batch.parts.T.copy()  # one copy, then row views per reward term
        for k, name in enumerate(core.REWARD_NAMES):
            infos[f"reward_{name}"] = parts[k]
        mask = active.copy()  # the per-step keys share one (read-only) mask
        mask.flags.writeable = False
        for key in list(infos):
            infos[f"_{key}"] = mask
        return infos

    def _add_episode_infos(self, infos: dict, ended: np.ndarray) -> None:
        metrics = {i: self._batch.episode_metrics(i) for i in ended}
        for key in metrics[ended[0]]:
            sample = metrics[ended[0]][key]
            if isinstance(sample, np.ndarray):
                arr = np.zeros((self.num_envs, *sample.shape))
            elif isinstance(sample, str):
                arr = np.full(self.num_envs, "", dtype=object)
            else:
                arr = np.zeros(self.num_envs, dtype=type(sample))
            mask = np.zeros(self.num_envs, dtype=np.bool_)
            for i in ended:
                arr[i] = metrics[i][key]
                mask[i] = True
            infos[key] = arr
            infos[f"_{key}"] = mask
        if self.autoreset_mode is AutoresetMode.SAME_STEP:
            final = np.full(self.num_envs, None, dtype=object)
            for i in ended:
                final[i] = {
                    **metrics[i],
                    **{k: infos[k][i] for k in ("cost", "slack_fraction_step")},
                }
            infos["final_info"] = final
            infos["_final_info"] = np.isin(np.arange(self.num_envs), ended)

    def _obs(self) -> np.ndarray:
        return self._batch.obs.astype(np.float32)

    def formation_state(self, i: int) -> tuple[FormationParams, FormationState]:
        """(params, state) of sub-env ``i`` now, read-only (``formation_env.formation_state``)."""
        if not 0 <= int(i) < self.num_envs:
            raise ValueError(f"i must lie in [0, {self.num_envs}), got {i!r}")
        return formation_state(self._batch, int(i))

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import render_frame

        return tuple(render_frame(self._batch, i) for i in range(self.num_envs))
