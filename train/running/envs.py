"""Training and EvalCallback envs: native vector env -> SB3 adapter -> spawned sub-env seeds ->
truncated starts and failure replay (training, if configured) -> whole-episode monitor ->
residual -> VecNormalize."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor, VecNormalize

from agents.residual import ResidualSpec, ResidualVecEnv
from tether_env.envs.sb3 import TetherSB3VecEnv

from .replay import FailureReplay
from .seeds import sub_env_seeds


class SpawnedSeeds(VecEnvWrapper):
    """Seed sub-env i from the ``first + i``-th child of ``SeedSequence(seed)``
    (:func:`train.running.seeds.sub_env_seeds`) whenever the env is seeded with an int ``seed``.

    SB3 models reseed their env with their own int seed (``set_random_seed`` calls
    ``env.seed(seed)``), which the plain adapter would turn into the overlapping streams
    seed + i; this wrapper is why a run's streams stay disjoint from every other run's.
    """

    def __init__(self, venv: VecEnv, first: int = 0) -> None:
        super().__init__(venv)
        self.first = int(first)

    def seed(self, seed: int | list[int] | None = None):
        """An int: this run's spawned children; a list of one seed per sub-env (ARS's paired
        scenarios, :mod:`agents.ars`): those seeds."""
        if seed is None or isinstance(seed, (list, tuple)):
            return self.venv.seed(seed)
        return self.venv.seed(sub_env_seeds(seed, self.num_envs, self.first))

    def reset(self) -> np.ndarray:
        return self.venv.reset()

    def step_wait(self):
        return self.venv.step_wait()


class TruncatedStarts(VecEnvWrapper):
    """Over-sample episode starts: the first ``round(share x num_envs)`` sub-envs end every
    episode after ``steps`` steps as a time-limit truncation, and start a fresh one.

    A start state is about 1/900 of a full v2 episode's samples (~0.11 %); with a share s of the
    sub-envs cut at K steps it is ``s / K + (1 - s) / 900`` of each rollout: 0.84 % at s = 0.5,
    K = 64, 7.5x the uncut share (:func:`start_share`). SB3 bootstraps a truncated episode from
    ``info["terminal_observation"]`` (``TimeLimit.truncated``), so the value targets stay those of
    the full task: the task itself is unchanged (training side only, never in evaluation).

    A cut's info carries ``CUT_KEY`` (and ``is_success`` False): :class:`WholeEpisodeMonitor` leaves
    cut episodes out of the training episode statistics (``rollout/ep_*``,
    ``rollout/success_rate``), and :func:`fit_reward_scale_on` fits ``VecNormalize``'s reward
    scale on the rows that run whole episodes only, so both describe the task, not the cuts.
    """

    CUT_KEY = "truncated_start"

    def __init__(self, venv: VecEnv, share: float, steps: int) -> None:
        super().__init__(venv)
        n = venv.num_envs
        cut = round(float(share) * n)
        if not 0.0 < float(share) < 1.0 or not 1 <= cut < n:
            raise ValueError(
                f"truncated_starts.share must lie in (0, 1) and cut between 1 and {n - 1} of the "
                f"{n} sub-envs (at least one must run whole episodes), got {share!r} "
                f"(round(share x {n}) = {cut})"
            )
        if int(steps) < 1:
            raise ValueError(f"truncated_starts.steps must be >= 1, got {steps!r}")
        self.cut = np.zeros(n, dtype=np.bool_)
        self.cut[:cut] = True
        self.steps = int(steps)
        self.count = np.zeros(n, dtype=np.int64)

    def reset(self) -> np.ndarray:
        self.count[:] = 0
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self.count += 1
        self.count[dones] = 0
        due = self.cut & (self.count >= self.steps)
        if due.any():
            fresh = self.venv.unwrapped.reset_subset(due)
            for i in np.flatnonzero(due):
                infos[i] = {
                    **infos[i],
                    "terminal_observation": obs[i].copy(),
                    "TimeLimit.truncated": True,
                    "is_success": False,
                    self.CUT_KEY: True,
                }
            obs = obs.copy()
            obs[due] = fresh[due]
            dones = dones | due
            self.count[due] = 0
        return obs, rewards, dones, infos


def start_share(share: float, steps: int, episode_steps: int = 900) -> float:
    """Fraction of a rollout's samples that are episode starts when ``share`` of the sub-envs
    are cut at ``steps`` and the others run ``episode_steps``-step episodes."""
    return share / steps + (1.0 - share) / episode_steps


class WholeEpisodeMonitor(VecMonitor):
    """``VecMonitor`` that logs whole episodes only: an episode ended by a
    :class:`TruncatedStarts` cut gets no ``info["episode"]`` (SB3 builds ``rollout/ep_*`` from
    those) and carries no ``is_success`` (``rollout/success_rate``)."""

    def step_wait(self):
        obs, rewards, dones, infos = super().step_wait()
        for info in infos:
            if info.get(TruncatedStarts.CUT_KEY):
                info.pop("episode", None)
                info.pop("is_success", None)
        return obs, rewards, dones, infos


class ReseedOnReset(VecEnvWrapper):
    """Reseed the wrapped env with the same seed at every ``reset()``.

    ``EvalCallback`` resets its env before each evaluation; with this wrapper every evaluation
    sees the same scenarios, so ``evaluations.npz`` is comparable across checkpoints.
    """

    def __init__(self, venv: VecEnv, seed: int) -> None:
        super().__init__(venv)
        self.fixed_seed = int(seed)

    def reset(self) -> np.ndarray:
        self.venv.seed(self.fixed_seed)
        obs = self.venv.reset()
        # the scenarios of the episodes this reset starts (a row that ends at its first step has
        # its successor's in reset_infos by the time a callback sees the end)
        self.reset_scenarios = [info.get("scenario") for info in self.venv.unwrapped.reset_infos]
        return obs

    def step_wait(self):
        return self.venv.step_wait()


class Passthrough(VecEnvWrapper):
    """A layer that changes nothing. SB3's ``sync_envs_normalization`` (EvalCallback's copy of the
    VecNormalize statistics) walks the training and eval chains in lockstep and needs as many
    layers in the eval chain as above the training chain's base: the eval env carries one of
    these for each training-only layer (:class:`TruncatedStarts`, :class:`FailureReplay`) beyond
    the one its own :class:`ReseedOnReset` stands for."""

    def reset(self) -> np.ndarray:
        return self.venv.reset()

    def step_wait(self):
        return self.venv.step_wait()


def training_only_layers(run: dict) -> int:
    """How many layers the training env has that the eval env has not."""
    return sum(bool(run.get(key)) for key in ("truncated_starts", "failure_replay"))


class FrozenRunningMeanStd(RunningMeanStd):
    """Running statistics that no longer update (observation statistics fixed after a warm start:
    a behaviour-cloned actor only works on inputs normalised as during cloning)."""

    def update(self, arr: np.ndarray) -> None:
        return None


def freeze_obs_stats(norm: VecNormalize) -> None:
    """Stop updating ``norm``'s observation statistics (reward statistics keep updating)."""
    frozen = FrozenRunningMeanStd(shape=norm.obs_rms.mean.shape)
    frozen.mean, frozen.var, frozen.count = norm.obs_rms.mean, norm.obs_rms.var, norm.obs_rms.count
    norm.obs_rms = frozen


