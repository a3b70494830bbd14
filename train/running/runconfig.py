"""A run's configuration, resolved once: the request (:class:`RunSpec`, the CLI's options) ->
one frozen :class:`RunConfig`, as rl-zoo3's ``ExperimentManager`` resolves its YAML entry, CLI
flags and defaults before building anything.

:func:`resolve_run` reads the YAML entry (merged over ``default``), applies the CLI overrides
and the bookkeeping defaults, picks the run directory, and for ``--resume`` the checkpoint it
goes on from and the block of seed children of this attempt. Every check of the input happens
here, before anything is built or written, and names the flag, file or key: a budget below 1,
keys the algorithm does not take (a config written for another algorithm), a malformed YAML
file (its line), a run directory that holds a run or cannot be written, a ``--resume`` whose
run is of another algorithm, env or seed, a corrupt newest checkpoint (refused by name; the one
before it is used). :mod:`train.running.run` then builds the env, model and callbacks from the
``RunConfig`` alone.
"""

from __future__ import annotations

import copy
import inspect
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from agents.learners import SB3, check_backend, default_backend
from tether_env import DEFAULT_ENV_ID
from tether_env.cli import check_writable

from .config import (
    BACKEND_KEY,
    DEFAULT_ALGO,
    HYPERPARAMS_DIR,
    ConfigError,
    algo_class,
    check_algo_keys,
    check_provenance,
    load_hyperparams,
    split,
)
from .rundir import (
    MODEL_FILE,
    checkpoint_stats,
    default_run_dir,
    latest_checkpoint,
    load_run_config,
)
from .seeds import check_train_seed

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
# run keys that count something and must be >= 1 (n_timesteps: the budget, in env steps)
COUNT_KEYS = (
    "n_timesteps",
    "n_envs",
    "eval_freq",
    "n_eval_episodes",
    "n_eval_envs",
    "save_freq",
    "report_episodes",
)


@dataclass
class RunSpec:
    """What to train (CLI options). None: take it from the config; for ``env_id``, ``algo``
    and ``seed``, None is the default (:data:`DEFAULT_ENV_ID`, ``DEFAULT_ALGO``, 0) or, with
    ``--resume``, the run's own (a value given then must be the run's)."""

    env_id: str | None = DEFAULT_ENV_ID
    algo: str | None = DEFAULT_ALGO
    timesteps: int | None = None
    seed: int | None = 0
    n_envs: int | None = None
    config_file: str | None = None
    out: str | None = None
    progress_bar: bool = True
    report: bool = True
    verbose: int = 1
    backend: str | None = None  # None: the config's, else the algorithm's default


@dataclass(frozen=True)
class Resume:
    """Where a resumed attempt goes on from: the checkpoint, its env steps, its VecNormalize
    pickle (None: the run is not normalised) and the newer checkpoints refused (one line each)."""

    checkpoint: Path
    timesteps: int
    stats: str | None
    refused: tuple[str, ...] = ()


@dataclass(frozen=True)
class RunConfig:
    """Everything a run reads, resolved and checked (:func:`resolve_run`). ``hyperparams`` is
    read-only; the builders take copies (:attr:`run_keys`, :meth:`saved`)."""

    env_id: str
    algo: str
    seed: int
    from_scratch: bool
    hyperparams: Mapping[str, Any]
    run_dir: Path
    attempt: int = 0  # 0: the first attempt; r: the r-th --resume
    resume: Resume | None = None
    progress_bar: bool = True
    report: bool = True
    verbose: int = 1
    argv: tuple[str, ...] | None = None  # None: this process's arguments

    @property
    def budget(self) -> int:
        """Env steps the run trains to (``n_timesteps``)."""
        return int(self.hyperparams["n_timesteps"])

    @property
    def n_envs(self) -> int:
        return int(self.hyperparams["n_envs"])

    @property
    def backend(self) -> str:
        """The library the algorithm runs on (``sb3``, ``sbx``; :mod:`agents.learners`)."""
        return str(self.hyperparams[BACKEND_KEY])

    @property
    def first_child(self) -> int:
        """The first seed child of this attempt's training env (each attempt has its block)."""
        return self.attempt * self.n_envs

    @property
    def run_keys(self) -> dict:
        """A copy of the run keys (:data:`train.running.config.RUN_KEYS`) of the hyperparameters."""
        return copy.deepcopy(split(dict(self.hyperparams))[0])

    def saved(self) -> dict:
        """The run's ``config.yml`` (what the callbacks, run metadata and report read)."""
        return {
            "env_id": self.env_id,
            "algo": self.algo,
            "seed": self.seed,
            "from_scratch": self.from_scratch,
            "hyperparams": copy.deepcopy(dict(self.hyperparams)),
        }


