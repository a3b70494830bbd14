"""PettingZoo Parallel env over the single formation env: one agent per satellite and reel.

Needs the ``marl`` extra (``pip install -e ".[marl]"``); ``import tether_env`` never imports
this module.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from .._registration import DEFAULT_ENV_ID, ENV_KWARGS
from ..envs import core
from ..envs.formation_env import TetherFormationEnv
from . import satellites

# PettingZoo's parallel_api_test resets with options={"options": 1} to check that reset takes
# options at all; the key means nothing to the formation, so it is dropped (every other key is a
# scenario override of the single env, which refuses unknown keys by name).
PETTINGZOO_PROBE_OPTION = "options"


class TetherFormationParallelEnv(ParallelEnv):
    r"""Deploy or retrieve the three tethers of a spinning formation, one reel per satellite.

    ## Description
    The single env :class:`~tether_env.envs.TetherFormationEnv` of ``env_id`` (available as
    ``formation``), with its action split among the satellites that hold the reels and its
    observation cut down to what each satellite's own instruments measure. A joint step is one
    step of that env with the concatenated action: the same compiled step, reward and infos.

    ## Agents
    ``satellite_1``, ``satellite_2``, ``satellite_3``; satellite i reels tether i (1: sats 1-2,
    2: 2-3, 3: 3-1). All three act at every step, and leave together when the episode ends.

    ## Action Space
    ``Box(-1, 1, (1,), float32)`` per agent (``(2,)`` with ``action_mode="value_slope"``): tether
    i's entries of the single env's action (reel-rate offset, then its slope), with their meaning
    and bounds. ``joint_action`` of ``satellites`` builds the single env's action from them.

    ## Observation Space
    ``Box(-100, 100, (n,), float32)`` per agent, n = 14 (v0), 18 (v1, v2) or one more with
    value_slope: the single env's entries that satellite i could measure, in the single env's
    units (:mod:`tether_env.multiagent.satellites`; the table is in docs/multiagent.md):

    | field | entries | from the single env |
    |---|---|---|
    | strain, min_strain, max_strain | 2 each | tethers i, i-1 (reeled, arriving) |
    | remaining_length, reel_rate, offset | 1 each | tether i |
    | phase, remaining_time, spin0, tau | 1 each | as observed |
    | prev_action | 1 (2) | tether i's entries |
    | strain_deviation, its rate (v1, v2) | 2 each | tethers i, i-1 |

    Satellite 1's attitude (sin/cos 2 beta_1, beta'_1, the spin error) and the out-of-plane
    angles are not observed by any agent. ``state()`` returns the full single-agent observation
    (``state_space``), for centralised critics.

    ## Rewards
    The single env's reward, the same number for every agent.

    ## Episode End
    When the single env's episode ends (any termination reason), every agent is terminated and
    ``agents`` becomes empty; ``truncated`` is always False (the horizon is a termination).

    ## Info
    Each agent gets a copy of the single env's info dict (reset and step).

    ## Arguments
    ``env_id`` (a registered id, default ``tether_env/Deploy-v2``), ``render_mode`` (None or
    "rgb_array": the single env's frame) and any ``TaskConfig`` field, over the id's own
    values. ``reset(seed, options)`` is the single env's: the options override scenario fields,
    except the key ``"options"``, which is dropped (PettingZoo's API test passes
    ``{"options": 1}`` to check that ``reset`` takes options).
    """

    metadata = {
        "name": "tether_formation_v0",
        "render_modes": ["rgb_array"],
        "render_fps": TetherFormationEnv.metadata["render_fps"],
        "is_parallelizable": True,
    }

    def __init__(
        self, env_id: str = DEFAULT_ENV_ID, render_mode: str | None = None, **kwargs: Any
    ) -> None:
        if env_id not in ENV_KWARGS:
            raise ValueError(f"unknown env id {env_id!r}; valid ids: {sorted(ENV_KWARGS)}")
        self.env_id = env_id
        self.formation = TetherFormationEnv(
            render_mode=render_mode, **{**ENV_KWARGS[env_id], **kwargs}
        )
        self.render_mode = self.formation.render_mode
        self.possible_agents = list(satellites.AGENTS)
        self.agents: list[str] = []
        task = self.formation.task
        n_local = satellites.local_layout(task).size
        n_act = satellites.local_action_dim(task)
        # one space object per agent, built once: seeding one agent's space leaves the others'
        self.observation_spaces = {
            a: spaces.Box(-core.OBS_LIMIT, core.OBS_LIMIT, (n_local,), np.float32)
            for a in self.possible_agents
        }
        self.action_spaces = {
            a: spaces.Box(-1.0, 1.0, (n_act,), np.float32) for a in self.possible_agents
        }
        self.state_space = self.formation.observation_space
        self._state: np.ndarray | None = None

    @property
    def task(self):
        """The single env's :class:`~tether_env.envs.TaskConfig`."""
        return self.formation.task

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self.action_spaces[agent]

    def reset(self, seed: numbers.Integral | None = None, options: dict | None = None):
        if options:
            options = {k: v for k, v in options.items() if k != PETTINGZOO_PROBE_OPTION}
        obs, info = self.formation.reset(seed=seed, options=options or None)
        self.agents = list(self.possible_agents)
        return self._observe(obs), self._share(info)

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        obs, reward, terminated, truncated, info = self.formation.step(self._joint(actions))
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            self._observe(obs),
            dict.fromkeys(agents, reward),
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            self._share(info, agents),
        )

    def state(self) -> np.ndarray:
        """The full single-agent observation now (``state_space``), a copy."""
        if self._state is None:
            raise RuntimeError("call reset() before state()")
        return self._state.copy()

    def render(self):
        return self.formation.render()

    def close(self) -> None:
        self.formation.close()

    # -- helpers ---------------------------------------------------------------------------------
    def _joint(self, actions: dict[str, Any]) -> np.ndarray:
        """The single env's action from one action per live agent (each checked by name)."""
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict agent -> action, got {type(actions).__name__}")
        missing = [a for a in self.agents if a not in actions]
        unknown = sorted(set(actions) - set(self.agents))
        if missing or unknown:
            raise ValueError(
                f"actions must name every live agent {self.agents} once: missing {missing}, "
                f"unknown {unknown}"
            )
        shape = self.action_spaces[self.agents[0]].shape
        local = np.empty((satellites.N_AGENTS, shape[0]))
        for i, agent in enumerate(self.possible_agents):
            act = np.asarray(actions[agent], dtype=np.float64)
            if act.shape != shape:
                raise ValueError(f"actions[{agent!r}] must have shape {shape}, got {act.shape}")
            local[i] = act
        return satellites.joint_action(local, self.task)

    def _observe(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        self._state = obs
        local = satellites.local_observations(obs, self.task)
        return {a: local[i] for i, a in enumerate(self.possible_agents)}

    def _share(self, info: dict, agents=None) -> dict[str, dict]:
        return {a: dict(info) for a in (self.possible_agents if agents is None else agents)}


def parallel_env(env_id: str = DEFAULT_ENV_ID, **kwargs: Any) -> TetherFormationParallelEnv:
    """The Parallel env of ``env_id`` (PettingZoo's module convention); ``kwargs`` as the single
    env's (``render_mode`` and ``TaskConfig`` fields)."""
    return TetherFormationParallelEnv(env_id, **kwargs)


def env(env_id: str = DEFAULT_ENV_ID, **kwargs: Any):
    """The AEC form of :func:`parallel_env` (PettingZoo's ``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(env_id, **kwargs))
