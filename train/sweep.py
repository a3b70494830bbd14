"""Hyperparameter and seed sweeps with Ray Tune: ``python -m train.sweep NAME``.

    python -m train.sweep ppo_deploy                        # local Ray, one trial per core
    python -m train.sweep ppo_deploy --address HOST:6379    # an existing cluster (or RAY_ADDRESS)
    python -m train.sweep --resume runs/sweeps/ppo_deploy   # finish an interrupted sweep

``NAME`` is ``train/sweeps/NAME.yml`` or a path to such a file. Each trial is one
:func:`train.run.train` training with its usual run directory (``OUT/runs/TRIAL_ID``). A trial
reports to Ray Tune at every EvalCallback evaluation (success rate, mean return, env step) with
a checkpoint (the model and its VecNormalize statistics), so a scheduler (``scheduler: asha``)
can stop weak trials early, and a failed or interrupted trial restarts from its last
evaluation (``max_failures`` retries, ``--resume OUT``). The results come from Tune's
``ResultGrid``: configurations are ranked by their mean success over seeds, then mean return,
with the spread (min, max, seeds); every trial is listed below them. ``OUT/results.md`` and
``OUT/results.json`` (default OUT: ``runs/sweeps/NAME``); Tune's own state lives in OUT too.

Sweep file keys (``train/sweeps/ppo_deploy.yml`` is an example):

* ``env_id``, ``algo`` (as in ``python -m train``), ``config`` (base hyperparameter YAML;
  default ``train/hyperparams/ALGO.yml``), ``timesteps``, ``n_envs`` (None: the config's);
* ``seeds``: training seeds, always a grid (every configuration runs with every seed; no two
  seeds share a sub-env scenario stream, see :mod:`train.seeds`);
* ``space``: hyperparameter -> ``{grid: [...]}``, ``{choice: [...]}``, ``{uniform: [lo, hi]}``,
  ``{loguniform: [lo, hi]}``, ``{randint: [lo, hi]}`` or a fixed value; a dotted key
  (``policy_kwargs.net_arch``) sets an entry of a nested dict;
* ``num_samples``: how often the grid is repeated with fresh random draws (random search);
* ``cpus_per_trial`` (default 1): Ray resources of a trial, and its numba, OpenMP and torch
  thread count, so concurrent trials do not fight over the cores;
* ``report``: also run the 200-episode held-out report in every run directory (default false:
  the sweep compares on the EvalCallback seeds; evaluate the winner with ``train.evaluate``);
* ``scheduler`` (default none: every trial runs its budget): ``{name: asha, metric: return,
  grace_period: STEPS, reduction_factor: 2}``, Tune's ASHA on the EvalCallback reports, in env
  steps (``metric``: ``return`` or ``success``; ``grace_period``: the first rung, at least one
  ``eval_freq``); a stopped trial keeps its run directory without ``model.zip``;
* ``max_failures`` (default 1): how often Tune restarts a failed trial (from its last
  checkpoint; a trial that failed before its first evaluation starts afresh, and the failed
  attempt's directory is kept as ``TRIAL_ID.failedK``).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback

import tether_env
from tether_env import DEFAULT_ENV_ID
from tether_env.cli import ArgumentParser, refusals

from .callbacks import EvalHistory, save_stats
from .config import ALGOS, load_hyperparams, to_yaml
from .run import RunSpec, train
from .rundir import MODEL_FILE, stats_for
from .seeds import check_train_seed
from .sweep_preflight import check_sweep_args
from .tables import markdown_table

SWEEPS_DIR = Path(__file__).parent / "sweeps"
SWEEP_FILE, RESULTS_MD, RESULTS_JSON = "sweep.yml", "results.md", "results.json"
TRIAL_HYPERPARAMS = "sweep_trial.yml"
SAMPLERS = ("grid", "choice", "uniform", "loguniform", "randint")
CHECKPOINT_META = "tune_report.json"  # the metrics reported with a Tune checkpoint
THREAD_VARS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
METRICS = ("success", "return", "eval_timesteps", "timesteps", "train_wall_s", "trial_wall_s")
SCHEDULERS = ("asha",)
SCHEDULER_METRICS = ("return", "success")
ASHA_KEYS = {"name", "metric", "grace_period", "reduction_factor"}
TIME_ATTR = "eval_timesteps"  # the schedulers' clock: env steps at the reported evaluation


@dataclass
class SweepSpec:
    """A sweep file (see the module docstring); paths are absolute once loaded."""

    name: str
    env_id: str = DEFAULT_ENV_ID
    algo: str = "ppo"
    config: str | None = None
    timesteps: int | None = None
    n_envs: int | None = None
    seeds: list[int] = field(default_factory=lambda: [0])
    space: dict[str, Any] = field(default_factory=dict)
    num_samples: int = 1
    cpus_per_trial: int = 1
    report: bool = False
    scheduler: dict | None = None
    max_failures: int = 1

    def __post_init__(self) -> None:
        if self.env_id not in tether_env.ENV_IDS:
            raise ValueError(
                f"sweep {self.name!r}: unknown env_id {self.env_id!r}; "
                f"valid ids: {list(tether_env.ENV_IDS)}"
            )
        if self.algo not in ALGOS:
            raise ValueError(f"sweep {self.name!r}: unknown algo {self.algo!r}; valid: {ALGOS}")
        if not self.seeds or not all(isinstance(s, int) for s in self.seeds):
            raise ValueError(f"sweep {self.name!r}: seeds must be a non-empty list of integers")
        for seed in self.seeds:
            check_train_seed(seed)
        for name, value, least in (
            ("num_samples", self.num_samples, 1),
            ("cpus_per_trial", self.cpus_per_trial, 1),
            ("max_failures", self.max_failures, 0),
        ):
            if not isinstance(value, int) or isinstance(value, bool) or value < least:
                raise ValueError(
                    f"sweep {self.name!r}: {name} must be an integer >= {least}, got {value!r}"
                )
        check_scheduler(self.name, self.scheduler)
        if self.config is not None:
            self.config = str(Path(self.config).resolve())
        for key, value in self.space.items():
            sampler(key, value)  # validates


def check_scheduler(name: str, scheduler: dict | None) -> None:
    """Validate a sweep's ``scheduler`` entry (see the module docstring)."""
    if scheduler is None:
        return
    where = f"sweep {name!r}: scheduler"
    if not isinstance(scheduler, dict) or scheduler.get("name") not in SCHEDULERS:
        raise ValueError(
            f"{where} must be a mapping with name one of {list(SCHEDULERS)}, got {scheduler!r}"
        )
    unknown = set(scheduler) - ASHA_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)}; valid: {sorted(ASHA_KEYS)}")
    metric = scheduler.get("metric", "return")
    if metric not in SCHEDULER_METRICS:
        raise ValueError(f"{where}.metric must be one of {list(SCHEDULER_METRICS)}, got {metric!r}")
    grace = scheduler.get("grace_period")
    if not isinstance(grace, int) or isinstance(grace, bool) or grace < 1:
        raise ValueError(f"{where}.grace_period must be an integer >= 1 env step, got {grace!r}")
    factor = scheduler.get("reduction_factor", 2)
    if not isinstance(factor, (int, float)) or isinstance(factor, bool) or not factor > 1:
        raise ValueError(f"{where}.reduction_factor must be a number > 1, got {factor!r}")


