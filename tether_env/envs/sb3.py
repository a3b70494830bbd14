"""Stable-Baselines3 ``VecEnv`` adapter over the native vector env (for training).

SB3 expects same-step autoreset with the last observation in ``info["terminal_observation"]``
and a list of per-env info dicts; this adapter provides exactly that on top of
:class:`TetherFormationVectorEnv` (``autoreset_mode="same_step"``), keeping the single compiled,
parallel step.

This is the one module of ``tether_env`` that imports Stable-Baselines3 (and with it torch): it
is never imported by ``import tether_env``, ``tether_env.envs`` or ``gym.make`` (tested), only by
code that asks for it, which needs the ``train`` extra (``pip install -e ".[train]"``).

The native vector env steps every formation in one call, so an attribute or a method is shared by
all of them: ``set_attr`` and ``env_method`` act once on the whole vector env and accept only
``indices`` that name every env (None, or all of them).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    raise ImportError(
        "tether_env.envs.sb3 needs stable-baselines3: pip install -e '.[train]'"
    ) from exc

from .._registration import ENV_KWARGS
from .infos import row_info
from .vector_env import TetherFormationVectorEnv


class TetherSB3VecEnv(VecEnv):
    """SB3 VecEnv running ``num_envs`` formations in one numba call per step."""

    def __init__(
        self, env_id: str | None = None, num_envs: int = 8, seed: int | None = None, **kwargs: Any
    ) -> None:
        if env_id is not None:
            if env_id not in ENV_KWARGS:
                raise ValueError(f"unknown env id {env_id!r}; valid ids: {sorted(ENV_KWARGS)}")
            kwargs = {**ENV_KWARGS[env_id], **kwargs}
        self.venv = TetherFormationVectorEnv(
            num_envs=num_envs, autoreset_mode="same_step", **kwargs
        )
        self.env_id = env_id
        self.render_mode = None
        super().__init__(
            num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        if seed is not None:
            self.seed(seed)
        self._actions: np.ndarray | None = None

    @property
    def task(self):
        return self.venv.task

    def reset(self) -> np.ndarray:
        seed = self._seeds if self._seeds and self._seeds[0] is not None else None
        options = self._options[0] if self._options else None
        obs, infos = self.venv.reset(seed=seed, options=options or None)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [self._info(infos, i) for i in range(self.num_envs)]
        return obs

    def reset_subset(self, mask: np.ndarray) -> np.ndarray:
        """Start new episodes in the rows where ``mask`` is True only (the native vector env's
        ``reset_mask``; each row's generator goes on) and return every row's observation; the
        reset rows' reset infos go to ``reset_infos``."""
        obs, infos = self.venv.reset(options={"reset_mask": np.asarray(mask, dtype=np.bool_)})
        for i in np.flatnonzero(mask):
            self.reset_infos[i] = self._info(infos, int(i))
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        dones = terminated | truncated
        out = [self._info(infos, i) for i in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            # as SB3's DummyVecEnv: a done env's info is its episode's last info, and the new
            # episode's reset info waits in reset_infos
            self.reset_infos[i] = out[i]
            out[i] = row_info(infos["final_info"], i)
            out[i]["terminal_observation"] = infos["final_obs"][i]
            out[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, out

    @staticmethod
    def _info(infos: dict, i: int) -> dict:
        """Sub-env ``i``'s info out of the vector env's, without the same-step final keys."""
        info = row_info(infos, i)
        info.pop("final_obs", None)
        info.pop("final_info", None)
        return info

    def seed(self, seed: int | Sequence[int] | None = None):
        """Seeds of the next ``reset``: sub-env i gets ``seed + i`` for an int (the vector env's
        convention), ``seed[i]`` for a list of one seed per sub-env."""
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            self._seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            self._seeds = [int(s) for s in seed]
            if len(self._seeds) != self.num_envs:
                raise ValueError(
                    f"seed list must have {self.num_envs} entries, got {len(self._seeds)}"
                )
        return self._seeds

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        self._whole_vector(indices, "set_attr")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
        """Call the vector env's method once; its result is reported for every index."""
        n = len(self._whole_vector(indices, "env_method"))
        result = getattr(self.venv, method_name)(*args, **kwargs)
        return [result] * n

    def _whole_vector(self, indices, what: str) -> list[int]:
        chosen = list(self._get_indices(indices))
        if sorted(chosen) != list(range(self.num_envs)):
            raise ValueError(
                f"{what}: indices={indices!r} name a subset of the {self.num_envs} envs, but the "
                "native vector env shares attributes and methods across all of them; pass "
                "indices=None"
            )
        return chosen

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self):  # pragma: no cover - rendering is done on the single env
        return []
