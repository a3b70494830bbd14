"""Callbacks of a training run: EvalCallback with its VecNormalize statistics, its history and
failure taxonomy (:class:`RunEvaluator`), checkpoints, critic warm-up after a behaviour-cloned
start, the scenario and stiffness curricula and progress lines."""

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
from stable_baselines3.common.vec_env import VecEnvWrapper, unwrap_vec_normalize

from agents.pretrained import stats_dict
from tether_env.envs.config import RANGE_FIELDS
from tether_env.evaluation import FAILURE_CLASSES, EpisodeTally, episode_outcome

from .config import split
from .envs import ReseedOnReset, make_eval_env
from .rundir import CHECKPOINT_PREFIX, EVALUATIONS_FILE
from .seeds import eval_callback_seed
from .stiffness import StiffnessCurriculum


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
    success of ``evaluator``, a :class:`RunEvaluator`): the progress display when stdout is not a
    terminal (a log file, CI), where a bar shows nothing."""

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


class EvalHistory:
    """The history of a run's evaluations, written to ``path`` (``evaluations.npz``) after each:
    SB3's keys (env steps, returns, lengths, successes), ``wall_s`` (seconds of training) and
    ``fail_<class>`` (failure counts per class of ``FAILURE_CLASSES``). A resumed run seeds it
    from the file (:meth:`restore`)."""

    KEYS = ("timesteps", "results", "ep_lengths", "successes", "wall_s")
    FAILURE_KEYS = tuple(f"fail_{c}" for c in FAILURE_CLASSES)

    def __init__(self, path: Path) -> None:
        self.path = path
        self.columns: dict[str, list] = {k: [] for k in (*self.KEYS, *self.FAILURE_KEYS)}
        self._wall0 = 0.0  # the wall-clock seconds of training before this attempt (a resume)
        self._start = time.time()  # built just before learn(); wall_s counts evaluations too

    def restore(self, upto: int) -> float:
        """Seed the history with the file's evaluations up to env step ``upto`` (the resumed
        checkpoint; later ones, from the interrupted attempt, are dropped); returns their best
        mean return (-inf for none), EvalCallback's best-model bar."""
        if not self.path.is_file():
            return -np.inf
        data = np.load(self.path)
        keep = [i for i, t in enumerate(data["timesteps"]) if t <= upto]
        for key in self.columns:
            if key in data:
                self.columns[key][:] = [data[key][i].tolist() for i in keep]  # in place
        self._wall0 = max(self.columns["wall_s"], default=0.0)
        return max((float(np.mean(r)) for r in self.columns["results"]), default=-np.inf)

    def append(self, timesteps: int, episodes: list[dict]) -> dict[str, int]:
        """Add the evaluation at env step ``timesteps`` of ``episodes`` (:class:`RunEvaluator`'s)
        and write the file; returns the failure counts by key."""
        failures = [e["failure"] for e in episodes]
        counts = {
            key: failures.count(c)
            for c, key in zip(FAILURE_CLASSES, self.FAILURE_KEYS, strict=True)
        }
        row = {
            "timesteps": int(timesteps),
            "results": [e["return"] for e in episodes],
            "ep_lengths": [e["length"] for e in episodes],
            "successes": [e["is_success"] for e in episodes],
            "wall_s": self._wall0 + time.time() - self._start,
            **counts,
        }
        for key, value in row.items():
            self.columns[key].append(value)
        np.savez(self.path, **{k: np.asarray(v) for k, v in self.columns.items()})
        return counts


