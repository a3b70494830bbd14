"""Callbacks of a training run: EvalCallback with its VecNormalize statistics, checkpoints,
critic warm-up after a behaviour-cloned start, the scenario curriculum and progress lines."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
)
from stable_baselines3.common.vec_env import VecNormalize, unwrap_vec_normalize

from tether_env.envs.config import RANGE_FIELDS

from .config import split
from .envs import make_eval_env
from .seeds import eval_callback_seed


class FreezeActor(BaseCallback):
    """Keep the actor fixed for the first ``steps`` env steps (critic warm-up after BC)."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = int(steps)
        self._frozen: list = []

    def _on_training_start(self) -> None:
        if self.num_timesteps >= self.steps:
            return
        policy = self.model.policy
        for name, p in policy.named_parameters():
            if p.requires_grad and not ("value" in name or name.startswith(("critic", "qf"))):
                p.requires_grad_(False)
                self._frozen.append(p)

    def _on_rollout_start(self) -> None:
        if self._frozen and self.num_timesteps >= self.steps:
            for p in self._frozen:
                p.requires_grad_(True)
            self._frozen = []

    def _on_step(self) -> bool:
        return True


def save_stats(env, run_dir: Path, stem: str = "vecnormalize") -> None:
    """VecNormalize as SB3 pickle and as plain JSON (mean/var, for the shipped agents)."""
    norm = unwrap_vec_normalize(env)
    if norm is None:
        return
    norm.save(str(run_dir / f"{stem}.pkl"))
    (run_dir / f"{stem}.json").write_text(json.dumps(stats_dict(norm), indent=1))


def stats_dict(norm: VecNormalize) -> dict:
    """Plain observation statistics; identity (mean 0, var 1) when observations are not
    normalised (the v1 configs: SB3 then keeps no ``obs_rms``)."""
    if norm.norm_obs:
        mean, var = norm.obs_rms.mean, norm.obs_rms.var
    else:
        mean = np.zeros(norm.observation_space.shape)
        var = np.ones(norm.observation_space.shape)
    return {
        "obs_mean": mean.tolist(),
        "obs_var": var.tolist(),
        "clip_obs": float(norm.clip_obs),
        "epsilon": float(norm.epsilon),
        "norm_obs": bool(norm.norm_obs),
    }


class StatsCheckpoint(BaseCallback):
    """Save VecNormalize statistics next to each model checkpoint."""

    def __init__(self, save_freq: int, path: Path) -> None:
        super().__init__()
        self.save_freq, self.path = max(1, int(save_freq)), path

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            save_stats(self.training_env, self.path, f"vecnormalize_{self.num_timesteps}_steps")
        return True


class StatsOnNewBest(BaseCallback):
    """Save the VecNormalize statistics that go with EvalCallback's ``best_model.zip``."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        save_stats(self.training_env, self.path, "best_vecnormalize")
        return True


class TaskCurriculum(BaseCallback):
    """Anneal the training env's scenario ranges from easier ones to the task's own.

    ``spec`` maps ``TaskConfig`` range fields to their starting (low, high), plus ``steps``: at
    env step t each bound is (1 - f) start + f nominal with f = min(1, t / steps), set on the
    native vector env (all sub-envs) through ``set_attr("task", ...)`` by :meth:`apply`: once
    before training (the first episodes are drawn when ``learn`` starts, before any callback
    runs) and at every rollout start. EvalCallback and the held-out report always use the task.
    """

    def __init__(self, spec: dict) -> None:
        super().__init__()
        spec = dict(spec)
        if "steps" not in spec:
            raise ValueError(f"curriculum.steps is required (env steps to anneal over), got {spec}")
        self.steps = int(spec.pop("steps"))
        if self.steps < 1:
            raise ValueError(f"curriculum.steps must be >= 1, got {self.steps}")
        unknown = sorted(set(spec) - set(RANGE_FIELDS))
        if unknown:
            raise ValueError(
                f"curriculum: unknown task field(s) {unknown}; valid fields are the task's "
                f"ranges {list(RANGE_FIELDS)} (and steps)"
            )
        self.start = {}
        for k, v in spec.items():
            try:
                pair = tuple(float(x) for x in v)
            except (TypeError, ValueError):
                pair = ()
            if len(pair) != 2:
                raise ValueError(f"curriculum.{k} must be a (low, high) pair, got {v!r}")
            self.start[k] = pair
        self.nominal = None

    def apply(self, env, steps: int) -> None:
        """Set ``env``'s task ranges to those of env step ``steps``."""
        task = env.get_attr("task")[0]
        if self.nominal is None:
            self.nominal = {k: getattr(task, k) for k in self.start}
        f = min(1.0, steps / self.steps)
        ranges = {
            k: tuple(
                (1 - f) * a + f * b for a, b in zip(self.start[k], self.nominal[k], strict=True)
            )
            for k in self.start
        }
        env.set_attr("task", replace(task, **ranges))

    def _on_rollout_start(self) -> None:
        self.apply(self.training_env, self.num_timesteps)

    def _on_step(self) -> bool:
        return True


