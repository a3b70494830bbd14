"""One training run: resolve config -> build envs -> (warm start) -> learn -> save -> report.

The run directory and its metadata: :mod:`train.rundir`; the callbacks: :mod:`train.callbacks`.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import unwrap_vec_normalize

from agents.policies import POLICIES
from tether_env import DEFAULT_ENV_ID

from . import bc
from .callbacks import callbacks, save_stats
from .config import SCHEDULE_KEYS, check_provenance, load_hyperparams, schedule, split
from .envs import freeze_obs_stats, make_train_env
from .rundir import (
    MODEL_FILE,
    append_command,
    checkpoint_stats,
    default_run_dir,
    latest_checkpoint,
    load_run_config,
    update_metadata,
)
from .seeds import check_train_seed, sub_env_seeds

ALGO_CLASSES = {
    "ppo": PPO,
    "sac": SAC,
    "td3": TD3,
    "residual_ppo": PPO,
    "bc_ppo": PPO,
    "bc_sac": SAC,
}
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


def build_model(config: dict, env, run_dir: Path):
    """A fresh SB3 model from a resolved config."""
    run, algo_kwargs = split(config["hyperparams"])
    algo_kwargs = dict(algo_kwargs)
    for key in SCHEDULE_KEYS:
        if key in algo_kwargs:
            algo_kwargs[key] = schedule(algo_kwargs[key], key)
    noise_std = algo_kwargs.pop("action_noise_std", None)
    if noise_std:
        dim = env.action_space.shape[0]
        algo_kwargs["action_noise"] = NormalActionNoise(np.zeros(dim), noise_std * np.ones(dim))
    cls = ALGO_CLASSES[config["algo"]]
    policy = run.get("policy", "MlpPolicy")
    return cls(
        POLICIES.get(policy, policy),
        env,
        seed=config["seed"],
        device="cpu",
        policy_kwargs=run.get("policy_kwargs") or None,
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **algo_kwargs,
    )


def train(
    spec: RunSpec,
    resume: str | None = None,
    argv: list[str] | None = None,
    on_evaluation: tuple = (),
) -> Path:
    """Train a run, or resume an interrupted one up to its budget; returns its directory.
    ``on_evaluation``: functions called with the run's evaluator after each of its evaluations
    (:class:`train.callbacks.RunEvaluator`), e.g. the sweep's Tune report."""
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
        callback=callbacks(config, env, run_dir, lines, model.num_timesteps, on_evaluation),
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
