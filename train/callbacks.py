"""Callbacks of a training run: EvalCallback with its VecNormalize statistics, its history and
failure taxonomy, checkpoints, critic warm-up after a behaviour-cloned start, the scenario
curriculum and progress lines."""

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
from stable_baselines3.common.vec_env import (
    VecEnv,
    VecEnvWrapper,
    VecNormalize,
    unwrap_vec_normalize,
)

from agents.pretrained import stats_dict
from tether_env.envs.config import RANGE_FIELDS
from tether_env.evaluation import FAILURE_CLASSES, episode_outcome

from .config import split
from .envs import make_eval_env
from .rundir import CHECKPOINT_PREFIX, EVALUATIONS_FILE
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


class EpisodeOutcomes(VecEnvWrapper):
    """Records the outcome of every episode of the EvalCallback env since its last reset: return
    and length (VecMonitor's ``info["episode"]``, as ``evaluate_policy`` counts them), success and
    the failure-taxonomy fields of :func:`tether_env.evaluation.episode_outcome` (the first slack
    step from the per-step ``info["cost"]``; targets and tolerance from the task, as the
    EvalCallback env takes no reset options)."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        task = venv.get_attr("task")[0]
        self.targets = np.asarray(task.final_lengths_m, dtype=float)
        self.tolerance = float(task.success_length_tolerance)
        self.episodes: list[dict] = []

    def reset(self) -> np.ndarray:
        self.episodes = []
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._first_slack = np.full(self.num_envs, -1)
        self._returns = np.zeros(self.num_envs)
        self._done_in_env = np.zeros(self.num_envs, dtype=np.int64)
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self._returns += rewards
        for i, info in enumerate(infos):
            if self._first_slack[i] < 0 and info.get("cost", 0.0) > 0.0:
                self._first_slack[i] = self._steps[i]
            self._steps[i] += 1
            if dones[i]:
                self._ended(i, info)
        return obs, rewards, dones, infos

    def _ended(self, i: int, info: dict) -> None:
        monitor = info.get("episode", {})
        end = {
            "is_success": bool(info["is_success"]),
            "termination_reason": info["termination_reason"],
        }
        self.episodes.append(
            {
                "env": i,
                "index_in_env": int(self._done_in_env[i]),
                "return": float(monitor.get("r", self._returns[i])),
                "length": int(monitor.get("l", self._steps[i])),
                **end,
                **episode_outcome(
                    end, self._first_slack[i], info["final_lengths_m"], self.targets, self.tolerance
                ),
            }
        )
        self._done_in_env[i] += 1
        self._steps[i], self._first_slack[i], self._returns[i] = 0, -1, 0.0

    def counted(self, n_episodes: int) -> list[dict]:
        """The episodes ``evaluate_policy(n_eval_episodes=n_episodes)`` scored, in its order: the
        first (n_episodes + i) // num_envs episodes of sub-env i, in the order they ended."""
        targets = [(n_episodes + i) // self.num_envs for i in range(self.num_envs)]
        return [e for e in self.episodes if e["index_in_env"] < targets[e["env"]]]


def record_outcomes(eval_env: VecEnv) -> tuple[VecEnv, EpisodeOutcomes]:
    """``eval_env`` with an :class:`EpisodeOutcomes` recorder, and the recorder. It goes below a
    VecNormalize: ``sync_envs_normalization`` walks the training and eval wrapper chains in step,
    so the VecNormalize must stay on top."""
    if isinstance(eval_env, VecNormalize):
        eval_env.venv = recorder = EpisodeOutcomes(eval_env.venv)
        return eval_env, recorder
    recorder = EpisodeOutcomes(eval_env)
    return recorder, recorder


class EvalHistory(BaseCallback):
    """EvalCallback's ``callback_after_eval``: keeps the history of every evaluation (env steps,
    returns, lengths, successes, wall-clock seconds of training, failure counts per class of
    ``FAILURE_CLASSES``) from the
    :class:`EpisodeOutcomes` of the eval env, writes it to ``path`` (``evaluations.npz``, SB3's
    keys plus ``fail_<class>``) and logs ``eval/fail_<class>`` (counts) and
    ``eval/fail_<class>_share`` (of the evaluation's episodes) at the evaluation's step.
    EvalCallback itself logs ``eval/success_rate`` (from ``info["is_success"]``); a resumed run
    seeds the history from the file (:meth:`restore`)."""

    KEYS = ("timesteps", "results", "ep_lengths", "successes", "wall_s")

    def __init__(self, outcomes: EpisodeOutcomes, n_eval_episodes: int, path: Path) -> None:
        super().__init__()
        self.outcomes, self.n_eval_episodes, self.path = outcomes, int(n_eval_episodes), path
        self.history: dict[str, list] = {k: [] for k in (*self.KEYS, *self.failure_keys())}
        self._wall0 = 0.0  # the wall-clock seconds of training before this attempt (a resume)
        self._start = time.time()  # built just before learn(); wall_s counts evaluations too

    @staticmethod
    def failure_keys() -> list[str]:
        return [f"fail_{c}" for c in FAILURE_CLASSES]

    @property
    def evaluations_successes(self) -> list:
        return self.history["successes"]

    def restore(self, upto: int) -> float:
        """Seed the history with the file's evaluations up to env step ``upto`` (the resumed
        checkpoint; later ones, from the interrupted attempt, are dropped); returns their best
        mean return (-inf for none), EvalCallback's best-model bar."""
        if not self.path.is_file():
            return -np.inf
        data = np.load(self.path)
        keep = [i for i, t in enumerate(data["timesteps"]) if t <= upto]
        for key in self.history:
            if key in data:
                self.history[key] = [data[key][i].tolist() for i in keep]
        self._wall0 = max(self.history["wall_s"], default=0.0)
        results = self.history["results"]
        return max((float(np.mean(r)) for r in results), default=-np.inf)

    def _on_step(self) -> bool:
        episodes = self.outcomes.counted(self.n_eval_episodes)
        returns = [e["return"] for e in episodes]
        # the recorder must have seen the episodes EvalCallback scored (its public last mean;
        # float32 sums on one side, so to float32 precision)
        if len(episodes) != self.n_eval_episodes or not np.isclose(
            np.mean(returns), self.parent.last_mean_reward, rtol=1e-6, atol=1e-6
        ):
            raise RuntimeError(
                f"EvalHistory: the recorded episodes (n = {len(episodes)}, mean return "
                f"{np.mean(returns) if returns else float('nan')}) are not those EvalCallback "
                f"scored (n = {self.n_eval_episodes}, mean {self.parent.last_mean_reward})"
            )
        failures = [e["failure"] for e in episodes]
        self.history["timesteps"].append(int(self.num_timesteps))
        self.history["results"].append(returns)
        self.history["ep_lengths"].append([e["length"] for e in episodes])
        self.history["successes"].append([e["is_success"] for e in episodes])
        self.history["wall_s"].append(self._wall0 + time.time() - self._start)
        for c, key in zip(FAILURE_CLASSES, self.failure_keys(), strict=True):
            count = failures.count(c)
            self.history[key].append(count)
            self.logger.record(f"eval/{key}", count)
            self.logger.record(f"eval/{key}_share", count / len(episodes))
        self.logger.dump(self.num_timesteps)  # EvalCallback dumped its own keys at this step
        np.savez(self.path, **{k: np.asarray(v) for k, v in self.history.items()})
        return True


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
    eval_env, outcomes = record_outcomes(eval_env)
    history = EvalHistory(outcomes, hp["n_eval_episodes"], run_dir / EVALUATIONS_FILE)
    evaluator = EvalCallback(
        eval_env,
        n_eval_episodes=hp["n_eval_episodes"],
        eval_freq=per_env(hp["eval_freq"]),
        log_path=None,  # the history (evaluations.npz) is EvalHistory's
        best_model_save_path=str(run_dir),
        deterministic=True,
        verbose=0,
        callback_on_new_best=StatsOnNewBest(run_dir),
        callback_after_eval=history,
    )
    if resumed_at:
        evaluator.best_mean_reward = history.restore(resumed_at)
    cbs = [
        evaluator,
        CheckpointCallback(
            per_env(hp["save_freq"]),
            str(run_dir / "checkpoints"),
            CHECKPOINT_PREFIX,
            save_vecnormalize=True,
        ),
    ]
    if hp.get("freeze_actor_steps"):
        cbs.append(FreezeActor(hp["freeze_actor_steps"]))
    if hp.get("curriculum"):
        curriculum = TaskCurriculum(hp["curriculum"])
        curriculum.apply(env, resumed_at)  # before learn() draws the first episodes
        cbs.append(curriculum)
    if progress_lines:
        cbs.append(ProgressLines(hp["n_timesteps"], evaluator=history))
    return CallbackList(cbs)