class ProgressLines(BaseCallback):
    """A line every ``interval_s`` seconds (steps of the run's budget ``total``, steps/s, the latest
    EvalCallback success): the progress display when stdout is not a terminal (a log file, CI),
    where a bar shows nothing."""

    def __init__(self, total: int, interval_s: float = 30.0, evaluator=None, stream=None) -> None:
        super().__init__()
        self.total, self.interval_s, self.evaluator = int(total), float(interval_s), evaluator
        self.stream = stream
        self._start = self._last = 0.0
        self._steps0 = 0

    def _on_training_start(self) -> None:
        self._start = self._last = time.time()
        self._steps0 = self.num_timesteps

    def _on_step(self) -> bool:
        now = time.time()
        if now - self._last >= self.interval_s:
            self._last = now
            print(self.line(now), file=self.stream or sys.stdout, flush=True)
        return True

    def line(self, now: float) -> str:
        done = self.num_timesteps
        rate = (done - self._steps0) / max(now - self._start, 1e-9)
        successes = getattr(self.evaluator, "evaluations_successes", None) or []
        latest = f"{100 * np.mean(successes[-1]):.1f} %" if successes else "none yet"
        return (
            f"[train] {done:,}/{self.total:,} steps ({100 * done / max(self.total, 1):.0f} %), "
            f"{rate:,.0f} steps/s, {now - self._start:.0f} s, latest eval success {latest}"
        )


def callbacks(
    config: dict, env, run_dir: Path, progress_lines: bool = False, resumed_at: int = 0
) -> CallbackList:
    """EvalCallback, checkpoints and the configured extras; ``resumed_at`` (env steps of the
    model a resume starts from) keeps the EvalCallback history up to that step."""
    hp = config["hyperparams"]
    run, _ = split(hp)
    n_envs = hp["n_envs"]
    eval_env = make_eval_env(
        config["env_id"],
        hp["n_eval_envs"],
        eval_callback_seed(config["seed"]),
        run,
        hp.get("gamma"),
    )
    per_env = lambda steps: max(1, int(steps) // n_envs)  # noqa: E731 - SB3 counts calls
    (run_dir / "checkpoints").mkdir(parents=True, exist_ok=True)
    evaluator = EvalCallback(
        eval_env,
        n_eval_episodes=hp["n_eval_episodes"],
        eval_freq=per_env(hp["eval_freq"]),
        log_path=str(run_dir),
        best_model_save_path=str(run_dir),
        deterministic=True,
        verbose=0,
        callback_on_new_best=StatsOnNewBest(run_dir),
    )
    if resumed_at:
        restore_eval_history(evaluator, run_dir / "evaluations.npz", resumed_at)
    cbs = [
        evaluator,
        CheckpointCallback(per_env(hp["save_freq"]), str(run_dir / "checkpoints"), "model"),
        StatsCheckpoint(per_env(hp["save_freq"]), run_dir / "checkpoints"),
    ]
    if hp.get("freeze_actor_steps"):
        cbs.append(FreezeActor(hp["freeze_actor_steps"]))
    if hp.get("curriculum"):
        curriculum = TaskCurriculum(hp["curriculum"])
        curriculum.apply(env, resumed_at)  # before learn() draws the first episodes
        cbs.append(curriculum)
    if progress_lines:
        cbs.append(ProgressLines(hp["n_timesteps"], evaluator=evaluator))
    return CallbackList(cbs)


def restore_eval_history(evaluator: EvalCallback, path: Path, upto: int) -> None:
    """Reload the EvalCallback results of ``path`` up to env step ``upto`` (the resumed
    checkpoint), so the resumed callback appends to them and its best-model bar is their best
    mean return; later results (after the checkpoint, from the interrupted attempt) are dropped."""
    if not path.is_file():
        return
    data = np.load(path)
    keep = [i for i, t in enumerate(data["timesteps"]) if t <= upto]
    evaluator.evaluations_timesteps = [int(data["timesteps"][i]) for i in keep]
    evaluator.evaluations_results = [data["results"][i].tolist() for i in keep]
    evaluator.evaluations_length = [data["ep_lengths"][i].tolist() for i in keep]
    if "successes" in data:
        evaluator.evaluations_successes = [data["successes"][i].tolist() for i in keep]
    if keep:
        evaluator.best_mean_reward = max(float(np.mean(r)) for r in evaluator.evaluations_results)
