"""The agents of many formations as the rows of one Gymnasium vector env (shared parameters).

Row ``3 f + i`` is satellite i of formation f: its observation (``satellites.local_layout``)
followed by a one-hot agent id, its action the satellite's (tether i's entries of the joint
action). Underneath, one native vector env of ``num_formations`` formations advances them in its
one compiled, parallel step; this adapter only gathers observation columns and scatters actions
(``satellites.agent_rows``, ``satellites.joint_actions_of_rows``). A policy that takes every row
alike is a decentralised policy with parameter sharing (as SuperSuit's
``pettingzoo_env_to_vec_env_v1`` builds it, without the per-agent Python loop).

The reward, terminations, truncations and infos are the formation's, repeated for its three
rows (the agents share the reward and end together); ``final_obs`` holds each row's own last
observation.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .._registration import DEFAULT_ENV_ID, ENV_KWARGS
from ..envs import core
from ..envs.vector_env import TetherFormationVectorEnv
from . import satellites

N = satellites.N_AGENTS


class SharedParameterVectorEnv(VectorEnv):
    """``3 num_formations`` agent rows over ``TetherFormationVectorEnv(num_formations)``.

    Args:
        env_id: a registered id (its kwargs are the defaults of ``kwargs``).
        num_formations: formations stepped together (``num_envs`` is three times as many).
        autoreset_mode, parallel, render_mode: as the native vector env's.
        **kwargs: the env's arguments (``TaskConfig`` fields).

    ``reset(seed=s)`` seeds formation f with ``s + f`` (a list gives one seed per formation), so
    formation f reproduces the Parallel env reset with seed ``s + f``. ``options`` are the native
    vector env's; a ``reset_mask`` may name agent rows (shape ``(num_envs,)``, the three rows of a
    formation alike) or formations (shape ``(num_formations,)``).
    """

    def __init__(
        self,
        env_id: str = DEFAULT_ENV_ID,
        num_formations: int = 1,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        parallel: bool = True,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if env_id not in ENV_KWARGS:
            raise ValueError(f"unknown env id {env_id!r}; valid ids: {sorted(ENV_KWARGS)}")
        self.env_id = env_id
        self.formations = TetherFormationVectorEnv(
            num_envs=num_formations,
            render_mode=render_mode,
            autoreset_mode=autoreset_mode,
            parallel=parallel,
            **{**ENV_KWARGS[env_id], **kwargs},
        )
        self.num_formations = self.formations.num_envs
        self.num_envs = N * self.num_formations
        self.metadata = self.formations.metadata
        self.render_mode = self.formations.render_mode
        task = self.formations.task
        self.single_observation_space = spaces.Box(
            -core.OBS_LIMIT, core.OBS_LIMIT, (satellites.agent_row_size(task),), np.float32
        )
        self.single_action_space = spaces.Box(
            -1.0, 1.0, (satellites.local_action_dim(task),), np.float32
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @property
    def task(self):
        """The formations' :class:`~tether_env.envs.TaskConfig` (assignable, as the native
        vector env's: a curriculum sets it between resets)."""
        return self.formations.task

    @task.setter
    def task(self, value) -> None:
        self.formations.task = value

    def reset(
        self,
        *,
        seed: numbers.Integral | Sequence[numbers.Integral | None] | None = None,
        options: dict | None = None,
    ):
        options = dict(options) if options else {}
        if "reset_mask" in options:
            options["reset_mask"] = self._formation_mask(options["reset_mask"])
        obs, infos = self.formations.reset(seed=seed, options=options or None)
        return self._rows(obs), self._repeat(infos)

    def step(self, actions):
        joint = satellites.joint_actions_of_rows(actions, self.task)
        if joint.shape[0] != self.num_formations:
            raise ValueError(
                f"actions must have one row per agent ({self.num_envs}), got {np.shape(actions)}"
            )
        obs, rewards, terminated, truncated, infos = self.formations.step(joint)
        return (
            self._rows(obs),
            rewards.repeat(N),
            terminated.repeat(N),
            truncated.repeat(N),
            self._repeat(infos),
        )

    def render(self):
        """The formations' frames (one per formation), or None without a render mode."""
        return self.formations.render()

    def close(self, **kwargs: Any) -> None:
        self.formations.close(**kwargs)

    # -- helpers ---------------------------------------------------------------------------------
    def _rows(self, obs: np.ndarray) -> np.ndarray:
        return satellites.agent_rows(obs, self.task)

    def _formation_mask(self, mask) -> np.ndarray:
        """A formation mask from a mask over agent rows (or formations)."""
        mask = np.asarray(mask)
        if mask.shape == (self.num_envs,) and mask.dtype == np.bool_:
            per = mask.reshape(self.num_formations, N)
            if not (per == per[:, :1]).all():
                raise ValueError(
                    "options['reset_mask'] must reset the three agent rows of a formation "
                    "together (they share one episode)"
                )
            return per[:, 0].copy()
        return mask  # a formation mask, checked by the native vector env

    def _repeat(self, infos: dict) -> dict:
        """Batched formation infos as batched agent-row infos (each formation's entry, mask
        included, for its three rows; ``final_obs`` as each row's own observation)."""
        out: dict[str, Any] = {}
        for key, value in infos.items():
            if isinstance(value, dict):
                out[key] = self._repeat(value)
            elif key == "final_obs":
                out[key] = self._final_rows(value)
            else:
                out[key] = value.repeat(N, axis=0)
        return out

    def _final_rows(self, final_obs: np.ndarray) -> np.ndarray:
        rows = np.full(self.num_envs, None, dtype=object)
        for f, obs in enumerate(final_obs):
            if obs is not None:
                for i, row in enumerate(self._rows(np.asarray(obs)[None])):
                    rows[N * f + i] = row
        return rows
