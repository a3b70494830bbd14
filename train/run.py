"""One training run: resolve config -> build envs -> (warm start) -> learn -> save -> report.

Run directory layout (``RUN_DIR``)::

    config.yml            resolved hyperparameters (+ env id, algo, seed, timesteps)
    command.txt           every command line that wrote to this run (train, then resumes)
    run.json              seed, git revision, library versions, seed ranges, wall time
    model.zip             final model            vecnormalize.pkl / .json  its obs statistics
    best_model.zip        EvalCallback's best    evaluations.npz           EvalCallback results
    checkpoints/          periodic model + VecNormalize checkpoints (``--resume`` starts from
                          the latest one, or from model.zip, and trains to the budget)
    tb/                   TensorBoard logs
    report/               held-out evaluation vs the baselines (results.md, results.json, *.png)
"""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
)
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecNormalize, unwrap_vec_normalize

from agents.pretrained import stats_for
from tether_env import DEFAULT_ENV_ID

from . import bc
from .config import PROVENANCE, check_provenance, load_hyperparams, schedule, split, to_yaml
from .envs import freeze_obs_stats, make_eval_env, make_train_env
from .seeds import HELD_OUT_SEED, check_train_seed, eval_callback_seed, sub_env_seeds

ALGO_CLASSES = {
    "ppo": PPO,
    "sac": SAC,
    "td3": TD3,
    "residual_ppo": PPO,
    "bc_ppo": PPO,
    "bc_sac": SAC,
}
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
DEFAULTS = {
    "n_envs": 16,
    "policy": "MlpPolicy",
    "normalize": True,
    "eval_freq": 200_000,
    "n_eval_episodes": 32,
    "n_eval_envs": 32,
    "save_freq": 1_000_000,
    "report_episodes": 200,
}
MODEL_FILE = "model.zip"
CHECKPOINT_NAME = re.compile(r"model_(\d+)_steps\.zip")


@dataclass
class RunSpec:
    """What to train (CLI options; None = take it from the config)."""

    env_id: str = DEFAULT_ENV_ID
    algo: str = "ppo"
    timesteps: int | None = None
    seed: int = 0
    n_envs: int | None = None
    config_file: str | None = None
    out: str | None = None
    progress_bar: bool = True
    report: bool = True
    verbose: int = 1


def git_revision() -> dict:
    """Commit hash and whether the work tree is dirty (None outside a git checkout)."""
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str | None:
        try:
            return subprocess.run(
                ["git", *args], cwd=root, capture_output=True, text=True, timeout=10, check=True
            ).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return None

    status = git("status", "--porcelain", "--untracked-files=no")
    return {
        "commit": git("rev-parse", "HEAD"),
        "dirty": bool(status) if status is not None else None,
    }


def resolve(spec: RunSpec) -> dict:
    """The full config of a run: YAML entry + CLI overrides + bookkeeping defaults."""
    hp = {**DEFAULTS, **load_hyperparams(spec.algo, spec.env_id, spec.config_file)}
    if spec.n_envs is not None:
        hp["n_envs"] = int(spec.n_envs)
    if spec.timesteps is not None:
        hp["n_timesteps"] = int(spec.timesteps)
    if "n_timesteps" not in hp:
        raise ValueError(
            f"no n_timesteps for {spec.env_id!r} in the {spec.algo} config; pass --timesteps"
        )
    if spec.algo == "residual_ppo" and not hp.get("residual"):
        hp["residual"] = {"base": "damper", "scale": 0.2}
    check_train_seed(spec.seed)
    return {
        "env_id": spec.env_id,
        "algo": spec.algo,
        "seed": int(spec.seed),
        "from_scratch": check_provenance(spec.algo, hp),
        "hyperparams": hp,
    }


def default_run_dir(env_id: str, algo: str, seed: int) -> Path:
    name = env_id.split("/")[-1]
    return Path("runs") / algo / f"{name}_s{seed}_{time.strftime('%Y%m%d-%H%M%S')}"


