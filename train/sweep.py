"""Hyperparameter and seed sweeps with Ray Tune: ``python -m train.sweep NAME``.

    python -m train.sweep ppo_deploy                        # local Ray, one trial per core
    python -m train.sweep ppo_deploy --address HOST:6379    # an existing cluster (or RAY_ADDRESS)
    python -m train.sweep --resume runs/sweeps/ppo_deploy   # finish an interrupted sweep

``NAME`` is ``train/sweeps/NAME.yml`` or a path to such a file. Each trial is one
:func:`train.run.train` training with its usual run directory (``OUT/runs/TRIAL_ID``); the sweep
ranks the trials by the success rate of their last EvalCallback evaluation, then by its mean
return, and writes ``OUT/results.md`` and ``OUT/results.json`` (default OUT:
``runs/sweeps/NAME``). Ray Tune's own state lives in OUT as well, so ``--resume OUT`` restores it
(finished trials are kept; interrupted and failed ones run again from scratch).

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
  the sweep compares on the EvalCallback seeds; evaluate the winner with ``train.evaluate``).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import tether_env
from tether_env import DEFAULT_ENV_ID

from .config import ALGOS, load_hyperparams, to_yaml
from .run import RunSpec, train
from .seeds import check_train_seed
from .tables import markdown_table

SWEEPS_DIR = Path(__file__).parent / "sweeps"
SWEEP_FILE, RESULTS_MD, RESULTS_JSON = "sweep.yml", "results.md", "results.json"
TRIAL_HYPERPARAMS = "sweep_trial.yml"
SAMPLERS = ("grid", "choice", "uniform", "loguniform", "randint")
THREAD_VARS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
METRICS = ("success", "return", "eval_timesteps", "timesteps", "train_wall_s", "trial_wall_s")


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
        for name, value in (
            ("num_samples", self.num_samples),
            ("cpus_per_trial", self.cpus_per_trial),
        ):
            if not isinstance(value, int) or value < 1:
                raise ValueError(
                    f"sweep {self.name!r}: {name} must be an integer >= 1, got {value!r}"
                )
        if self.config is not None:
            self.config = str(Path(self.config).resolve())
        for key, value in self.space.items():
            sampler(key, value)  # validates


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


def trial_argv(sweep: dict, seed: int, config_file: Path, run_dir: Path) -> list[str]:
    """The ``python -m train`` command line equivalent to a trial (kept in command.txt)."""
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


def run_trial(config: dict) -> None:
    """Tune trainable: one ``train.run`` training, reported once when it ends."""
    from ray import tune

    sweep, seed = config["sweep"], int(config["seed"])
    set_threads(sweep["cpus_per_trial"])
    run_dir = Path(sweep["run_root"]) / f"{tune.get_context().get_trial_id()}_s{seed}"
    if run_dir.exists() and not (run_dir / "model.zip").is_file():
        shutil.rmtree(run_dir)  # an interrupted attempt: start this trial again from scratch
    if not (run_dir / "model.zip").is_file():
        run_dir.mkdir(parents=True)
        hp_file = run_dir / TRIAL_HYPERPARAMS
        trial_config = {"env_id": sweep["env_id"], "algo": sweep["algo"]}
        trial_config["hyperparams"] = trial_hyperparams(sweep, config["params"])
        hp_file.write_text(to_yaml(trial_config))
        spec = RunSpec(
            env_id=sweep["env_id"],
            algo=sweep["algo"],
            timesteps=sweep["timesteps"],
            seed=seed,
            n_envs=sweep["n_envs"],
            config_file=str(hp_file),
            out=str(run_dir),
            progress_bar=False,
            report=sweep["report"],
            verbose=0,
        )
        start = time.time()
        train(spec, argv=trial_argv(sweep, seed, hp_file, run_dir))
        meta_path = run_dir / "run.json"
        meta = json.loads(meta_path.read_text())
        meta["trial_wall_s"] = time.time() - start
        meta_path.write_text(json.dumps(meta, indent=1))
    tune.report({**trial_metrics(run_dir), "run_dir": str(run_dir)})


def trial_metrics(run_dir: Path) -> dict:
    """Success rate and mean return of the last EvalCallback evaluation, budget and wall times."""
    evals = np.load(run_dir / "evaluations.npz")
    meta = json.loads((run_dir / "run.json").read_text())
    success = evals["successes"][-1].mean() if "successes" in evals else math.nan
    return {
        "success": float(success),
        "return": float(evals["results"][-1].mean()),
        "eval_timesteps": int(evals["timesteps"][-1]),
        "timesteps": int(meta["total_timesteps"]),
        "train_wall_s": float(meta["train_wall_s"]),
        "trial_wall_s": float(meta.get("trial_wall_s", math.nan)),
    }


def rank(rows: list[dict]) -> list[dict]:
    """Rows best first: success, then return; failed trials (NaN) last."""

    def key(row: dict) -> tuple:
        success, ret = row.get("success", math.nan), row.get("return", math.nan)
        return (
            -(success if math.isfinite(success) else -math.inf),
            -(ret if math.isfinite(ret) else -math.inf),
        )

    return sorted(rows, key=key)


def result_rows(results) -> list[dict]:
    """One row per trial of a Tune ``ResultGrid``: its parameters, seed, metrics or error."""
    rows = []
    for result in results:
        row = {
            "trial_id": (result.metrics or {}).get("trial_id") or Path(result.path).name,
            "seed": result.config["seed"],
            "params": result.config["params"],
            **{m: math.nan for m in METRICS},
            "run_dir": None,
            "error": None if result.error is None else f"{type(result.error).__name__}",
        }
        for key in (*METRICS, "run_dir"):
            if key in (result.metrics or {}):
                row[key] = result.metrics[key]
        rows.append(row)
    return rank(rows)


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return json.dumps(value) if isinstance(value, (list, dict)) else str(value)


def _number(value: float, fmt: str) -> str:
    """A table cell: ``fmt`` of a finite number, "-" for a failed trial's NaN."""
    return fmt.format(value) if math.isfinite(value) else "-"