def make_raw_env(
    env_id: str,
    n_envs: int,
    seed: int,
    env_kwargs: dict | None = None,
    residual: dict | None = None,
    first: int = 0,
    truncated_starts: dict | None = None,
    failure_replay: dict | None = None,
) -> VecEnv:
    """Vector env (with episode statistics for the logger), residual wrapper if configured;
    sub-env i seeded from child ``first + i`` of ``SeedSequence(seed)``; ``truncated_starts``
    (``{share, steps}``, training only): :class:`TruncatedStarts`; ``failure_replay``
    (``{share, capacity}``, training only): :class:`.replay.FailureReplay`, its draws seeded
    from ``seed`` (stream ``first``, so a resume draws afresh)."""
    venv: VecEnv = TetherSB3VecEnv(env_id, num_envs=n_envs, **(env_kwargs or {}))
    venv = SpawnedSeeds(venv, first)
    venv.seed(seed)
    if truncated_starts:
        venv = TruncatedStarts(venv, **truncated_starts)
    if failure_replay:
        venv = FailureReplay(venv, **failure_replay, seed=seed, stream=first)
    venv = WholeEpisodeMonitor(venv, info_keywords=("is_success",))
    if residual:
        venv = ResidualVecEnv(venv, ResidualSpec(**residual))
    return venv


def normalize_kwargs(normalize: Any, gamma: float | None) -> dict | None:
    """VecNormalize kwargs from the config's ``normalize`` (bool or dict); None: not normalised."""
    if not normalize:
        return None
    kwargs = dict(normalize) if isinstance(normalize, dict) else {}
    if gamma is not None:
        kwargs.setdefault("gamma", gamma)
    return kwargs


def make_train_env(
    env_id: str,
    n_envs: int,
    seed: int,
    run: dict,
    gamma: float | None,
    stats_path: str | None = None,
    first: int = 0,
) -> VecEnv:
    """The training env; loads VecNormalize statistics from ``stats_path`` when resuming (then
    ``first`` > 0 starts a fresh block of seed children, see :mod:`train.running.seeds`)."""
    venv = make_raw_env(
        env_id,
        n_envs,
        seed,
        run.get("env_kwargs"),
        run.get("residual"),
        first,
        run.get("truncated_starts"),
        run.get("failure_replay"),
    )
    kwargs = normalize_kwargs(run.get("normalize"), gamma)
    if kwargs is None:
        return venv
    if stats_path:  # a fitted RowRunningMeanStd comes back with its rows
        venv = VecNormalize.load(stats_path, venv)
        venv.training = True
        return venv
    # The reward scale is fitted on every row's return accumulator, the cut rows' partial returns
    # included, on purpose: fitted on the whole-episode rows only, the scale grew from 166 to 230
    # at 2M steps and PPO's eval success at 3M fell from 66 % to 0 %
    # (Deploy-v2, StartStdPolicy, seed 537308; docs/results.md).
    return VecNormalize(venv, **kwargs)


def make_eval_env(env_id: str, n_envs: int, seed: int, run: dict, gamma: float | None) -> VecEnv:
    """EvalCallback env: same wrappers, fixed seeds, VecNormalize(training=False,
    norm_reward=False).

    The env kwargs' reward weights are dropped: the callback scores the task's own reward, so
    runs with shaped rewards stay comparable.
    """
    env_kwargs = {k: v for k, v in (run.get("env_kwargs") or {}).items() if k != "reward"}
    venv = make_raw_env(env_id, n_envs, seed, env_kwargs, run.get("residual"))
    for _ in range(training_only_layers(run) - 1):
        venv = Passthrough(venv)
    venv = ReseedOnReset(venv, seed)
    kwargs = normalize_kwargs(run.get("normalize"), gamma)
    if kwargs is None:
        return venv
    kwargs.update(training=False, norm_reward=False)
    return VecNormalize(venv, **kwargs)