def build_model(config: dict, env, run_dir: Path):
    """A fresh SB3 model from a resolved config."""
    run, algo_kwargs = split(config["hyperparams"])
    algo_kwargs = dict(algo_kwargs)
    for key in SCHEDULE_KEYS:
        if key in algo_kwargs:
            algo_kwargs[key] = schedule(algo_kwargs[key])
    noise_std = algo_kwargs.pop("action_noise_std", None)
    if noise_std:
        dim = env.action_space.shape[0]
        algo_kwargs["action_noise"] = NormalActionNoise(np.zeros(dim), noise_std * np.ones(dim))
    cls = ALGO_CLASSES[config["algo"]]
    return cls(
        run.get("policy", "MlpPolicy"),
        env,
        seed=config["seed"],
        device="cpu",
        policy_kwargs=run.get("policy_kwargs") or None,
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **algo_kwargs,
    )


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
        self.steps = int(spec.pop("steps"))
        if self.steps < 1:
            raise ValueError(f"curriculum.steps must be >= 1, got {self.steps}")
        self.start = {k: tuple(float(x) for x in v) for k, v in spec.items()}
        self.nominal = None

    def apply(self, env, steps: int) -> None:
        """Set ``env``'s task ranges to those of env step ``steps``."""
        task = env.get_attr("task")[0]
        if self.nominal is None:
            unknown = sorted(k for k in self.start if not hasattr(task, k))
            if unknown:
                raise ValueError(f"curriculum: unknown task field(s) {unknown}")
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


def append_command(run_dir: Path, argv: list[str] | None = None) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    argv = sys.argv[1:] if argv is None else argv
    with open(run_dir / "command.txt", "a") as f:
        f.write(shlex.join(["python", "-m", "train", *argv]) + "\n")


def update_metadata(run_dir: Path, config: dict, **extra) -> dict:
    """Write config.yml and merge ``extra`` into run.json (seed, git revision, versions, ...)."""
    import gymnasium
    import stable_baselines3

    import tether_env

    run_dir.mkdir(parents=True, exist_ok=True)
    meta_path = run_dir / "run.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    meta.update(
        {
            "env_id": config["env_id"],
            "algo": config["algo"],
            "seed": config["seed"],
            "from_scratch": bool(config.get("from_scratch", False)),
            "made_by": PROVENANCE.get(config["algo"], config["algo"]),
            "git": git_revision(),
            "versions": {
                "python": sys.version.split()[0],
                "torch": th.__version__,
                "stable_baselines3": stable_baselines3.__version__,
                "gymnasium": gymnasium.__version__,
                "tether_env": tether_env.__version__,
            },
            "seed_ranges": {  # see train/seeds.py
                "train": f"SeedSequence({config['seed']}) children, n_envs per block",
                "eval_callback": f"SeedSequence({eval_callback_seed(config['seed'])}) children",
                "held_out_report": HELD_OUT_SEED,
            },
            **extra,
        }
    )
    meta_path.write_text(json.dumps(meta, indent=1))
    (run_dir / "config.yml").write_text(to_yaml(config))
    return meta


