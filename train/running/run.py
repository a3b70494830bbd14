"""One training run: resolve config -> build envs -> (warm start) -> learn -> save -> report.

The configuration is resolved and checked once (:mod:`.runconfig`); everything here builds from
that frozen :class:`~.runconfig.RunConfig`. The run directory and its metadata: :mod:`.rundir`;
the callbacks: :mod:`.callbacks`.
"""

from __future__ import annotations

import copy
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import unwrap_vec_normalize

from agents.learners import SBX
from agents.policies import POLICIES

from . import bc
from .callbacks import callbacks, save_stats
from .config import BACKEND_KEY, SCHEDULE_KEYS, algo_class, schedule, split
from .envs import freeze_obs_stats, make_train_env
from .runconfig import DEFAULTS, RunConfig, RunSpec, resolve, resolve_run  # noqa: F401 - API
from .rundir import MODEL_FILE, append_command, git_revision, update_metadata
from .seeds import sub_env_seeds
from .threads import single_thread_xla


def build_model(config: dict, env, run_dir: Path):
    """A fresh model (SB3's or SBX's, the config's ``backend``) from a resolved config."""
    run, algo_kwargs = split(config["hyperparams"])
    algo_kwargs = dict(algo_kwargs)
    for key in SCHEDULE_KEYS:
        if key in algo_kwargs:
            algo_kwargs[key] = schedule(algo_kwargs[key], key)
    noise_std = algo_kwargs.pop("action_noise_std", None)
    if noise_std:
        dim = env.action_space.shape[0]
        algo_kwargs["action_noise"] = NormalActionNoise(np.zeros(dim), noise_std * np.ones(dim))
    if "candidate_episodes" in algo_kwargs:
        algo_kwargs["n_eval_episodes"] = algo_kwargs.pop("candidate_episodes")
    cls = algo_class(config["algo"], run.get(BACKEND_KEY))
    policy = run.get("policy", "MlpPolicy")
    return cls(
        POLICIES.get(policy, policy),
        env,
        seed=config["seed"],
        device="cpu",
        # a copy: SB3 and SBX write into the dict they get (use_sde, TQC's quantiles to drop),
        # and the config written at the end of the run must be the resolved one
        policy_kwargs=copy.deepcopy(run.get("policy_kwargs")) or None,
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **algo_kwargs,
    )


def resume_learning_rate(model, hyperparams: dict, backend: str) -> None:
    """A resumed model trains at its run's config.yml ``learning_rate``: SB3's ``load`` restores
    the archive's, so an edit of the config (a lower step for the rest of a run) would otherwise
    be ignored while the run directory says otherwise. SBX bakes the rate into its optimiser
    state, so there a config that differs from the archive is refused by name."""
    if "learning_rate" not in hyperparams:
        return
    wanted = schedule(hyperparams["learning_rate"])
    if backend == SBX:
        saved = model.learning_rate
        progress = (1.0, 0.5, 0.0)
        rate = lambda v, p: float(v(p)) if callable(v) else float(v)  # noqa: E731
        if any(rate(saved, p) != rate(wanted, p) for p in progress):
            raise ValueError(
                f"learning_rate: the run's config.yml has {hyperparams['learning_rate']!r}, its "
                f"SBX checkpoint {saved!r}; SBX cannot change the rate of a resumed run"
            )
        return
    model.learning_rate = wanted
    model._setup_lr_schedule()


def resume_stage(model, hyperparams: dict) -> None:
    """A resumed ARS run searches the ``subspace`` stage of its config.yml (or none if the
    config has none), as the learning rate: ``load`` restores the archive's, and a stage added
    to the config for the rest of a run would otherwise be ignored."""
    from agents.ars import ARS
    from agents.ars_directions import check_subspace

    if isinstance(model, ARS):
        model.subspace = check_subspace(hyperparams.get("subspace"))


def train(
    spec: RunSpec,
    resume: str | None = None,
    argv: list[str] | None = None,
    on_evaluation: tuple = (),
) -> Path:
    """Train a run, or resume an interrupted one up to its budget; returns its directory.
    ``on_evaluation``: functions called with the run's evaluator after each of its evaluations
    (:class:`train.running.callbacks.RunEvaluator`), e.g. the sweep's Tune report."""
    single_thread_xla()  # before resolving imports JAX for an SBX algorithm
    return execute(resolve_run(spec, resume, argv), on_evaluation)


