"""Failure replay: a training-side curriculum that starts more episodes from the scenarios the
policy fails (prioritised level replay, Jiang et al. 2021, with failure as the score and the
scenario as the level).

The task's scenario distribution is what evaluation measures; a policy that fails a few percent
of it sees each failing kind of scenario only a few percent of the time. :class:`FailureReplay`
keeps the scenarios of failed episodes in a buffer and restarts a share of the new episodes from
them, through the reset options every scenario field accepts (``reset(options=...)`` with the
episode's own :class:`~tether_env.envs.config.Scenario`): the same physics, the same reward, only
the draw is changed. The EvalCallback and held-out envs never carry it.

What counts as failed: any slack substep (``info["cost"] > 0``; a slack substep rules out
success), or an end without success. An episode cut by :class:`train.running.envs.TruncatedStarts`
counts by its slack only, since it never reaches the horizon. A replayed scenario that then runs
without failing leaves the buffer, so the buffer follows what the policy fails now.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

# spawn key of the replay generator's stream: far above the sub-env children (0 .. K r + K - 1)
REPLAY_STREAM = 1 << 40


def replay_rng(seed: int | None, stream: int = 0) -> np.random.Generator:
    """The replay draws' generator of a run seeded with ``seed`` (None: fresh entropy);
    ``stream`` > 0 gives a resume its own draws."""
    if seed is None:
        return np.random.default_rng()
    key = (REPLAY_STREAM + int(stream),)
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=key))


class FailureReplay(VecEnvWrapper):
    """Start a new episode, with probability ``share``, from a scenario drawn uniformly from the
    last ``capacity`` failed ones (see the module docstring).

    Args:
        venv: the training vector env; its base must be ``TetherSB3VecEnv`` (for
            ``reset_subset`` with options and the episodes' scenarios in ``reset_infos``).
        share: probability in (0, 1) that a new episode replays a failed scenario (while the
            buffer holds any).
        capacity: the most scenarios kept (>= 1); the oldest leaves first.
        seed: the run's seed; the replay draws come from their own stream of it
            (:func:`replay_rng`), and ``seed(s)`` restarts that stream.
        stream: which stream of ``seed`` (a resume's index: its draws differ from the first
            attempt's).
    """

    def __init__(
        self,
        venv: VecEnv,
        share: float,
        capacity: int = 256,
        seed: int | None = None,
        stream: int = 0,
    ) -> None:
        super().__init__(venv)
        if not 0.0 < float(share) < 1.0:
            raise ValueError(f"failure_replay.share must lie in (0, 1), got {share!r}")
        if int(capacity) < 1 or int(capacity) != capacity:
            raise ValueError(f"failure_replay.capacity must be an int >= 1, got {capacity!r}")
        base = venv.unwrapped
        if not hasattr(base, "reset_subset") or not hasattr(base, "reset_infos"):
            raise TypeError(
                f"FailureReplay needs a TetherSB3VecEnv underneath, got {type(base).__name__}"
            )
        from .envs import TruncatedStarts  # (envs imports this module)

        self._cut_key = TruncatedStarts.CUT_KEY
        self.share = float(share)
        self.capacity = int(capacity)
        self.stream = int(stream)
        self.rng = replay_rng(seed, self.stream)
        n = venv.num_envs
        self.buffer: dict[int, dict] = {}  # key -> scenario options, in insertion order
        self._next_key = 0
        self.failed = np.zeros(n, dtype=np.bool_)  # this episode has failed so far
        self.replaying = np.full(n, -1, dtype=np.int64)  # the buffer key a row replays, or -1
        self.scenarios: list[dict | None] = [None] * n  # each row's current scenario options
        self.replays = 0  # episodes started from the buffer (for the logs)

    def seed(self, seed: int | None = None):
        self.rng = replay_rng(seed, self.stream)
        return self.venv.seed(seed)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self.failed[:] = False
        self.replaying[:] = -1
        for i in range(self.num_envs):
            self.scenarios[i] = self._scenario_of(i)
        return obs

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            if info.get("cost", 0.0) > 0.0:
                self.failed[i] = True
        ended = np.flatnonzero(dones)
        if len(ended) == 0:
            return obs, rewards, dones, infos
        for i in ended.tolist():
            info = infos[i]
            failed = self.failed[i] or not (
                info.get(self._cut_key) or info.get("is_success", False)
            )
            self._account(i, bool(failed))
        replay = [i for i in ended.tolist() if self.buffer and self.rng.random() < self.share]
        for i in ended.tolist():
            self.scenarios[i] = self._scenario_of(i)  # the autoreset's draw
        if replay:
            obs = obs.copy()
            keys = list(self.buffer)
            for i in replay:
                key = keys[int(self.rng.integers(len(keys)))]
                mask = np.zeros(self.num_envs, dtype=np.bool_)
                mask[i] = True
                obs[i] = self.venv.unwrapped.reset_subset(mask, options=self.buffer[key])[i]
                self.replaying[i] = key
                self.scenarios[i] = self.buffer[key]
                self.replays += 1
        return obs, rewards, dones, infos

    def _account(self, i: int, failed: bool) -> None:
        """Book row ``i``'s ended episode: a failure joins the buffer (unless it was a replay,
        which stays); a replay that passed leaves it."""
        key = int(self.replaying[i])
        if failed and key < 0 and self.scenarios[i] is not None:
            self.buffer[self._next_key] = self.scenarios[i]
            self._next_key += 1
            while len(self.buffer) > self.capacity:
                del self.buffer[next(iter(self.buffer))]
        elif not failed and key >= 0:
            self.buffer.pop(key, None)
        self.failed[i] = False
        self.replaying[i] = -1

    def _scenario_of(self, i: int) -> dict | None:
        scenario = self.venv.unwrapped.reset_infos[i].get("scenario")
        return None if scenario is None else dataclasses.asdict(scenario)
