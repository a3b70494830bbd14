"""Classical controllers for the formation envs, with SB3's ``predict`` interface.

* :class:`SineLawPolicy` - zero action: the paper's open-loop sine law (Eq 57).
* :class:`SmoothShapingPolicy` - open-loop offsets that turn the sine law into the 1 - cos law
  (zero reel rate at both ends), landing exactly on the 1 - cos length at every interval end.
* :class:`ShapingDamperPolicy` - the shaping plus strain feedback through the reel rate: paying
  tether out in proportion to the strain excess over the steady-spin strain makes the reel a
  dashpot in series with the tether, which damps the breathing ripple. A weak proportional term
  brings the accumulated feedback offset back to the shaping offset so the final lengths are met.

All three read the manoeuvre (lengths, control interval, action scale) from the env's
``TaskConfig`` and everything episode-specific (phase, tau, offset, strain, orientation) from the
observation, so they work on the single env, the vector env and batches of observations.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tether_env.envs.config import TaskConfig
from tether_env.envs.core import OBS_BASE, OBS_SPIN_SCALE, OBS_TAU_SCALE, observation_layout
from tether_env.envs.tasks.common import OBS_DEVIATION_SCALE
from tether_env.physics.steady_strain import equal_mass_tensions_v, mean_equal_mass_tension

# Observation entries, by name from the env's one observation layout (the base entries are the
# same in every task version and action mode).
OBS_STRAIN = OBS_BASE["strain"]
OBS_REMAINING = OBS_BASE["remaining_length"]
OBS_OFFSET = OBS_BASE["offset"]
OBS_PHASE = OBS_BASE.index.phase
OBS_SIN2B = OBS_BASE.index.sin_2beta
OBS_COS2B = OBS_BASE.index.cos_2beta
OBS_SPIN = OBS_BASE.index.spin
OBS_TAU = OBS_BASE.index.tau
SPIN_SCALE, TAU_SCALE = OBS_SPIN_SCALE, OBS_TAU_SCALE

# Damper tuning: strain-error decay rate per radian of true anomaly, and the rate at which the
# accumulated feedback offset is returned to the shaping offset [1/rad].
DEFAULT_DAMPING_RATE = 20.0
DEFAULT_OFFSET_RETURN_RATE = 1.0


def _task_of(env_or_task) -> TaskConfig:
    if isinstance(env_or_task, TaskConfig):
        return env_or_task
    for obj in (env_or_task, getattr(env_or_task, "unwrapped", None)):
        task = getattr(obj, "task", None)
        if isinstance(task, TaskConfig):
            return task
    raise TypeError(f"expected a tether_env env or TaskConfig, got {type(env_or_task).__name__}")


class Manoeuvre(NamedTuple):
    """The lengths of the episodes behind a batch of observations [m]: targets l_f, changes
    l_f - l_i, the scale the remaining lengths are observed in, the largest change and the offset
    limit (arrays (n, 3), (n, 3), (n, 3), (n, 1), (n, 1); a transfer's: the task's, broadcast)."""

    final: np.ndarray
    delta: np.ndarray
    scale: np.ndarray
    max_delta: np.ndarray
    offset_limit: np.ndarray


class _Baseline:
    """Shared plumbing: batching, the SB3 ``predict`` signature and the task constants."""

    def __init__(self, env_or_task) -> None:
        self.task = _task_of(env_or_task)
        self.initial = np.asarray(self.task.initial_lengths_m)
        lf = np.asarray(self.task.final_lengths_m)
        self.delta = lf - self.initial
        self.final = lf
        self.max_delta = float(np.max(np.abs(self.delta)))
        self.offset_limit = self.task.offset_limit_fraction * self.max_delta
        self.dtheta = self.task.control_interval_rad
        self.action_dim = self.task.action_dim
        layout = observation_layout(self.action_dim, self.task.version, self.task.family)
        self._targets = layout["target_length"] if "target_length" in layout else None
        if self.task.manoeuvre == "station_keep":  # no change: the scale is the held length
            self.max_delta = float(np.max(self.initial))
            self.offset_limit = self.task.offset_limit_fraction * self.max_delta
            self._scale = np.full(3, self.max_delta)
        else:
            self._scale = self.delta

    def manoeuvre(self, obs: np.ndarray) -> Manoeuvre:
        """The episodes' lengths: the task's for a transfer, the observed targets of a
        reconfiguration (l_f = l_i (1 + observation))."""
        if self._targets is None:
            return Manoeuvre(self.final, self.delta, self._scale, self.max_delta, self.offset_limit)
        final = self.initial * (1.0 + obs[:, self._targets])
        delta = final - self.initial
        max_delta = np.max(np.abs(delta), axis=1, keepdims=True)
        scale = np.broadcast_to(max_delta, delta.shape)
        limit = self.task.offset_limit_fraction * max_delta
        return Manoeuvre(final, delta, scale, max_delta, limit)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3 ``PolicyPredictor.predict``: actions for one observation or a batch."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        rate = self.rates(batch)  # (n, 3) m/rad
        max_delta = self.manoeuvre(batch).max_delta
        if self._targets is not None:
            max_delta = max_delta[:, 0]
        scale = self.task.action_scale_factor * max_delta / (4.0 * self.tau(batch))
        action = np.zeros((batch.shape[0], self.action_dim), dtype=np.float32)
        action[:, :3] = np.clip(rate / scale[:, None], -1.0, 1.0)
        if self.action_dim == 6:  # value-slope mode: slope [m/rad^2] scaled by U / dtheta
            slope = self.slopes(batch, rate)
            action[:, 3:] = np.clip(slope * self.dtheta / scale[:, None], -1.0, 1.0)
        return (action[0] if single else action), state

    def slopes(self, obs: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Slope of the rate offset over the interval (value-slope mode); zero by default."""
        return np.zeros_like(rate)

    def tau(self, obs: np.ndarray) -> np.ndarray:
        return obs[:, OBS_TAU] * TAU_SCALE

    def rates(self, obs: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


class SineLawPolicy(_Baseline):
    """Zero action: exactly the paper's sine law (Eqs 57-58)."""

    def rates(self, obs):
        return np.zeros((obs.shape[0], 3))


class SmoothShapingPolicy(_Baseline):
    """Open loop: offsets that make the unstretched lengths follow the 1 - cos law.

    ``shaping_scale`` s scales the offset target: the lengths follow l_sine + s (l_1-cos -
    l_sine), so s = 0 is the sine law, s = 1 (the default) the 1 - cos law. It is the hold-back
    path of ``python -m train.homotopy --path hold`` (the damper's feedback kept, its hold-back at
    the start scaled)."""

    def __init__(self, env_or_task, shaping_scale: float = 1.0) -> None:
        super().__init__(env_or_task)
        if not math.isfinite(shaping_scale):
            raise ValueError(f"shaping_scale must be finite, got {shaping_scale!r}")
        self.shaping_scale = float(shaping_scale)

    def shaping_rate(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(rate landing the offset on the 1-cos/sine difference at the interval end, target)."""
        span = 2.0 * math.pi * self.tau(obs)
        phase = np.minimum(obs[:, OBS_PHASE] + self.dtheta / span, 1.0)
        shape_diff = 0.5 * (1.0 - np.cos(math.pi * phase)) - np.sin(0.5 * math.pi * phase)
        man = self.manoeuvre(obs)
        target = self.shaping_scale * shape_diff[:, None] * man.delta
        offset = obs[:, OBS_OFFSET] * man.offset_limit
        return (target - offset) / self.dtheta, target

    def rates(self, obs):
        if self.action_dim == 6:  # exact shaping: start at the target's rate, land with the slope
            return self._target(obs, 0.0)[1]
        return self.shaping_rate(obs)[0]

    def slopes(self, obs, rate):
        if self.action_dim != 6:
            return np.zeros_like(rate)
        target_end, _ = self._target(obs, self.dtheta)
        offset = obs[:, OBS_OFFSET] * self.manoeuvre(obs).offset_limit
        return 2.0 * (target_end - offset - rate * self.dtheta) / self.dtheta**2

    def _target(self, obs: np.ndarray, ahead: float) -> tuple[np.ndarray, np.ndarray]:
        """Shaping offset [m] and its rate [m/rad] at ``ahead`` rad past the observation."""
        span = 2.0 * math.pi * self.tau(obs)
        phase = np.minimum(obs[:, OBS_PHASE] + ahead / span, 1.0)
        diff = 0.5 * (1.0 - np.cos(math.pi * phase)) - np.sin(0.5 * math.pi * phase)
        ddiff = (
            np.where(
                phase < 1.0,
                0.5 * math.pi * np.sin(math.pi * phase)
                - 0.5 * math.pi * np.cos(0.5 * math.pi * phase),
                0.0,
            )
            / span
        )
        delta = self.shaping_scale * self.manoeuvre(obs).delta
        return diff[:, None] * delta, ddiff[:, None] * delta


class ShapingDamperPolicy(SmoothShapingPolicy):
    """Shaping plus strain feedback through the reel rate (a series dashpot)."""

    def __init__(
        self,
        env_or_task,
        damping_rate: float = DEFAULT_DAMPING_RATE,
        offset_return_rate: float = DEFAULT_OFFSET_RETURN_RATE,
        shaping_scale: float = 1.0,
    ) -> None:
        super().__init__(env_or_task, shaping_scale)
        if not (math.isfinite(damping_rate) and damping_rate >= 0):
            raise ValueError(f"damping_rate must be finite and >= 0, got {damping_rate!r}")
        if not (math.isfinite(offset_return_rate) and offset_return_rate >= 0):
            raise ValueError(
                f"offset_return_rate must be finite and >= 0, got {offset_return_rate!r}"
            )
        self.damping_rate = damping_rate
        self.offset_return_rate = offset_return_rate
        layout = observation_layout(self.action_dim, self.task.version, self.task.family)
        if self.task.family != 0:
            self._deviation = layout["strain_deviation"]
        # e, cos theta, sin theta (station keeping's orbit fields, in this order)
        self._orbit = (
            slice(layout["eccentricity"].start, layout["anomaly"].stop)
            if "eccentricity" in layout
            else None
        )
        self._feedback_offset = None

    def strain_excess(self, obs: np.ndarray) -> np.ndarray:
        """(eps - eps_ss) in absolute strain, from the normalised observation.

        The policy sees only the observation, and the observation does not carry the episode's
        C (strains arrive divided by eps_bar, which the env computes with the episode's C and
        tidal factor), so the excess is rebuilt with the task's nominal C and the linearised,
        circular-orbit strain eps ~ k l / C: ``obs - k/kbar`` is exact to O(eps) in the
        reference, and the nominal C scales the feedback gain by C_nominal / C (+-10 % on the
        default tasks). Measured on 50 held-out seeds (2,000,000+) per env, this costs nothing:
        the shipped damper, the same damper given the scenario's true C, and one given the exact
        excess from the env's state (episode C, tidal factor, nonlinear strain) all reach
        100 % success on Deploy-v0 and 94 % on Retrieve-v0, mean returns 44.97 / 44.97 / 44.97
        and 41.87 / 41.87 / 41.88, median ripple 0.0332 and 0.0335 in all three.
        """
        spin = np.ascontiguousarray(1.0 + obs[:, OBS_SPIN] * SPIN_SCALE)
        beta1 = 0.5 * np.arctan2(obs[:, OBS_SIN2B], obs[:, OBS_COS2B])
        circular = np.ones_like(spin)  # tidal factor n3 = 1: the reference's circular orbit
        k = np.empty((spin.shape[0], 3))
        equal_mass_tensions_v(spin, beta1, circular, k)
        kbar = mean_equal_mass_tension(spin, circular)[:, None]
        man = self.manoeuvre(obs)
        lengths = man.final - obs[:, OBS_REMAINING] * man.scale
        eps_bar = kbar * lengths / self.task.stiffness_m
        if self.task.family != 0:
            # the family's tasks: the env's own deviation from the rigid spin's strain (v2
            # fields), over the mean steady strain of the formation
            deviation = obs[:, self._deviation] / OBS_DEVIATION_SCALE
            return deviation * eps_bar.mean(axis=1, keepdims=True), lengths
        return (obs[:, OBS_STRAIN] - k / kbar) * eps_bar, lengths

    def gain(self, obs: np.ndarray):
        """The feedback gain per radian of true anomaly: ``damping_rate``, and on an eccentric
        orbit (station keeping, which observes e and theta) ``damping_rate`` theta'^2.

        A control interval is a fixed angle, so near apogee it spans more time and more of a
        breathing period (2.4 samples per period at e = 0.24) and the constant gain, sampled and
        held, pumps the mode: on 12 StationKeep-v2 scenarios (seeds 2-13) the constant gain
        succeeded in 4, theta' in 6, theta'^2 in 11 (the constant-length law: 8)."""
        if self._orbit is None:
            return self.damping_rate
        e = obs[:, self._orbit][:, :1]
        cos_theta = obs[:, self._orbit][:, 1:2]
        anomaly_rate = (1.0 + e * cos_theta) ** 2 / (1.0 - e * e) ** 1.5
        return self.damping_rate * anomaly_rate**2

    def rates(self, obs):
        shaping, target = self.shaping_rate(obs)
        excess, lengths = self.strain_excess(obs)
        feedback = self.gain(obs) * lengths * excess
        offset = obs[:, OBS_OFFSET] * self.manoeuvre(obs).offset_limit
        # feedback moves the offset off the shaping target; shaping_rate already lands on target,
        # so only the feedback and a slow return of the residual are added
        residual = offset + shaping * self.dtheta - target
        return shaping + feedback - self.offset_return_rate * residual