def execute(run: RunConfig, on_evaluation: tuple = ()) -> Path:
    """Build the envs and model of a resolved run, train it to its budget, save, report. The
    run directory is written once the model exists, so a build that fails leaves none."""
    th.set_num_threads(1)
    hp, config, resume = run.hyperparams, run.saved(), run.resume
    stats = resume.stats if resume else None
    env = make_train_env(
        run.env_id, run.n_envs, run.seed, run.run_keys, hp.get("gamma"), stats, run.first_child
    )
    if resume:
        model = algo_class(run.algo, run.backend).load(
            resume.checkpoint, env=env, device="cpu", tensorboard_log=str(run.run_dir / "tb")
        )
        # load() seeded the env (this resume's block of seed children) and the global RNGs with
        # the run seed; this attempt gets global RNG states of its own
        reseed_attempt(model, run.backend, sub_env_seeds(run.seed, 1, run.first_child)[0] % 2**32)
        resume_learning_rate(model, hp, run.backend)
        resume_stage(model, hp)
    else:
        model = build_model(config, env, run.run_dir)
    for line in resume.refused if resume else ():
        print(f"[train] {line}; resuming from {resume.checkpoint.name}", file=sys.stderr)
    meta = write_attempt(run)
    revision = meta["git"]  # the code this attempt runs, whatever is committed meanwhile
    start = time.time()
    if hp.get("bc_warmstart") and not resume:
        fit = bc.warm_start(model, env, bc.BCConfig(**hp["bc_warmstart"]), run.seed, run.verbose)
        norm = unwrap_vec_normalize(env)
        if norm is not None and hp.get("freeze_obs_stats", True):
            freeze_obs_stats(norm)
        meta = update_metadata(run.run_dir, config, git=revision, bc_warmstart=fit)
    bar = run.progress_bar and sys.stdout.isatty()  # a bar in a terminal, lines in a log
    model.learn(
        run.budget - model.num_timesteps,  # counted on from the checkpoint when resuming
        callback=callbacks(
            config,
            env,
            run.run_dir,
            run.progress_bar and not bar,
            model.num_timesteps,
            on_evaluation,
        ),
        progress_bar=bar,
        reset_num_timesteps=not resume,
        tb_log_name=run.algo,
    )
    model.save(run.run_dir / MODEL_FILE)
    save_stats(env, run.run_dir)
    env.close()
    update_metadata(
        run.run_dir,
        config,
        git=revision,
        train_wall_s=meta.get("train_wall_s", 0.0) + time.time() - start,
        total_timesteps=int(model.num_timesteps),
    )
    if run.report:
        from ..reporting.evaluate import report_run

        report_run(run.run_dir, episodes=hp["report_episodes"], verbose=run.verbose)
    return run.run_dir


def reseed_attempt(model, backend: str, seed: int) -> None:
    """Seed the global RNGs (random, numpy: the replay buffer's draws; torch) and, on SBX, the
    model's JAX keys (updates, and the policy's exploration noise), without reseeding the env."""
    set_random_seed(seed)
    if backend == SBX:
        import jax

        model.key, model.policy.key = jax.random.split(jax.random.PRNGKey(seed))


def write_attempt(run: RunConfig) -> dict:
    """Append the command line and write config.yml and run.json for this attempt: its index
    (``resumes``), and in ``attempts`` where it starts (env steps, checkpoint, the checkpoints
    refused) and its block of seed children."""
    append_command(run.run_dir, None if run.argv is None else list(run.argv))
    path = run.run_dir / "run.json"
    previous = json.loads(path.read_text()) if path.is_file() else {}
    resume = run.resume
    attempt = {
        "attempt": run.attempt,
        "from_timesteps": resume.timesteps if resume else 0,
        "checkpoint": str(resume.checkpoint) if resume else None,
        "refused_checkpoints": list(resume.refused) if resume else [],
        "seed_children": [run.first_child, run.first_child + run.n_envs - 1],
        "git": git_revision(),  # the code of this attempt (a resume may run other code)
    }
    extra = {}
    if resume:
        extra["resumed_from"] = {"model": str(resume.checkpoint), "timesteps": resume.timesteps}
    return update_metadata(
        run.run_dir,
        run.saved(),
        git=attempt["git"],
        resumes=run.attempt,
        attempts=[*previous.get("attempts", []), attempt],
        **extra,
    )
