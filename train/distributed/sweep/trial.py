"""One trial of a sweep, Tune's trainable: a :func:`train.running.run.train` run that reports every
evaluation to Tune with a checkpoint, and goes on from its last checkpoint after a failure."""

from __future__ import annotations

import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from ...running.callbacks import RunEvaluator, save_stats
from ...running.config import to_yaml
from ...running.run import RunSpec, train
from ...running.rundir import CHECKPOINT_NAME, MODEL_FILE, stats_for
from .grid import trial_hyperparams
from .schedulers import TIME_ATTR

TRIAL_HYPERPARAMS = "sweep_trial.yml"
CHECKPOINT_META = "tune_report.json"  # the metrics reported with a Tune checkpoint


def trial_argv(
    sweep: dict, seed: int, config_file: Path, run_dir: Path, resume: bool = False
) -> list[str]:
    """The ``python -m train`` command line equivalent to a trial (kept in command.txt)."""
    if resume:
        argv = ["--resume", str(run_dir), "--no-progress"]
        return argv if sweep["report"] else [*argv, "--no-report"]
    argv = ["--env", sweep["env_id"], "--algo", sweep["algo"], "--seed", str(seed)]
    argv += ["--config", str(config_file), "--out", str(run_dir), "--no-progress"]
    if sweep["timesteps"] is not None:
        argv += ["--timesteps", str(sweep["timesteps"])]
    if sweep["n_envs"] is not None:
        argv += ["--n-envs", str(sweep["n_envs"])]
    return argv if sweep["report"] else [*argv, "--no-report"]


def set_threads(threads: int) -> None:
    """Torch and numba threads of this process (the env vars cover the OpenMP runtime)."""
    import numba
    import torch

    torch.set_num_threads(threads)
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def evaluation_metrics(timesteps, results, successes) -> dict:
    """Success rate, mean return and env step of the last of EvalCallback's evaluations (its
    lists, or the arrays of its ``evaluations.npz``)."""
    return {
        "success": float(np.mean(successes[-1])) if len(successes) else math.nan,
        "return": float(np.mean(results[-1])),
        TIME_ATTR: int(timesteps[-1]),
    }


class TuneReport:
    """Report each evaluation of a trial's run to Tune, with a checkpoint of the model and its
    VecNormalize statistics at that step (what a restarted trial goes on from): one of the run's
    ``on_evaluation`` hooks, called with its :class:`train.running.callbacks.RunEvaluator`."""

    def __init__(self, report, run_dir: Path) -> None:
        self.report, self.run_dir = report, run_dir

    def __call__(self, evaluator: RunEvaluator) -> None:
        history = evaluator.history.columns
        metrics = evaluation_metrics(history["timesteps"], history["results"], history["successes"])
        metrics.update(
            timesteps=int(evaluator.num_timesteps), final=False, run_dir=str(self.run_dir)
        )
        with tempfile.TemporaryDirectory() as tmp:
            evaluator.model.save(Path(tmp) / MODEL_FILE)
            save_stats(evaluator.training_env, Path(tmp))
            self.report(metrics, Path(tmp))


def restore_checkpoint(checkpoint_dir: Path, run_dir: Path) -> int:
    """Put a trial's Tune checkpoint into its run directory as the run's newest checkpoint, so
    that ``train(resume=run_dir)`` goes on from it (the newest is the one with the most steps,
    :func:`train.running.rundir.latest_checkpoint`); returns its env steps.

    The failed attempt's checkpoints past it (``CheckpointCallback`` files saved after Tune's
    last report) are moved to ``checkpoints/failedK/``: Tune's state and the evaluation history
    go on from Tune's checkpoint, so the run must too."""
    steps = int(json.loads((checkpoint_dir / CHECKPOINT_META).read_text())["timesteps"])
    checkpoints = run_dir / "checkpoints"
    later = [
        path
        for path in checkpoints.glob("*.zip")
        if (match := CHECKPOINT_NAME.fullmatch(path.name)) and int(match.group(1)) > steps
    ]
    if later:
        k = 1
        while (aside := checkpoints / f"failed{k}").exists():
            k += 1
        aside.mkdir()
        for path in later:
            for part in (path, stats_for(path)):
                if part.is_file():
                    part.rename(aside / part.name)
    model = checkpoints / f"model_{steps}_steps.zip"
    model.parent.mkdir(parents=True, exist_ok=True)
    model.write_bytes((checkpoint_dir / MODEL_FILE).read_bytes())
    stats = checkpoint_dir / "vecnormalize.pkl"
    if stats.is_file():
        stats_for(model).with_suffix(".pkl").write_bytes(stats.read_bytes())
    return steps