def make_scheduler(spec: SweepSpec, budget: int):
    """Tune's scheduler of the sweep (None: FIFO, every trial runs its budget)."""
    if spec.scheduler is None:
        return None
    from ray.tune.schedulers import ASHAScheduler

    if spec.scheduler["grace_period"] > budget:
        raise ValueError(
            f"sweep {spec.name!r}: scheduler.grace_period {spec.scheduler['grace_period']} "
            f"exceeds the trials' budget of {budget} env steps"
        )
    return ASHAScheduler(
        time_attr=TIME_ATTR,
        metric=spec.scheduler.get("metric", "return"),
        mode="max",
        # ASHA stops every trial whose clock reaches max_t; one step past the budget lets a trial
        # that survives every rung finish (save its model, report "final") on its own
        max_t=budget + 1,
        grace_period=spec.scheduler["grace_period"],
        reduction_factor=spec.scheduler.get("reduction_factor", 2),
    )


def trial_budget(spec: SweepSpec) -> int:
    """Env steps per trial: the sweep's ``timesteps``, else the base config's ``n_timesteps``."""
    if spec.timesteps is not None:
        return int(spec.timesteps)
    return int(load_hyperparams(spec.algo, spec.env_id, spec.config)["n_timesteps"])


def sweep_path(name: str) -> Path:
    """``train/sweeps/NAME.yml`` for a bare name, else the path itself."""
    path = Path(name)
    if path.suffix in (".yml", ".yaml") or path.exists():
        return path
    return SWEEPS_DIR / f"{name}.yml"


