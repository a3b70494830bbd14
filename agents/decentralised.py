"""Decentralised controllers: one law per satellite, acting on that satellite's observation only.

* :class:`SatelliteLaw` - a single-env law (SB3 ``predict`` on full observations) run by one
  satellite: it is given the satellite's entries (:mod:`tether_env.multiagent.satellites`) and
  NaN in place of everything else, and returns the satellite's tether's entries of its action.
  A law that reads an entry the satellite does not observe answers NaN, which raises: locality
  is checked on every call, not assumed.
* :class:`LocalDamperPolicy` - the central :class:`~agents.baselines.ShapingDamperPolicy` with
  the strain excess taken from the tether's own breathing-phase entry (``strain_deviation``)
  instead of the formation's attitude (satellite 1's orientation and spin), and eps_bar from the
  scheduled spin (Eq 63 from the scenario's beta'_0) instead of the measured one.
* :class:`StrainOnlyDamperPolicy` - the same without the breathing-phase entry (the strain over
  its turn-mean steady value): what the satellite's tension alone gives.
* :func:`local_sine_laws`, :func:`local_dampers`, :func:`strain_only_dampers` - one law per
  agent (a dict by agent name), for the Parallel env; :class:`DecentralisedPolicy` runs them on
  single-env observations, so the benchmark's held-out protocol
  (``tether_env.evaluation.run_episodes``) scores them as it scores any policy.
* :class:`SharedParameterPolicy` - a model trained on agent rows
  (``tether_env.multiagent.sb3.SharedParameterSB3VecEnv``), on single-env observations.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from tether_env.envs import core
from tether_env.envs.config import TaskConfig
from tether_env.envs.tasks.common import OBS_DEVIATION_SCALE
from tether_env.multiagent import satellites
from tether_env.physics.reel import LAW_SINE, law_shape
from tether_env.physics.steady_strain import mean_equal_mass_tension
from tether_env.physics.topology import inertia_sum, spin_rate_after_inertia_change

from .baselines import SPIN_SCALE, ShapingDamperPolicy, SineLawPolicy, _task_of

EQUAL_MASSES = np.full(3, 1.0 / 3.0)  # the nominal mass ratios a satellite assumes


class SatelliteLaw:
    """Satellite ``satellite`` (0-based) running ``law``, a law on single-env observations.

    ``predict`` takes the satellite's observations ``(n_local,)`` or ``(n, n_local)`` and returns
    its actions ``(local_action_dim,)`` or ``(n, local_action_dim)``.
    """

    def __init__(self, law, satellite: int, task: TaskConfig) -> None:
        if satellite not in range(satellites.N_AGENTS):
            raise ValueError(f"satellite must be 0, 1 or 2, got {satellite!r}")
        self.law = law
        self.satellite = int(satellite)
        self.task = task
        self._columns = satellites.action_columns(task)[self.satellite]

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        full = satellites.embed_local(obs[None] if single else obs, self.satellite, self.task)
        action, _ = self.law.predict(full, deterministic=deterministic)
        mine = np.asarray(action, dtype=np.float32)[:, self._columns]
        if not np.isfinite(mine).all():
            raise ValueError(
                f"{type(self.law).__name__} reads observation entries that "
                f"{satellites.AGENTS[self.satellite]} does not observe (its action came out NaN)"
            )
        return (mine[0] if single else mine), state


def schedule_inertia_quadratic(final: np.ndarray, delta: np.ndarray) -> tuple[np.ndarray, ...]:
    """Coefficients (a, b, c), each (n, 1) [m^2], of Eq 60's inertia (nominal masses) of the
    triangles ``final - r delta`` as a r^2 + b r + c, r the share of each change still to make;
    from Eq 60 itself at r = 0, +-1. ``final``, ``delta``: (n, 3) targets and changes [m]."""
    rows = list(zip(final, delta, strict=True))
    at = {
        r: np.array([inertia_sum(EQUAL_MASSES, f - r * d) for f, d in rows])[:, None]
        for r in (-1.0, 0.0, 1.0)
    }
    return 0.5 * (at[1.0] + at[-1.0]) - at[0.0], 0.5 * (at[1.0] - at[-1.0]), at[0.0]


class ScheduledDamper(ShapingDamperPolicy):
    """The central damper's shaping, gains and feedback with eps_bar from the schedule: kbar l_j
    / C at the spin that conservation of angular momentum (Eq 63) gives for the scenario's
    beta'_0 and the lengths the schedule has reached (nominal masses 1/3 and C, circular orbit),
    instead of the measured spin. Subclasses say how the strain excess is read
    (:meth:`strain_excess`).

    The episode's targets are the observation's (``manoeuvre``: the task's on a transfer, the
    observed ones on a reconfiguration). On a transfer the schedule is read from tether j's own
    remaining length (every tether as far along as tether j); on a reconfiguration, where a
    tether may barely change and its remaining length then says little of the schedule's
    progress, from the shared clock: the sine law's remaining share 1 - g(phase) (Eq 57). The
    length l_j is the tether's own, its target less its remaining length in the observation's
    scale (on station keeping, whose scale is the held length, the offset included).
    """

    def __init__(self, env_or_task, **kwargs) -> None:
        super().__init__(env_or_task, **kwargs)
        self._inertia0 = inertia_sum(EQUAL_MASSES, np.asarray(self.task.initial_lengths_m))
        # a transfer's schedule is the task's: its quadratic once
        self._task_quadratic = schedule_inertia_quadratic(self.final[None], self.delta[None])

    def scheduled_spin(self, obs: np.ndarray) -> np.ndarray:
        """(n, 3) inertial spin 1 + beta' per tether (Eq 63 on the schedule)."""
        if self._targets is None:
            remaining = np.ascontiguousarray(obs[:, core.OBS_BASE["remaining_length"]])
            a, b, c = self._task_quadratic
        else:
            shape = [law_shape(LAW_SINE, float(phase))[0] for phase in obs[:, core.OBS_COL.phase]]
            remaining = np.repeat(1.0 - np.asarray(shape)[:, None], 3, axis=1)
            man = self.manoeuvre(obs)
            a, b, c = schedule_inertia_quadratic(man.final, man.delta)
        inertia = (a * remaining + b) * remaining + c
        spin0 = np.repeat(obs[:, core.OBS_COL.spin0 : core.OBS_COL.spin0 + 1], 3, axis=1)
        return 1.0 + spin_rate_after_inertia_change(spin0 * SPIN_SCALE, self._inertia0, inertia)

    def scheduled_eps_bar(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(eps_bar, lengths [m]), each (n, 3), at the scheduled spin."""
        man = self.manoeuvre(obs)
        lengths = man.final - obs[:, core.OBS_BASE["remaining_length"]] * man.scale
        kbar = mean_equal_mass_tension(self.scheduled_spin(obs), 1.0)
        return kbar * lengths / self.task.stiffness_m, lengths


class LocalDamperPolicy(ScheduledDamper):
    """The shaping + damper law on what each tether's own reel observes (task versions 1, 2).

    The central damper rebuilds the strain excess eps_j - eps_ss,j from the formation's spin and
    satellite 1's orientation; here it is the tether's breathing-phase entry
    ``strain_deviation`` x eps_bar / 10, with the scheduled eps_bar (:class:`ScheduledDamper`):
    no entry of another satellite is read.
    """

    def __init__(self, env_or_task, **kwargs) -> None:
        super().__init__(env_or_task, **kwargs)
        if self.task.version < 1:
            raise ValueError(
                f"LocalDamperPolicy needs the breathing-phase observation of task version >= 1, "
                f"got version {self.task.version}"
            )
        layout = core.observation_layout(self.task.action_dim, self.task.version)
        self._deviation = layout["strain_deviation"]

    def strain_excess(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        eps_bar, lengths = self.scheduled_eps_bar(obs)
        return obs[:, self._deviation] / OBS_DEVIATION_SCALE * eps_bar, lengths


class StrainOnlyDamperPolicy(ScheduledDamper):
    """The local damper without the breathing-phase entry: the strain excess is the tether's
    strain over the turn-mean steady-spin strain eps_bar (observed strain / eps_bar - 1), so the
    orientation-dependent tidal part of the steady strain, +-3 n3 / (w^2 + n3 / 2) of it (most
    at low spin), is fed back as if it were breathing. Any task version."""

    def strain_excess(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        eps_bar, lengths = self.scheduled_eps_bar(obs)
        return (obs[:, core.OBS_BASE["strain"]] - 1.0) * eps_bar, lengths


def satellite_laws(law, task: TaskConfig) -> dict[str, SatelliteLaw]:
    """``law`` (on single-env observations) run by each satellite, by agent name."""
    return {agent: SatelliteLaw(law, i, task) for i, agent in enumerate(satellites.AGENTS)}


def local_sine_laws(env_or_task) -> dict[str, SatelliteLaw]:
    """The sine law per satellite (zero reel-rate offset), by agent name."""
    task = _task_of(env_or_task)
    return satellite_laws(SineLawPolicy(task), task)


def local_dampers(env_or_task, **kwargs) -> dict[str, SatelliteLaw]:
    """:class:`LocalDamperPolicy` per satellite, by agent name (``kwargs``: its gains)."""
    task = _task_of(env_or_task)
    return satellite_laws(LocalDamperPolicy(task, **kwargs), task)


def strain_only_dampers(env_or_task, **kwargs) -> dict[str, SatelliteLaw]:
    """:class:`StrainOnlyDamperPolicy` per satellite, by agent name."""
    task = _task_of(env_or_task)
    return satellite_laws(StrainOnlyDamperPolicy(task, **kwargs), task)


class DecentralisedPolicy:
    """Per-agent laws (by agent name, each on its satellite's observation) as one policy on
    single-env observations, for the benchmark's evaluation."""

    def __init__(self, laws: Mapping[str, object], env_or_task) -> None:
        if sorted(laws) != sorted(satellites.AGENTS):
            raise ValueError(
                f"laws must name the agents {list(satellites.AGENTS)}, got {list(laws)}"
            )
        self.laws = dict(laws)
        self.task = _task_of(env_or_task)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        single = obs.ndim == 1
        local = satellites.local_observations(obs[None] if single else obs, self.task)
        actions = np.stack(
            [
                np.asarray(self.laws[a].predict(local[:, i], deterministic=deterministic)[0])
                for i, a in enumerate(satellites.AGENTS)
            ],
            axis=1,
        )
        joint = satellites.joint_action(actions, self.task).astype(np.float32)
        return (joint[0] if single else joint), state


class SharedParameterPolicy:
    """A model trained on agent rows (``SharedParameterSB3VecEnv``) on single-env observations:
    every satellite's row through the same ``model.predict``. ``normalize``: the training run's
    ``VecNormalize`` (its observation statistics are applied to the rows), or None."""

    def __init__(self, model, env_or_task, normalize=None) -> None:
        self.model = model
        self.task = _task_of(env_or_task)
        self.normalize = normalize

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        rows = satellites.agent_rows(obs[None] if single else obs, self.task)
        if self.normalize is not None:
            rows = self.normalize.normalize_obs(rows)
        actions, _ = self.model.predict(rows, deterministic=deterministic)
        joint = satellites.joint_actions_of_rows(actions, self.task).astype(np.float32)
        return (joint[0] if single else joint), state