def resolve(spec: RunSpec) -> dict:
    """The full config of a fresh run (the ``config.yml`` it writes): YAML entry + CLI overrides
    + bookkeeping defaults, checked (:func:`check_hyperparams`)."""
    env_id = spec.env_id or DEFAULT_ENV_ID
    algo = spec.algo or DEFAULT_ALGO
    seed = check_train_seed(0 if spec.seed is None else spec.seed)
    hp = {**DEFAULTS, **load_hyperparams(algo, env_id, spec.config_file)}
    source = str(spec.config_file or HYPERPARAMS_DIR / f"{algo}.yml")
    if spec.n_envs is not None:
        hp["n_envs"] = spec.n_envs
    if spec.timesteps is not None:
        hp["n_timesteps"] = spec.timesteps
    if spec.backend is not None:
        hp[BACKEND_KEY] = spec.backend
    if "n_timesteps" not in hp:
        raise ValueError(f"no n_timesteps for {env_id!r} in {source}; pass --timesteps")
    if algo == "residual_ppo" and not hp.get("residual"):
        hp["residual"] = {"base": "damper", "scale": 0.2}
    from_scratch = check_hyperparams(algo, env_id, hp, source)
    return {
        "env_id": env_id,
        "algo": algo,
        "seed": seed,
        "from_scratch": from_scratch,
        "hyperparams": hp,
    }


def check_hyperparams(algo: str, env_id: str, hp: dict, source: str) -> bool:
    """Refuse hyperparameters a run could not use, naming ``source`` and the key (the counts
    of ``COUNT_KEYS`` become ints in ``hp``, and a config without a ``backend`` gets the
    algorithm's default); returns whether they learn from scratch
    (:func:`train.running.config.check_provenance`)."""
    for key in COUNT_KEYS:
        hp[key] = count(hp.get(key), f"{source}: {key}")
    hp.setdefault(BACKEND_KEY, default_backend(algo))
    try:
        check_backend(algo, hp[BACKEND_KEY])
    except ValueError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    from_scratch = check_provenance(algo, hp)
    check_algo_keys(algo, hp, source)
    _check_policy(algo, hp, source)
    _check_entries(env_id, hp, source)
    return from_scratch


def count(value: Any, where: str) -> int:
    """``value`` as an int >= 1; an integral float passes (zoo writes ``!!float 3e6``)."""
    integral = isinstance(value, int) or (isinstance(value, float) and value.is_integer())
    if isinstance(value, bool) or not integral or value < 1:
        raise ConfigError(f"{where} must be an integer >= 1, got {value!r}")
    return int(value)


def _check_policy(algo: str, hp: dict, source: str) -> None:
    """The policy names the algorithm's class takes, and on ``sb3`` the project's torch policies
    (:data:`agents.policies.POLICIES`)."""
    from agents.policies import POLICIES

    policy, backend = hp.get("policy", "MlpPolicy"), hp[BACKEND_KEY]
    valid = set(getattr(algo_class(algo, backend), "policy_aliases", {}))
    if backend == SB3:
        valid |= set(POLICIES)
    if policy not in valid:
        raise ConfigError(
            f"{source}: policy {policy!r} is not a policy of {algo} on {backend}; valid: "
            f"{sorted(valid)}"
        )


def _check_entries(env_id: str, hp: dict, source: str) -> None:
    """The nested entries: each is built as the run will build it, so a bad one fails here."""
    from agents.residual import ResidualSpec
    from tether_env._registration import ENV_KWARGS
    from tether_env.envs.interface import make_task

    from .bc import BCConfig
    from .callbacks import TaskCurriculum
    from .envs import TruncatedStarts
    from .replay import FailureReplay
    from .stiffness import StiffnessCurriculum

    def build(key: str, factory) -> None:
        value = hp.get(key)
        if not value:
            return
        try:
            if not isinstance(value, dict):
                raise ValueError(f"expected a mapping, got {value!r}")
            factory(dict(value))
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{source}: {key}: {exc}") from None

    def truncated_starts(value: dict) -> None:
        # TruncatedStarts needs its vector env to be built: its keyword arguments are checked
        inspect.signature(TruncatedStarts).bind(None, **value)

    def failure_replay(value: dict) -> None:
        inspect.signature(FailureReplay).bind(None, **value)
        if not 0.0 < float(value.get("share", 0.0)) < 1.0:
            raise ValueError(f"failure_replay.share must lie in (0, 1), got {value.get('share')!r}")
        capacity = value.get("capacity", 1)
        if not isinstance(capacity, int) or capacity < 1:
            raise ValueError(f"failure_replay.capacity must be an int >= 1, got {capacity!r}")

    build("env_kwargs", lambda value: make_task({**ENV_KWARGS[env_id], **value}))
    build("bc_warmstart", lambda value: BCConfig(**value))
    build("residual", lambda value: ResidualSpec(**value))
    build("curriculum", TaskCurriculum)
    build("stiffness_curriculum", StiffnessCurriculum)
    build("truncated_starts", truncated_starts)
    build("failure_replay", failure_replay)
    build("policy_kwargs", lambda value: None)