def load_sweep(name: str, **overrides: Any) -> SweepSpec:
    """The sweep file ``name`` (see :func:`sweep_path`) with non-None ``overrides`` applied."""
    path = sweep_path(name)
    if not path.is_file():
        available = sorted(p.stem for p in SWEEPS_DIR.glob("*.yml"))
        raise FileNotFoundError(f"no sweep file {str(path)!r}; shipped sweeps: {available}")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of sweep keys")
    data.setdefault("name", path.stem)
    unknown = set(data) - set(SweepSpec.__dataclass_fields__)
    if unknown:
        raise ValueError(
            f"{path}: unknown keys {sorted(unknown)}; valid: {list(SweepSpec.__dataclass_fields__)}"
        )
    if data.get("config") and not Path(data["config"]).is_absolute():
        # a relative base config is relative to the repository root or the working directory
        repo_relative = SWEEPS_DIR.parent.parent / data["config"]
        if repo_relative.is_file() and not Path(data["config"]).is_file():
            data["config"] = str(repo_relative)
    data.update({k: v for k, v in overrides.items() if v is not None})
    return SweepSpec(**data)


def sampler(key: str, value: Any):
    """The Ray Tune search primitive of one ``space`` entry (a fixed value passes through)."""
    from ray import tune

    if not (isinstance(value, dict) and len(value) == 1 and next(iter(value)) in SAMPLERS):
        return value
    kind, args = next(iter(value.items()))
    if not isinstance(args, list) or not args:
        raise ValueError(f"space entry {key!r}: {kind} takes a non-empty list, got {args!r}")
    if kind == "grid":
        return tune.grid_search(args)
    if kind == "choice":
        return tune.choice(args)
    if len(args) != 2 or not all(isinstance(a, (int, float)) for a in args):
        raise ValueError(f"space entry {key!r}: {kind} takes [low, high], got {args!r}")
    return {"uniform": tune.uniform, "loguniform": tune.loguniform, "randint": tune.randint}[kind](
        *args
    )


def param_space(spec: SweepSpec, run_root: Path) -> dict:
    """Tune's param space: the sampled hyperparameters, the seed grid and the sweep constants
    (stored with Tune's state, so a restored sweep needs nothing but its directory)."""
    from ray import tune

    return {
        "params": {key: sampler(key, value) for key, value in spec.space.items()},
        "seed": tune.grid_search(list(spec.seeds)),
        "sweep": {**asdict(spec), "run_root": str(run_root)},
    }


def thread_env(threads: int) -> dict[str, str]:
    """Environment of a trial's worker: ``threads`` numba/OpenMP threads, idle threads sleep."""
    return {**{var: str(threads) for var in THREAD_VARS}, "OMP_WAIT_POLICY": "PASSIVE"}


def set_dotted(tree: dict, key: str, value: Any) -> None:
    """``tree["a"]["b"] = value`` for ``key = "a.b"`` (intermediate dicts are created)."""
    *parents, leaf = key.split(".")
    for part in parents:
        node = tree.get(part)
        tree[part] = node = dict(node) if isinstance(node, dict) else {}
        tree = node
    tree[leaf] = value


def trial_hyperparams(sweep: dict, params: dict) -> dict:
    """The base config's hyperparameters of the sweep's env and algo with ``params`` applied."""
    hp = load_hyperparams(sweep["algo"], sweep["env_id"], sweep["config"])
    for key, value in params.items():
        set_dotted(hp, key, copy.deepcopy(value))
    return hp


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


def find_evaluator(callback) -> EvalCallback:
    """The EvalCallback in a (nested) callback list."""
    if isinstance(callback, EvalCallback):
        return callback
    for child in getattr(callback, "callbacks", ()):
        found = find_evaluator(child) if isinstance(child, (CallbackList, EvalCallback)) else None
        if found is not None:
            return found
    return None


