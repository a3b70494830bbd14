"""Residual RL: an SB3 agent learns a bounded correction on top of a classical controller.

The env sees ``clip(base(obs) + scale * correction, -1, 1)``, where ``base`` is a baseline from
:mod:`agents.baselines` (by default :class:`ShapingDamperPolicy`) evaluated on the *raw*
observation, and ``correction`` in [-1, 1] is the learned agent's action. With ``scale`` small the
agent cannot undo the base controller, only trim it; a zero correction is exactly the base.

* :class:`ResidualVecEnv` - the training wrapper (an SB3 ``VecEnvWrapper`` placed *below*
  ``VecNormalize``, so the base controller reads raw observations).
* :func:`residual_action` - the composition used by both the wrapper and the shipped agents.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from .baselines import OBS_PHASE, ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy

BASE_CONTROLLERS = {
    "sine": SineLawPolicy,
    "smooth": SmoothShapingPolicy,
    "damper": ShapingDamperPolicy,
}
DEFAULT_RESIDUAL_SCALE = 0.2


@dataclass(frozen=True)
class ResidualSpec:
    """Which controller the correction is added to, and the correction's full-scale size.

    ``scale`` is in units of the env action (1 = the full reel-rate offset range U). With
    ``fade`` the scale falls linearly with the schedule phase (observation 18) to zero at the
    end of the manoeuvre, so in the settle phase the base controller alone brings the lengths to
    target: a biased correction cannot leave a final length error.
    """

    base: str = "damper"
    scale: float = DEFAULT_RESIDUAL_SCALE
    fade: bool = False

    def __post_init__(self) -> None:
        if self.base not in BASE_CONTROLLERS:
            raise ValueError(
                f"residual base must be one of {sorted(BASE_CONTROLLERS)}, got {self.base!r}"
            )
        if not (np.isfinite(self.scale) and 0.0 < self.scale <= 2.0):
            raise ValueError(f"residual scale must lie in (0, 2], got {self.scale!r}")

    def make_base(self, env_or_task):
        """The base controller for an env (or TaskConfig)."""
        return BASE_CONTROLLERS[self.base](env_or_task)

    def scales(self, obs: np.ndarray) -> np.ndarray | float:
        """Correction scale per row of raw observations ``obs`` (n, obs_dim) -> (n, 1)."""
        if not self.fade:
            return self.scale
        phase = np.clip(np.asarray(obs, dtype=np.float64)[..., OBS_PHASE], 0.0, 1.0)
        return self.scale * (1.0 - phase)[..., None]

    def compose(self, base_action: np.ndarray, correction: np.ndarray, obs: np.ndarray):
        """Env action for the raw observations ``obs``."""
        return residual_action(base_action, correction, self.scales(obs))


def residual_action(base_action: np.ndarray, correction: np.ndarray, scale) -> np.ndarray:
    """Env action = clip(base + scale * clip(correction, -1, 1), -1, 1); shapes (n, dim), scale a
    number or (n, 1)."""
    correction = np.clip(np.asarray(correction, dtype=np.float64), -1.0, 1.0)
    return np.clip(np.asarray(base_action, dtype=np.float64) + scale * correction, -1.0, 1.0)


class ResidualVecEnv(VecEnvWrapper):
    """Adds the agent's scaled correction to a base controller's action on a raw-obs VecEnv.

    Observations and rewards pass through unchanged; put ``VecNormalize`` on top of this wrapper.
    The wrapped env must expose the task (``venv.task``, as ``TetherSB3VecEnv`` does).
    """

    def __init__(self, venv: VecEnv, spec: ResidualSpec | None = None) -> None:
        super().__init__(venv)
        self.spec = spec or ResidualSpec()
        self.base = self.spec.make_base(venv.get_attr("task")[0])
        self._last_obs: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        self._last_obs = self.venv.reset()
        return self._last_obs

    def step_async(self, actions: np.ndarray) -> None:
        if self._last_obs is None:
            raise RuntimeError("call reset() before step()")
        base, _ = self.base.predict(self._last_obs)
        action = self.spec.compose(base, actions, self._last_obs)
        self.venv.step_async(action.astype(np.float32))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self._last_obs = obs  # same-step autoreset: already the next episode's first obs
        return obs, rewards, dones, infos