def train(spec: RunSpec, resume: str | None = None, argv: list[str] | None = None) -> Path:
    """Train a run, or resume an interrupted one up to its budget; returns its directory."""
    th.set_num_threads(1)
    if resume:
        run_dir = Path(resume)
        config = load_run_config(run_dir)
        if spec.timesteps is not None:
            raise ValueError(
                f"--timesteps with --resume: a resumed run trains to the budget of its "
                f"config.yml ({config['hyperparams']['n_timesteps']} steps)"
            )
        checkpoint, done = latest_checkpoint(run_dir)
        if done >= config["hyperparams"]["n_timesteps"]:
            raise ValueError(f"{run_dir} is finished: {checkpoint.name} holds {done} steps")
    else:
        config = resolve(spec)
        run_dir = Path(spec.out) if spec.out else default_run_dir(spec.env_id, spec.algo, spec.seed)
        if (run_dir / MODEL_FILE).exists() or (run_dir / "config.yml").exists():
            raise FileExistsError(f"{run_dir} already holds a run; use --resume {run_dir}")
        checkpoint, done = None, 0
    hp = config["hyperparams"]
    run, _ = split(hp)
    append_command(run_dir, argv)
    previous = json.loads((run_dir / "run.json").read_text()) if resume else {}
    resumes = previous.get("resumes", -1) + 1
    # each resume continues on a fresh block of seed children (train/seeds.py)
    seed, first = check_train_seed(config["seed"]), resumes * hp["n_envs"]
    extra = {"resumed_from": {"model": str(checkpoint), "timesteps": done}} if resume else {}
    meta = update_metadata(run_dir, config, resumes=resumes, **extra)
    stats = checkpoint_stats(checkpoint, run) if resume else None
    env = make_train_env(config["env_id"], hp["n_envs"], seed, run, hp.get("gamma"), stats, first)
    start = time.time()
    if resume:
        model = ALGO_CLASSES[config["algo"]].load(
            checkpoint, env=env, device="cpu", tensorboard_log=str(run_dir / "tb")
        )
        # load() seeded the env (this resume's block of seed children) and the global RNGs with
        # the run seed; this attempt gets global RNG states of its own
        set_random_seed(sub_env_seeds(seed, 1, first)[0] % 2**32)
    else:
        model = build_model(config, env, run_dir)
        if hp.get("bc_warmstart"):
            fit = bc.warm_start(model, env, bc.BCConfig(**hp["bc_warmstart"]), seed, spec.verbose)
            norm = unwrap_vec_normalize(env)
            if norm is not None and hp.get("freeze_obs_stats", True):
                freeze_obs_stats(norm)
            meta = update_metadata(run_dir, config, bc_warmstart=fit)
    bar = spec.progress_bar and sys.stdout.isatty()  # a bar in a terminal, lines in a log
    lines = spec.progress_bar and not bar
    model.learn(
        hp["n_timesteps"] - model.num_timesteps,  # counted on from the checkpoint when resuming
        callback=callbacks(config, env, run_dir, lines, resumed_at=model.num_timesteps),
        progress_bar=bar,
        reset_num_timesteps=not resume,
        tb_log_name=config["algo"],
    )
    model.save(run_dir / MODEL_FILE)
    save_stats(env, run_dir)
    env.close()
    update_metadata(
        run_dir,
        config,
        train_wall_s=meta.get("train_wall_s", 0.0) + time.time() - start,
        total_timesteps=int(model.num_timesteps),
    )
    if spec.report:
        from .evaluate import report_run

        report_run(run_dir, episodes=hp["report_episodes"], verbose=spec.verbose)
    return run_dir


def load_run_config(run_dir: Path) -> dict:
    import yaml

    path = Path(run_dir) / "config.yml"
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir} is not a run directory (no config.yml)")
    return yaml.safe_load(path.read_text())


def latest_checkpoint(run_dir: Path) -> tuple[Path, int]:
    """The newest model of a run and its env steps: ``model.zip`` once the run has finished
    (steps from run.json), else the checkpoint in ``checkpoints/`` with the most steps."""
    final = run_dir / MODEL_FILE
    if final.is_file():
        meta = json.loads((run_dir / "run.json").read_text())
        return final, int(meta["total_timesteps"])
    found = [
        (int(match.group(1)), path)
        for path in (run_dir / "checkpoints").glob("model_*_steps.zip")
        if (match := CHECKPOINT_NAME.fullmatch(path.name))
    ]
    if not found:
        raise FileNotFoundError(f"{run_dir} has no {MODEL_FILE} and no checkpoint to resume from")
    steps, path = max(found)
    return path, steps


def checkpoint_stats(checkpoint: Path, run: dict) -> str | None:
    """The VecNormalize pickle saved with ``checkpoint`` (None when the run is not normalised)."""
    if not run.get("normalize"):
        return None
    path = stats_for(checkpoint).with_suffix(".pkl")
    if not path.is_file():
        raise FileNotFoundError(f"{path} (the VecNormalize statistics of {checkpoint}) is missing")
    return str(path)
