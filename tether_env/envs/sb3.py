"""Stable-Baselines3 ``VecEnv`` adapter over the native vector env (for training).

SB3 expects same-step autoreset with the last observation in ``info["terminal_observation"]``
and a list of per-env info dicts; this adapter provides exactly that on top of
:class:`TetherFormationVectorEnv` (``autoreset_mode="same_step"``), keeping the single compiled,
parallel step. It behaves as SB3's ``DummyVecEnv`` of single envs (``gym.make`` of the same id)
step for step, with the same seeds, options and actions (tested): observations, rewards, dones,
infos (``terminal_observation``, ``TimeLimit.truncated``) and reset infos. The infos are the
vector env's batched infos turned into the list of dicts in one pass over the keys
(``infos.unbatched``), with Python scalars as the single env gives them.

This is the one module of ``tether_env`` that imports Stable-Baselines3 (and with it torch): it
is never imported by ``import tether_env``, ``tether_env.envs`` or ``gym.make`` (tested), only by
code that asks for it, which needs the ``train`` extra (``pip install -e ".[train]"``).

The native vector env steps every formation in one object, so attributes are shared by all of
them: ``set_attr`` sets one attribute of the vector env and accepts only ``indices`` that name
every env (None, or all of them), and ``env_method`` calls a shared method once. The methods of
:data:`ROW_METHODS` act on one sub-env and take any ``indices`` (``formation_state``, and
``render``, which returns that sub-env's frame).

``monitor=True`` makes the adapter keep SB3 ``Monitor``'s episode statistics itself
(``info["episode"] = {"r", "l", "t"}`` at each episode's end, as ``Monitor`` of every sub-env
gives them), so ``env_is_wrapped(Monitor)`` is True and ``evaluate_policy`` counts the true
episodes without a warning; the default (False) is for use under ``VecMonitor``, which SB3's
``evaluate_policy`` accepts as well (``train.running.envs`` does so), and which would warn about a
``Monitor`` underneath.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

try:
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    raise ImportError(
        "tether_env.envs.sb3 needs stable-baselines3: pip install -e '.[train]'"
    ) from exc

from .._registration import ENV_KWARGS
from .infos import last_infos, reset_info, step_infos, unbatched
from .vector_env import TetherFormationVectorEnv

# Methods of the vector env that act on one sub-env, by name: (vector env, row) -> result.
ROW_METHODS = {
    "formation_state": lambda venv, i, *args, **kwargs: venv.formation_state(i, *args, **kwargs),
    "render": lambda venv, i, *args, **kwargs: venv.render_sub_env(i, *args, **kwargs),
}
_SAME_STEP_KEYS = ("final_obs", "final_info")


class TetherSB3VecEnv(VecEnv):
    """SB3 VecEnv running ``num_envs`` formations in one numba call per step.

    Args:
        env_id: a registered id (its kwargs are the defaults of ``kwargs``), or None.
        num_envs: number of formations.
        seed: seeds of the first ``reset`` (``seed + i`` for sub-env i), or None.
        render_mode: None or "rgb_array" (``get_images`` gives one frame per sub-env, so SB3's
            ``VecVideoRecorder`` records the tiled formations).
        monitor: keep ``Monitor``'s episode statistics (see the module docstring).
        **kwargs: the env's arguments (``TaskConfig`` fields).
    """

    def __init__(
        self,
        env_id: str | None = None,
        num_envs: int = 8,
        seed: int | None = None,
        render_mode: str | None = None,
        monitor: bool = False,
        **kwargs: Any,
    ) -> None:
        if env_id is not None:
            if env_id not in ENV_KWARGS:
                raise ValueError(f"unknown env id {env_id!r}; valid ids: {sorted(ENV_KWARGS)}")
            kwargs = {**ENV_KWARGS[env_id], **kwargs}
        self.venv = TetherFormationVectorEnv(
            num_envs=num_envs, render_mode=render_mode, autoreset_mode="same_step", **kwargs
        )
        self.env_id = env_id
        self.monitor = bool(monitor)
        super().__init__(
            num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        self.metadata = {**self.venv.metadata, **self.metadata}  # render_fps for video
        if seed is not None:
            self.seed(seed)
        self._actions: np.ndarray | None = None
        self._returns = np.zeros(num_envs)
        self._lengths = np.zeros(num_envs, dtype=np.int64)
        self._start = time.time()

    @property
    def task(self):
        return self.venv.task

    def reset(self) -> np.ndarray:
        """Reset every sub-env with the seeds of :meth:`seed` and the options of
        ``set_options`` (one dict for all, or one per sub-env), as ``DummyVecEnv`` does; sub-envs
        with the same options reset together, those without in one compiled pass."""
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs = None
        for options, mask in self._option_groups():
            obs = self._reset_masked(mask, seeds, options)
        self._reset_seeds()
        self._reset_options()
        return obs

    def _option_groups(self) -> list[tuple[dict, np.ndarray]]:
        """(options, rows mask) for each distinct options dict of ``set_options`` (equal dicts
        share one reset; no options is ``{}``)."""
        per_env = self._options if self._options else [{}] * self.num_envs
        if len(per_env) != self.num_envs:
            raise ValueError(
                f"set_options: a list of options must have {self.num_envs} entries (one per "
                f"env), got {len(per_env)}"
            )
        groups: list[tuple[dict, np.ndarray]] = []
        for i, options in enumerate(per_env):
            options = dict(options or {})
            for known, mask in groups:
                if _same_options(known, options):
                    mask[i] = True
                    break
            else:
                mask = np.zeros(self.num_envs, dtype=np.bool_)
                mask[i] = True
                groups.append((options, mask))
        return groups

    def reset_subset(self, mask: np.ndarray, options: dict | None = None) -> np.ndarray:
        """Start new episodes in the rows where ``mask`` is True only (the native vector env's
        ``reset_mask``; each row's generator goes on), with the reset ``options`` if given, and
        return every row's observation; the reset rows' reset infos go to ``reset_infos``."""
        return self._reset_masked(np.asarray(mask, dtype=np.bool_), options=options)

    def _reset_masked(self, mask: np.ndarray, seeds=None, options: dict | None = None):
        """Reset the rows of ``mask`` (with ``seeds`` and ``options``), keep their reset infos and
        restart their episode statistics; every row's observation."""
        obs, infos = self.venv.reset(seed=seeds, options={**(options or {}), "reset_mask": mask})
        reset_infos = self._unbatch(infos)
        for i in np.flatnonzero(mask).tolist():
            self.reset_infos[i] = reset_infos[i]
        self._returns[mask] = 0.0
        self._lengths[mask] = 0
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)

    def step_wait(self):
        """One step of every sub-env. The infos are built as lists straight from the batch (the
        vector env's batched infos, unbatched, are the same dicts at several times the cost)."""
        obs, rewards, dones = self.venv.step_rows(self._actions)
        batch = self.venv._batch
        out = step_infos(batch)
        if dones.any():
            ended = np.flatnonzero(dones).tolist()
            # as SB3's DummyVecEnv: a done env's info is its episode's last info, and the new
            # episode's reset info waits in reset_infos
            for i, last in zip(ended, last_infos(batch, ended), strict=True):
                last["terminal_observation"] = obs[i]
                out[i] = last
            obs = self.venv.restart_rows(ended)
            for i in ended:
                self.reset_infos[i] = reset_info(batch, i)
        for info in out:  # the episodes end at their horizon by termination, never truncation
            info["TimeLimit.truncated"] = False
        if self.monitor:
            self._monitor(rewards, dones, out)
        return obs, rewards.astype(np.float32), dones, out

    def _unbatch(self, infos: dict) -> list[dict]:
        """The sub-envs' infos without the same-step final keys (``infos.unbatched``)."""
        if "final_info" in infos:
            infos = {k: v for k, v in infos.items() if k.lstrip("_") not in _SAME_STEP_KEYS}
        return unbatched(infos, self.num_envs)

    def _monitor(self, rewards: np.ndarray, dones: np.ndarray, out) -> None:
        """``Monitor``'s ``info["episode"]`` at each episode's end: the return rounded to 6
        digits, the length and the seconds since the adapter started (rounded to 6 digits)."""
        self._returns += rewards  # float64, in step order, as Monitor's sum of float rewards
        self._lengths += 1
        for i in np.flatnonzero(dones).tolist():
            out[i]["episode"] = {
                "r": round(float(self._returns[i]), 6),
                "l": int(self._lengths[i]),
                "t": round(time.time() - self._start, 6),
            }
            self._returns[i], self._lengths[i] = 0.0, 0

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
        """The vector env's attribute (shared by every sub-env), once per index."""
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        """Set an attribute of the vector env, which every sub-env shares: ``indices`` must name
        every env."""
        self._whole_vector(indices, f"set_attr({attr_name!r})")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
        """A method of :data:`ROW_METHODS` called for each sub-env of ``indices``; any other
        method of the vector env called once (``indices`` must name every env), its result
        reported for every index."""
        chosen = list(self._get_indices(indices))
        if method_name in ROW_METHODS:
            call = ROW_METHODS[method_name]
            return [call(self.venv, i, *args, **kwargs) for i in chosen]
        n = len(self._whole_vector(indices, f"env_method({method_name!r})"))
        result = getattr(self.venv, method_name)(*args, **kwargs)
        return [result] * n

    def _whole_vector(self, indices, what: str) -> list[int]:
        chosen = list(self._get_indices(indices))
        if sorted(chosen) != list(range(self.num_envs)):
            raise ValueError(
                f"{what}: indices={indices!r} name a subset of the {self.num_envs} envs, but the "
                "native vector env shares attributes and methods across all of them; pass "
                f"indices=None (per-sub-env methods: {sorted(ROW_METHODS)})"
            )
        return chosen

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        """True for SB3's ``Monitor`` when ``monitor=True`` (the adapter gives its episode
        statistics); the sub-envs carry no other wrapper."""
        wrapped = self.monitor and issubclass(Monitor, wrapper_class)
        return [wrapped for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        """One rgb_array frame per sub-env (``render_mode="rgb_array"``), else Nones."""
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs


def _same_options(a: dict, b: dict) -> bool:
    """Whether two options dicts are equal (values that do not compare to one bool, such as
    arrays, count as different)."""
    if a is b:
        return True
    try:
        return bool(a == b)
    except ValueError:
        return False
