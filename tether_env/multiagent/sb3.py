"""Stable-Baselines3 ``VecEnv`` of agent rows over a ``VecEnv`` of formations (shared parameters).

:class:`SharedParameterSB3VecEnv` turns any SB3 ``VecEnv`` of formations with the single env's
spaces (:class:`tether_env.envs.sb3.TetherSB3VecEnv`, or that under wrappers such as
``VecMonitor``) into ``3 n`` agent rows, in the row order and with the agent-id feature of
:func:`tether_env.multiagent.satellites.agent_rows`: one SB3 policy trained on it is a
decentralised policy with parameter sharing. Rewards, dones and infos are the formation's for
each of its rows (``terminal_observation`` the row's own; reset infos those of the innermost
formations env); seeds and ``set_options`` apply to
formations, attributes and methods to the formations of the rows named.

Needs the ``train`` extra; nothing in ``tether_env`` imports this module.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    raise ImportError(
        "tether_env.multiagent.sb3 needs stable-baselines3: pip install -e '.[train]'"
    ) from exc

from .._registration import DEFAULT_ENV_ID
from ..envs import core
from ..envs.sb3 import TetherSB3VecEnv
from . import satellites

N = satellites.N_AGENTS


class SharedParameterSB3VecEnv(VecEnv):
    """``3 n`` agent rows over ``formations``, an SB3 VecEnv of ``n`` formations.

    ``task`` is the formations' :class:`~tether_env.envs.TaskConfig` (read once: it fixes the
    observation columns and action entries, which a curriculum's task changes leave alone).
    """

    def __init__(self, formations: VecEnv, task) -> None:
        self.formations = formations
        self.task = task
        self.num_formations = formations.num_envs
        obs_space = spaces.Box(
            -core.OBS_LIMIT, core.OBS_LIMIT, (satellites.agent_row_size(task),), np.float32
        )
        act_space = spaces.Box(-1.0, 1.0, (satellites.local_action_dim(task),), np.float32)
        super().__init__(N * self.num_formations, obs_space, act_space)

    @classmethod
    def make(
        cls, env_id: str = DEFAULT_ENV_ID, num_formations: int = 8, **kwargs: Any
    ) -> SharedParameterSB3VecEnv:
        """Agent rows over ``TetherSB3VecEnv(env_id, num_formations, **kwargs)``."""
        venv = TetherSB3VecEnv(env_id, num_envs=num_formations, **kwargs)
        return cls(venv, venv.task)

    def reset(self) -> np.ndarray:
        obs = self.formations.reset()
        self.reset_infos = self._repeat_infos(self.formations.unwrapped.reset_infos)
        return self._rows(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self.formations.step_async(satellites.joint_actions_of_rows(actions, self.task))

    def step_wait(self):
        obs, rewards, dones, infos = self.formations.step_wait()
        if dones.any():  # the reset infos change with the autoresets only
            self.reset_infos = self._repeat_infos(self.formations.unwrapped.reset_infos)
        return (
            self._rows(obs),
            rewards.repeat(N),
            dones.repeat(N),
            self._repeat_infos(infos),
        )

    def seed(self, seed: int | Sequence[int] | None = None):
        """Seeds the formations (as ``formations.seed``); their seeds, once per agent row."""
        return [s for s in self.formations.seed(seed) for _ in range(N)]

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """Reset options of the formations (one dict for all, or one per formation)."""
        self.formations.set_options(options)

    def close(self) -> None:
        self.formations.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return self._per_row(self.formations.get_attr, indices, attr_name)

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        self.formations.set_attr(attr_name, value, self._formations_of(indices))

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
        return self._per_row(self.formations.env_method, indices, method_name, *args, **kwargs)

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return self._per_row(self.formations.env_is_wrapped, indices, wrapper_class)

    def get_images(self) -> Sequence[np.ndarray | None]:
        """One frame per formation."""
        return self.formations.get_images()

    # -- helpers ---------------------------------------------------------------------------------
    def _rows(self, obs: np.ndarray) -> np.ndarray:
        return satellites.agent_rows(obs, self.task)

    def _formations_of(self, indices) -> list[int] | None:
        if indices is None:
            return None
        return sorted({i // N for i in self._get_indices(indices)})

    def _per_row(self, call, indices, *args, **kwargs) -> list[Any]:
        """``call`` on the formations of the rows of ``indices``; its result for each row."""
        rows = list(self._get_indices(indices))
        formations = self._formations_of(indices)
        results = call(*args, indices=formations, **kwargs)
        by_formation = dict(zip(formations or range(self.num_formations), results, strict=True))
        return [by_formation[i // N] for i in rows]

    def _repeat_infos(self, infos: list[dict]) -> list[dict]:
        out = []
        for info in infos:
            terminal = info.get("terminal_observation")
            rows = None if terminal is None else self._rows(np.asarray(terminal)[None])
            for i in range(N):
                row_info = dict(info)
                if rows is not None:
                    row_info["terminal_observation"] = rows[i]
                out.append(row_info)
        return out