class TuneReport(BaseCallback):
    """Report each EvalCallback evaluation of a trial to Tune, with a checkpoint of the model
    and its VecNormalize statistics at that step (what a restarted trial goes on from)."""

    def __init__(self, report, run_dir: Path) -> None:
        super().__init__()
        self.report, self.run_dir = report, run_dir
        self.history: dict | None = None
        self.reported = 0

    def _on_training_start(self) -> None:
        # learn()'s own CallbackList (the run's callbacks and this one) is in its locals; the
        # run's evaluation history is the EvalCallback's callback_after_eval (EvalHistory)
        evaluator = find_evaluator(self.locals["callback"])
        if evaluator is None or not isinstance(evaluator.callback, EvalHistory):
            raise RuntimeError(
                "TuneReport needs the run's EvalCallback, with its EvalHistory, in the same "
                "learn() call"
            )
        self.history = evaluator.callback.history
        self.reported = len(self.history["timesteps"])  # a resume's earlier ones

    def _on_step(self) -> bool:
        history = self.history
        if len(history["timesteps"]) > self.reported:
            self.reported = len(history["timesteps"])
            metrics = evaluation_metrics(
                history["timesteps"], history["results"], history["successes"]
            )
            metrics.update(
                timesteps=int(self.num_timesteps), final=False, run_dir=str(self.run_dir)
            )
            with tempfile.TemporaryDirectory() as tmp:
                self.model.save(Path(tmp) / MODEL_FILE)
                save_stats(self.training_env, Path(tmp))
                self.report(metrics, Path(tmp))
        return True


def restore_checkpoint(checkpoint_dir: Path, run_dir: Path) -> int:
    """Put a trial's Tune checkpoint into its run directory as the run's newest checkpoint (so
    ``train(resume=run_dir)`` goes on from it); returns its env steps."""
    steps = int(json.loads((checkpoint_dir / CHECKPOINT_META).read_text())["timesteps"])
    model = run_dir / "checkpoints" / f"model_{steps}_steps.zip"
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
    """Tune trainable: one ``train.run`` training, reported at every evaluation and at its end."""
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
        train(spec, resume, argv=argv, extra_callbacks=(TuneReport(report, run_dir),))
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


def _finite(value: Any) -> float:
    """A sort key part: the value if it is a finite number, else -inf (failed trials last)."""
    return value if isinstance(value, (int, float)) and math.isfinite(value) else -math.inf


def rank(rows: list[dict]) -> list[dict]:
    """Rows best first: success, then return; failed trials (NaN) last."""
    return sorted(rows, key=lambda r: (-_finite(r.get("success")), -_finite(r.get("return"))))


def trial_status(result) -> str:
    """The trial's status: ok (it ran its budget), stopped (by the scheduler) or its error type."""
    if result.error is not None:
        return type(result.error).__name__
    return "ok" if (result.metrics or {}).get("final") else "stopped"


def result_rows(results) -> list[dict]:
    """One row per trial of a Tune ``ResultGrid``: its parameters, seed, last report, status."""
    rows = []
    for result in results:
        metrics = result.metrics or {}
        row = {
            "trial_id": metrics.get("trial_id") or Path(result.path).name,
            "seed": result.config["seed"],
            "params": result.config["params"],
            **{m: metrics.get(m, math.nan) for m in METRICS},
            "run_dir": metrics.get("run_dir"),
            "status": trial_status(result),
            "error": None if result.error is None else type(result.error).__name__,
        }
        rows.append(row)
    return rank(rows)


def _spread(values: list[float]) -> dict:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return {"mean": math.nan, "min": math.nan, "max": math.nan}
    return {"mean": float(np.mean(finite)), "min": min(finite), "max": max(finite)}


def config_rows(trials: list[dict]) -> list[dict]:
    """One row per configuration (its trials over the seeds), best first: mean success over the
    seeds that reported, then mean return; with min, max and how many seeds reported."""
    groups: dict[str, list[dict]] = {}
    for row in trials:
        groups.setdefault(json.dumps(row["params"], sort_keys=True, default=str), []).append(row)
    configs = []
    for rows in groups.values():
        reported = [r for r in rows if math.isfinite(r["success"]) or math.isfinite(r["return"])]
        configs.append(
            {
                "params": rows[0]["params"],
                "success": _spread([r["success"] for r in reported]),
                "return": _spread([r["return"] for r in reported]),
                "seeds": sorted(r["seed"] for r in rows),
                "n_reported": len(reported),
                "at_step": sorted({int(r["eval_timesteps"]) for r in reported}),
                "trials": [r["trial_id"] for r in sorted(rows, key=lambda r: r["seed"])],
            }
        )
    return sorted(
        configs,
        key=lambda c: (-_finite(c["success"]["mean"]), -_finite(c["return"]["mean"])),
    )


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return json.dumps(value) if isinstance(value, (list, dict)) else str(value)


