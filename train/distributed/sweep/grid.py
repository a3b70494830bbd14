"""A sweep file and its grid: the :class:`SweepSpec`, the search space (Tune samplers, dotted
keys into nested hyperparameters) and each trial's hyperparameters."""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

import tether_env
from tether_env import DEFAULT_ENV_ID

from ...running.config import ALGOS, load_hyperparams
from ...running.seeds import check_train_seed
from .schedulers import check_scheduler

SWEEPS_DIR = Path(__file__).parent.parent / "sweeps"
REPO = Path(__file__).parents[3]  # train/distributed/sweep/grid.py
SAMPLERS = ("grid", "choice", "uniform", "loguniform", "randint")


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


def trial_budget(spec: SweepSpec) -> int:
    """Env steps per trial: the sweep's ``timesteps``, else the base config's ``n_timesteps``."""
    if spec.timesteps is not None:
        return int(spec.timesteps)
    return int(load_hyperparams(spec.algo, spec.env_id, spec.config)["n_timesteps"])


def sweep_path(name: str) -> Path:
    """``train/distributed/sweeps/NAME.yml`` for a bare name, else the path itself."""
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
        repo_relative = REPO / data["config"]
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