def resolve_run(spec: RunSpec, resume: str | Path | None = None, argv=None) -> RunConfig:
    """The :class:`RunConfig` of a fresh run, or of the next attempt of the run in ``resume``;
    raises (ValueError, FileExistsError, FileNotFoundError, PermissionError) on bad input,
    before anything is built or written."""
    argv = None if argv is None else tuple(argv)
    options = {"progress_bar": spec.progress_bar, "report": spec.report, "verbose": spec.verbose}
    if resume is not None:
        return _resolve_resume(spec, Path(resume), argv, options)
    config = resolve(spec)
    run_dir = Path(spec.out) if spec.out else default_run_dir(**_names(config))
    if (run_dir / MODEL_FILE).exists() or (run_dir / "config.yml").exists():
        raise FileExistsError(f"{run_dir} already holds a run; use --resume {run_dir}")
    check_writable(run_dir)
    return RunConfig(
        **{**config, "hyperparams": MappingProxyType(config["hyperparams"])},
        run_dir=run_dir,
        argv=argv,
        **options,
    )


def _names(config: dict) -> dict:
    return {"env_id": config["env_id"], "algo": config["algo"], "seed": config["seed"]}


def _resolve_resume(spec: RunSpec, run_dir: Path, argv, options: dict) -> RunConfig:
    config = load_run_config(run_dir)
    hp = config["hyperparams"]
    where = f"--resume {run_dir}"
    run = f"{config['algo']} on {config['env_id']} with seed {config['seed']}"
    for flag, given, saved in (
        ("--env", spec.env_id, config["env_id"]),
        ("--algo", spec.algo, config["algo"]),
        ("--seed", spec.seed, config["seed"]),
    ):
        if given is not None and given != saved:
            raise ValueError(f"{where} is a run of {run}; {flag} {given} is not (leave it out)")
    if spec.timesteps is not None:
        raise ValueError(
            f"--timesteps with --resume: a resumed run trains to the budget of its config.yml "
            f"({hp['n_timesteps']} steps)"
        )
    saved_backend = hp.get(BACKEND_KEY, default_backend(config["algo"]))
    if spec.backend is not None and spec.backend != saved_backend:
        raise ValueError(
            f"--backend {spec.backend} with {where}: a resumed run keeps the backend of its "
            f"config.yml ({saved_backend})"
        )
    if spec.n_envs is not None and spec.n_envs != hp["n_envs"]:
        raise ValueError(
            f"--n-envs {spec.n_envs} with {where}: a resumed run keeps the n_envs of its "
            f"config.yml ({hp['n_envs']})"
        )
    if spec.out is not None and Path(spec.out).resolve() != run_dir.resolve():
        raise ValueError(f"--out {spec.out} with {where}: a resumed run stays in its directory")
    source = str(run_dir / "config.yml")
    from_scratch = check_hyperparams(config["algo"], config["env_id"], hp, source)
    checkpoint, done, refused = latest_checkpoint(run_dir, split(hp)[0])
    if done >= hp["n_timesteps"]:
        raise ValueError(f"{run_dir} is finished: {checkpoint.name} holds {done} steps")
    check_writable(run_dir)
    meta_path = run_dir / "run.json"
    previous = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    stats = checkpoint_stats(checkpoint, split(hp)[0])
    return RunConfig(
        **_names(config),
        from_scratch=from_scratch,
        hyperparams=MappingProxyType(hp),
        run_dir=run_dir,
        attempt=previous.get("resumes", -1) + 1,
        resume=Resume(checkpoint, done, stats, tuple(refused)),
        argv=argv,
        **options,
    )