def _number(value: float, fmt: str) -> str:
    """A table cell: ``fmt`` of a finite number, "-" for a failed trial's NaN."""
    return fmt.format(value) if math.isfinite(value) else "-"


def _mean_range(spread: dict, fmt: str, scale: float = 1.0) -> str:
    if not math.isfinite(spread["mean"]):
        return "-"
    mean, low, high = (scale * spread[k] for k in ("mean", "min", "max"))
    return f"{fmt.format(mean)} [{fmt.format(low)}, {fmt.format(high)}]"


def results_table(spec: SweepSpec, configs: list[dict], rows: list[dict]) -> str:
    keys = sorted({k for row in rows for k in row["params"]})
    header = ["rank", *keys, "success, mean [min, max]", "return, mean [min, max]"]
    header += ["seeds reported", "at step", "trials"]
    config_cells = []
    for i, config in enumerate(configs, 1):
        cells = [str(i), *(_fmt(config["params"].get(k, "")) for k in keys)]
        cells += [_mean_range(config["success"], "{:.1f} %", 100.0)]
        cells += [_mean_range(config["return"], "{:.1f}")]
        cells += [f"{config['n_reported']} of {len(config['seeds'])}"]
        cells += [", ".join(map(str, config["at_step"])) or "-", ", ".join(config["trials"])]
        config_cells.append(cells)
    rank_of = {t: i for i, c in enumerate(configs, 1) for t in c["trials"]}
    ordered = sorted(rows, key=lambda r: (rank_of[r["trial_id"]], r["seed"]))
    trial_header = ["config rank", "trial", "seed", "success (EvalCallback)", "return"]
    trial_header += ["at step", "steps", "train wall [s]", "trial wall [s]", "status"]
    trial_cells = []
    for row in ordered:
        cells = [str(rank_of[row["trial_id"]]), row["trial_id"], str(row["seed"])]
        cells += [_number(100 * row["success"], "{:.1f} %"), _number(row["return"], "{:.1f}")]
        cells += [_number(row["eval_timesteps"], "{}"), _number(row["timesteps"], "{}")]
        cells += [_number(row["train_wall_s"], "{:.0f}"), _number(row["trial_wall_s"], "{:.0f}")]
        cells.append(row["status"])
        trial_cells.append(cells)
    scheduler = spec.scheduler["name"] if spec.scheduler else "none (every trial runs its budget)"
    lines = [
        f"### Sweep {spec.name}: {spec.algo} on {spec.env_id}, {len(configs)} configurations x "
        f"{len(spec.seeds)} seeds, scheduler {scheduler}",
        "",
        markdown_table(header, config_cells),
        "",
        "Configurations ranked by their mean success over the seeds that reported, then mean "
        "return; [min, max] over those seeds. success and return: each trial's last "
        "EvalCallback evaluation (deterministic policy, the run's fixed EvalCallback seeds, see "
        "train/seeds.py), at the step shown (earlier for a trial the scheduler stopped).",
        "",
        markdown_table(trial_header, trial_cells),
        "",
        "Run directories: results.json.",
        "",
    ]
    return "\n".join(lines)


def write_results(out: Path, spec: SweepSpec, rows: list[dict]) -> dict:
    configs = config_rows(rows)
    best = configs[0] if configs and math.isfinite(configs[0]["success"]["mean"]) else None
    summary = {"sweep": asdict(spec), "best": best, "configs": configs, "trials": rows}
    (out / RESULTS_JSON).write_text(json.dumps(summary, indent=1, default=str))
    (out / RESULTS_MD).write_text(results_table(spec, configs, rows))
    return summary