class RunEvaluator(EvalCallback):
    """SB3's EvalCallback that also classifies every episode it scores.

    ``evaluate_policy`` calls :meth:`_log_success_callback` (EvalCallback's hook) at each step of
    each episode it counts, with that step's info; this override keeps each row's first slack
    step (:class:`tether_env.evaluation.EpisodeTally`) and, at every counted end, the episode's
    return and length (as ``evaluate_policy`` counts them), success and failure class
    (:func:`tether_env.evaluation.episode_outcome`; the tolerance from the task, the targets the
    episode's own, from its scenario in the env's ``reset_infos``: a reconfiguration draws them
    per reset). After each evaluation it appends them to its
    :class:`EvalHistory` (``history_path``), logs ``eval/fail_<class>`` (counts) and
    ``eval/fail_<class>_share`` at the evaluation's step (EvalCallback logs
    ``eval/success_rate``; its ``evaluations_*`` lists are the history's columns) and calls
    each of ``on_evaluation`` with itself (the sweep's Tune report). Other keyword arguments are
    EvalCallback's (its ``log_path`` is the history's).
    """

    def __init__(self, eval_env, history_path: Path, on_evaluation=(), **kwargs) -> None:
        super().__init__(eval_env, log_path=None, **kwargs)
        self.history = EvalHistory(history_path)
        # EvalCallback's public lists, filled as with a log_path: the history's own columns
        columns = self.history.columns
        self.evaluations_timesteps = columns["timesteps"]
        self.evaluations_results = columns["results"]
        self.evaluations_length = columns["ep_lengths"]
        self.evaluations_successes = columns["successes"]
        self.on_evaluation = tuple(on_evaluation)
        task = self.eval_env.get_attr("task")[0]
        self.tolerance = float(task.success_length_tolerance)
        self.episodes: list[dict] = []  # those of the evaluation in progress
        self._tally = EpisodeTally(self.eval_env.num_envs)
        self._targets: np.ndarray | None = None  # (n_envs, 3): each row's episode in progress

    def _episode_targets(self) -> np.ndarray:
        """(n_envs, 3) the target lengths [m] of the episodes the env's rows have started last:
        their scenarios in its ``reset_infos``."""
        infos = self.eval_env.unwrapped.reset_infos
        return np.array([info["scenario"].final_lengths_m for info in infos], dtype=float)

    def _reset_targets(self, ended_at_once: bool) -> np.ndarray:
        """(n_envs, 3) the target lengths [m] of the episodes the evaluation's reset started:
        recorded by the eval env's :class:`ReseedOnReset`, since a row that ends at its first step
        (task v1 ends at slack) already holds its successor's scenario in ``reset_infos``."""
        env = self.eval_env
        while isinstance(env, VecEnvWrapper):
            if isinstance(env, ReseedOnReset):
                return np.array([s.final_lengths_m for s in env.reset_scenarios], dtype=float)
            env = env.venv
        if ended_at_once:
            raise RuntimeError(
                "an evaluation episode ended at its first step, and the eval env has no "
                "ReseedOnReset to tell its targets"
            )
        return self._episode_targets()

    def _log_success_callback(self, locals_: dict, globals_: dict) -> None:
        super()._log_success_callback(locals_, globals_)
        i, info = locals_["i"], locals_["info"]
        if self._targets is None:  # the evaluation's first step: the reset's episodes
            self._targets = self._reset_targets(np.any(locals_["dones"]))
        self._tally.add(i, locals_["reward"], info.get("cost", 0.0))
        if not locals_["done"]:
            return
        targets = self._targets[i].copy()
        self._targets[i] = self._episode_targets()[i]  # the row's next episode, reset already
        monitor = info.get("episode")
        if monitor is not None or not locals_["is_monitor_wrapped"]:  # evaluate_policy counts it
            end = {
                "is_success": bool(info["is_success"]),
                "termination_reason": info["termination_reason"],
            }
            first_slack, lengths = self._tally.first_slack[i], info["final_lengths_m"]
            outcome = episode_outcome(end, first_slack, lengths, targets, self.tolerance)
            counted = (monitor["r"], monitor["l"]) if monitor is not None else None
            ret, length = counted or (self._tally.returns[i], self._tally.steps[i])
            self.episodes.append({"return": float(ret), "length": int(length), **end, **outcome})
        self._tally.restart(i)

    def _on_step(self) -> bool:
        continue_training = super()._on_step()
        if self.episodes:  # an evaluation ran
            counts = self.history.append(self.num_timesteps, self.episodes)
            for key, count in counts.items():
                self.logger.record(f"eval/{key}", count)
                self.logger.record(f"eval/{key}_share", count / len(self.episodes))
            self.logger.dump(self.num_timesteps)  # EvalCallback dumped its own keys at this step
            self.episodes = []
            self._tally = EpisodeTally(self.eval_env.num_envs)  # evaluate_policy resets the env
            self._targets = None
            for hook in self.on_evaluation:
                hook(self)
        return continue_training


def callbacks(
    config: dict,
    env,
    run_dir: Path,
    progress_lines: bool = False,
    resumed_at: int = 0,
    on_evaluation=(),
) -> CallbackList:
    """EvalCallback (:class:`RunEvaluator`), checkpoints and the configured extras; ``resumed_at``
    (env steps of the model a resume starts from) keeps the evaluation history up to that step;
    ``on_evaluation``: functions called with the evaluator after each of its evaluations."""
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
    evaluator = RunEvaluator(
        eval_env,
        run_dir / EVALUATIONS_FILE,
        on_evaluation,
        n_eval_episodes=hp["n_eval_episodes"],
        eval_freq=per_env(hp["eval_freq"]),
        best_model_save_path=str(run_dir),
        deterministic=True,
        verbose=0,
        callback_on_new_best=StatsOnNewBest(run_dir),
    )
    if resumed_at:
        evaluator.best_mean_reward = evaluator.history.restore(resumed_at)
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
    if hp.get("stiffness_curriculum"):
        stiffening = StiffnessCurriculum(hp["stiffness_curriculum"])
        stiffening.apply(env, resumed_at)  # before learn() draws the first episodes
        cbs.append(stiffening)
    if progress_lines:
        cbs.append(ProgressLines(hp["n_timesteps"], evaluator=evaluator))
    return CallbackList(cbs)