def results_table(spec: SweepSpec, rows: list[dict]) -> str:
    keys = sorted({k for row in rows for k in row["params"]})
    header = ["rank", "trial", "seed", *keys, "success (EvalCallback)", "return", "at step"]
    header += ["steps", "train wall [s]", "trial wall [s]", "status"]
    cells_of_rows = []
    for i, row in enumerate(rows, 1):
        cells = [str(i), row["trial_id"], str(row["seed"])]
        cells += [_fmt(row["params"].get(k, "")) for k in keys]
        cells += [_number(100 * row["success"], "{:.1f} %"), _number(row["return"], "{:.1f}")]
        cells += [_number(row["eval_timesteps"], "{}"), _number(row["timesteps"], "{}")]
        cells += [_number(row["train_wall_s"], "{:.0f}"), _number(row["trial_wall_s"], "{:.0f}")]
        cells.append(row["error"] or "ok")
        cells_of_rows.append(cells)
    lines = [
        f"### Sweep {spec.name}: {spec.algo} on {spec.env_id}, {len(rows)} trials",
        "",
        markdown_table(header, cells_of_rows),
        "",
        "success and return: the run's last EvalCallback evaluation (deterministic policy, the "
        "run's fixed EvalCallback seeds, see train/seeds.py), at the step shown. Ranked by "
        "success, then return. Run directories: results.json.",
        "",
    ]
    return "\n".join(lines)


def write_results(out: Path, spec: SweepSpec, rows: list[dict]) -> dict:
    best = next((r for r in rows if r["error"] is None and math.isfinite(r["success"])), None)
    summary = {"sweep": asdict(spec), "best": best, "trials": rows}
    (out / RESULTS_JSON).write_text(json.dumps(summary, indent=1, default=str))
    (out / RESULTS_MD).write_text(results_table(spec, rows))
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
                    num_samples=spec.num_samples, trial_dirname_creator=lambda t: t.trial_id
                ),
                run_config=tune.RunConfig(
                    name=out.name, storage_path=str(out.parent), verbose=min(verbose, 1)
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
    p = argparse.ArgumentParser(
        prog="python -m train.sweep",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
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