def init_ray(address: str | None, num_cpus: int | None, threads: int) -> str:
    """Connect to ``address`` / ``RAY_ADDRESS`` or start a local Ray; returns which it did."""
    import ray

    runtime_env = {"env_vars": thread_env(threads)}
    target = address or os.environ.get("RAY_ADDRESS")
    if target:
        ray.init(address=target, runtime_env=runtime_env)
        return f"cluster at {target}"
    ray.init(num_cpus=num_cpus, include_dashboard=False, runtime_env=runtime_env)
    return f"local Ray with {int(ray.cluster_resources().get('CPU', 0))} CPUs"


def run_sweep(
    spec: SweepSpec | None,
    out: str | Path,
    address: str | None = None,
    num_cpus: int | None = None,
    resume: bool = False,
    verbose: int = 1,
) -> dict:
    """Run (or, with ``resume``, restore and finish) a sweep; writes and returns the results."""
    import ray
    from ray import tune

    out = Path(out).resolve()
    if resume:
        if not tune.Tuner.can_restore(str(out)):
            raise FileNotFoundError(f"{out} holds no Ray Tune sweep to resume")
        spec = SweepSpec(**yaml.safe_load((out / SWEEP_FILE).read_text()))
    elif (out / SWEEP_FILE).exists():
        raise FileExistsError(f"{out} already holds a sweep; use --resume {out}")
    assert spec is not None
    out.mkdir(parents=True, exist_ok=True)
    (out / SWEEP_FILE).write_text(to_yaml(asdict(spec)))
    trainable = tune.with_resources(run_trial, {"cpu": spec.cpus_per_trial})
    # the base config is read here only for a scheduler (else inside each trial, as it runs)
    scheduler = (
        None if resume or spec.scheduler is None else make_scheduler(spec, trial_budget(spec))
    )
    mode = init_ray(address, num_cpus, spec.cpus_per_trial)
    if verbose:
        print(f"sweep {spec.name}: {mode}; output in {out}")
    try:
        if resume:
            tuner = tune.Tuner.restore(str(out), trainable, resume_errored=True)
        else:
            tuner = tune.Tuner(
                trainable,
                param_space=param_space(spec, out / "runs"),
                tune_config=tune.TuneConfig(
                    num_samples=spec.num_samples,
                    scheduler=scheduler,
                    trial_dirname_creator=lambda t: t.trial_id,
                ),
                run_config=tune.RunConfig(
                    name=out.name,
                    storage_path=str(out.parent),
                    verbose=min(verbose, 1),
                    failure_config=tune.FailureConfig(max_failures=spec.max_failures),
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
                ),
            )
        rows = result_rows(tuner.fit())
    finally:
        ray.shutdown()
    summary = write_results(out, spec, rows)
    if verbose:
        print(f"\n{(out / RESULTS_MD).read_text()}\nwrote {out / RESULTS_MD}, {out / RESULTS_JSON}")
    return summary


def parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog="python -m train.sweep", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "sweep", nargs="?", help="sweep name (train/sweeps/NAME.yml) or path to a sweep file"
    )
    p.add_argument("--env", default=None, metavar="ID", help="override the sweep's env_id")
    p.add_argument("--timesteps", type=int, default=None, help="override the sweep's timesteps")
    p.add_argument("--num-samples", type=int, default=None, help="override num_samples")
    p.add_argument("--out", default=None, metavar="DIR", help="sweep directory (runs/sweeps/NAME)")
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address (HOST:PORT or auto); default RAY_ADDRESS, else a local Ray",
    )
    p.add_argument(
        "--num-cpus", type=int, default=None, help="CPUs of a local Ray (None: all cores)"
    )
    p.add_argument(
        "--resume", default=None, metavar="DIR", help="restore the interrupted sweep in DIR"
    )
    p.add_argument("-v", "--verbose", type=int, default=1, help="verbosity (0 = quiet)")
    return p


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    with refusals(p):  # one line, before Ray starts (train/sweep_preflight.py)
        check_sweep_args(args)
    if args.resume:
        run_sweep(None, args.resume, args.address, args.num_cpus, True, args.verbose)
        return 0
    if not args.sweep:
        p.error("give a sweep name or file, or --resume DIR")
    try:
        spec = load_sweep(
            args.sweep, env_id=args.env, timesteps=args.timesteps, num_samples=args.num_samples
        )
    except (FileNotFoundError, ValueError) as exc:
        p.error(str(exc))
    out = args.out or Path("runs") / "sweeps" / spec.name
    run_sweep(spec, out, args.address, args.num_cpus, False, args.verbose)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