def set_aside(run_dir: Path) -> Path:
    """Move a failed attempt's run directory to ``NAME.failedK`` (its logs are kept)."""
    k = 1
    while (target := run_dir.with_name(f"{run_dir.name}.failed{k}")).exists():
        k += 1
    run_dir.rename(target)
    return target


def run_trial(config: dict) -> None:
    """Tune trainable: one ``train.running.run`` training, reported at every evaluation and at its
    end."""
    from ray import tune

    def report(metrics: dict, checkpoint_dir: Path | None = None) -> None:
        if checkpoint_dir is None:
            tune.report(metrics)
            return
        (checkpoint_dir / CHECKPOINT_META).write_text(json.dumps(metrics))
        tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(checkpoint_dir)))

    checkpoint = tune.get_checkpoint()
    if checkpoint is None:
        trial(config, tune.get_context().get_trial_id(), None, report)
    else:
        with checkpoint.as_directory() as path:
            trial(config, tune.get_context().get_trial_id(), Path(path), report)


def trial(config: dict, trial_id: str, checkpoint_dir: Path | None, report) -> Path:
    """One trial (see :func:`run_trial`): a fresh run, or a resume from ``checkpoint_dir`` (the
    trial's last Tune checkpoint); ``report(metrics, checkpoint_dir=None)`` reports to Tune."""
    sweep, seed = config["sweep"], int(config["seed"])
    set_threads(sweep["cpus_per_trial"])
    run_dir = Path(sweep["run_root"]) / f"{trial_id}_s{seed}"
    if not (run_dir / MODEL_FILE).is_file():
        start = time.time()
        resumable = checkpoint_dir is not None and (run_dir / "config.yml").is_file()
        if not resumable and run_dir.exists():
            set_aside(run_dir)  # failed before its first evaluation: nothing to go on from
        if resumable:
            restore_checkpoint(checkpoint_dir, run_dir)
        else:
            run_dir.mkdir(parents=True)
            trial_config = {"env_id": sweep["env_id"], "algo": sweep["algo"]}
            trial_config["hyperparams"] = trial_hyperparams(sweep, config["params"])
            (run_dir / TRIAL_HYPERPARAMS).write_text(to_yaml(trial_config))
        spec = RunSpec(
            env_id=sweep["env_id"],
            algo=sweep["algo"],
            timesteps=None if resumable else sweep["timesteps"],
            seed=seed,
            n_envs=sweep["n_envs"],
            config_file=str(run_dir / TRIAL_HYPERPARAMS),
            out=str(run_dir),
            progress_bar=False,
            report=sweep["report"],
            verbose=0,
        )
        argv = trial_argv(sweep, seed, run_dir / TRIAL_HYPERPARAMS, run_dir, resumable)
        resume = str(run_dir) if resumable else None
        train(spec, resume, argv=argv, on_evaluation=(TuneReport(report, run_dir),))
        meta_path = run_dir / "run.json"
        meta = json.loads(meta_path.read_text())
        meta["trial_wall_s"] = meta.get("trial_wall_s", 0.0) + time.time() - start
        meta_path.write_text(json.dumps(meta, indent=1))
    report({**trial_metrics(run_dir), "final": True, "run_dir": str(run_dir)})
    return run_dir


def trial_metrics(run_dir: Path) -> dict:
    """A finished run's last EvalCallback evaluation (:func:`evaluation_metrics`), its budget and
    wall times."""
    evals = np.load(run_dir / "evaluations.npz")
    meta = json.loads((run_dir / "run.json").read_text())
    successes = evals["successes"] if "successes" in evals else ()
    return {
        **evaluation_metrics(evals["timesteps"], evals["results"], successes),
        "timesteps": int(meta["total_timesteps"]),
        "train_wall_s": float(meta["train_wall_s"]),
        "trial_wall_s": float(meta.get("trial_wall_s", math.nan)),
    }
