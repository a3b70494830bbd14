"""Run directories and their metadata, shared by ``python -m train`` and ``train.rllib``.

Layout of a ``python -m train`` run (``RUN_DIR``; ``train.rllib`` documents its own)::

    config.yml            resolved hyperparameters (+ env id, algo, seed, timesteps)
    command.txt           every command line that wrote to this run (train, then resumes)
    run.json              seed, git revision, library versions, seed ranges, wall time, and
                          ``attempts``: where each attempt started, the checkpoints it refused,
                          its block of seed children
    model.zip             final model            vecnormalize.pkl / .json  its obs statistics
    best_model.zip        EvalCallback's best    evaluations.npz           EvalCallback results
    checkpoints/          periodic model + VecNormalize checkpoints of SB3's CheckpointCallback
                          (model_N_steps.zip, model_vecnormalize_N_steps.pkl; ``--resume``
                          starts from the latest usable one, refusing a damaged one by name
                          (:func:`checkpoint_problem`), and trains to the budget)
    tb/                   TensorBoard logs
    report/               held-out evaluation vs the baselines (results.md, results.json, *.png)
"""

from __future__ import annotations

import importlib
import json
import pickle
import re
import shlex
import subprocess
import sys
import time
import zipfile
from pathlib import Path

from agents.learners import SB3, SBX, default_backend
from agents.pretrained import stats_for
from tether_env.evaluation import HELD_OUT_SEED

from .config import PROVENANCE, ConfigError, read_yaml, to_yaml
from .seeds import eval_callback_seed

MODEL_FILE = "model.zip"
EVALUATIONS_FILE = "evaluations.npz"
# SB3's CheckpointCallback(name_prefix=CHECKPOINT_PREFIX, save_vecnormalize=True) writes
# checkpoints/model_N_steps.zip and checkpoints/model_vecnormalize_N_steps.pkl
CHECKPOINT_PREFIX = "model"
CHECKPOINT_NAME = re.compile(rf"{CHECKPOINT_PREFIX}_(\d+)_steps\.zip")


def git_revision() -> dict:
    """Commit hash and whether the work tree is dirty (None outside a git checkout)."""
    root = Path(__file__).resolve().parents[2]  # the repository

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


RUN_DIR_PATTERN = "runs/ALGO/ENV_sSEED_TIMESTAMP"  # default_run_dir's, as --help names it


def default_run_dir(env_id: str, algo: str, seed: int) -> Path:
    """``RUN_DIR_PATTERN``: ``runs/ALGO/ENV_sSEED_TIMESTAMP`` (ENV without the namespace)."""
    name = env_id.split("/")[-1]
    return Path("runs") / algo / f"{name}_s{seed}_{time.strftime('%Y%m%d-%H%M%S')}"


def append_command(run_dir: Path, argv: list[str] | None = None, module: str = "train") -> None:
    """Append ``python -m MODULE ARGV`` (default: this process's arguments) to command.txt, its
    absolute paths relative to the repository (``train.reporting.aggregate.portable_command``:
    a shipped run's record holds no machine's paths)."""
    from ..reporting.aggregate import portable_command

    run_dir.mkdir(parents=True, exist_ok=True)
    argv = sys.argv[1:] if argv is None else argv
    with open(run_dir / "command.txt", "a") as f:
        f.write(shlex.join(["python", "-m", module, *portable_command(list(argv))]) + "\n")


def library_versions(*modules: str) -> dict:
    """Python's and each importable module's ``__version__``."""
    return {
        "python": sys.version.split()[0],
        **{name: importlib.import_module(name).__version__ for name in modules},
    }


def merge_run_json(run_dir: Path, **fields) -> dict:
    """Merge ``fields`` into ``run_dir/run.json`` (created if missing); returns the result."""
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / "run.json"
    meta = json.loads(path.read_text()) if path.exists() else {}
    meta.update(fields)
    path.write_text(json.dumps(meta, indent=1))
    return meta


# the libraries whose versions run.json records, by backend
BACKEND_LIBRARIES = {
    SB3: ("torch", "stable_baselines3", "gymnasium", "tether_env"),
    SBX: ("torch", "stable_baselines3", "sbx", "jax", "flax", "gymnasium", "tether_env"),
}


# libraries an algorithm's class builds on besides its backend's (agents.ars: sb3-contrib's ARS)
ALGO_LIBRARIES = {"ars": ("sb3_contrib",)}


def run_backend(config: dict) -> str:
    """The backend of a resolved config (a run from before backends: its algorithm's default)."""
    return (config.get("hyperparams") or {}).get("backend") or default_backend(config["algo"])


def update_metadata(run_dir: Path, config: dict, git: dict | None = None, **extra) -> dict:
    """Write config.yml and merge ``extra`` into run.json (seed, git revision, versions, ...).
    ``git``: the revision of the code that runs (None: the checkout's now). A run passes the one
    it started with, so that a commit made while it trains is not recorded as its code."""
    backend = run_backend(config)
    meta = merge_run_json(
        run_dir,
        env_id=config["env_id"],
        algo=config["algo"],
        backend=backend,
        seed=config["seed"],
        from_scratch=bool(config.get("from_scratch", False)),
        made_by=PROVENANCE.get(config["algo"], config["algo"]),
        git=git if git is not None else git_revision(),
        versions=library_versions(
            *BACKEND_LIBRARIES[backend], *ALGO_LIBRARIES.get(config["algo"], ())
        ),
        seed_ranges={  # see train/running/seeds.py
            "train": f"SeedSequence({config['seed']}) children, n_envs per block",
            "eval_callback": f"SeedSequence({eval_callback_seed(config['seed'])}) children",
            "held_out_report": HELD_OUT_SEED,
        },
        **extra,
    )
    (run_dir / "config.yml").write_text(to_yaml(config))
    return meta


# the members of a model archive a resume needs, by backend: SBX writes SB3's archive with its
# JAX states pickled into ``data`` and no torch state dicts
MODEL_MEMBERS = {SB3: ("data", "policy.pth"), SBX: ("data",)}
RUN_CONFIG_KEYS = ("env_id", "algo", "seed", "hyperparams")


def load_run_config(run_dir: Path) -> dict:
    """The resolved config (``config.yml``) of a ``python -m train`` run directory; anything
    else (no such file, a run of ``train.rllib``, a file that does not parse) raises, naming
    the directory."""
    path = Path(run_dir) / "config.yml"
    if not path.is_file():
        other = " (a train.rllib run: resume it with python -m train.rllib)"
        rllib = (Path(run_dir) / "config.json").is_file()
        raise FileNotFoundError(
            f"{run_dir} is not a run directory of python -m train (no config.yml)"
            + (other if rllib else "")
        )
    config = read_yaml(path)
    missing = [k for k in RUN_CONFIG_KEYS if not isinstance(config, dict) or k not in config]
    if missing:
        raise ConfigError(f"{path}: not a run's config (missing {missing})")
    if not isinstance(config["hyperparams"], dict):
        raise ConfigError(f"{path}: hyperparams must be a mapping")
    return config


def checkpoint_problem(model: Path, stats: Path | None, backend: str = SB3) -> str | None:
    """Why a checkpoint cannot be resumed from (None if it can): the model archive must open,
    hold the members of ``backend``'s archive and pass its CRC checks; ``stats`` (its
    VecNormalize pickle, None for a run without) must unpickle. A SIGKILL during a save leaves
    either file truncated."""
    try:
        with zipfile.ZipFile(model) as archive:
            missing = [m for m in MODEL_MEMBERS[backend] if m not in archive.namelist()]
            if missing:  # a truncated archive may open as the torch archive nested in it
                return f"not an SB3 model archive (no {missing}: truncated or overwritten?)"
            broken = archive.testzip()
            if broken is not None:
                return f"{broken} in the archive fails its CRC check"
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        return f"not a readable zip archive ({exc})"
    if stats is None:
        return None
    if not stats.is_file():
        return f"its VecNormalize statistics {stats.name} are missing"
    try:
        with open(stats, "rb") as f:
            pickle.load(f)
    # a truncated or overwritten pickle fails in any of many ways (EOFError, UnpicklingError,
    # a bad opcode's ValueError, a half-read class name's AttributeError ...): each means the
    # file is unusable, which is all this probe reports
    except Exception as exc:  # noqa: BLE001
        return f"its VecNormalize statistics {stats.name} do not unpickle ({type(exc).__name__})"
    return None


def checkpoint_stats(checkpoint: Path, run: dict) -> str | None:
    """The VecNormalize pickle saved with ``checkpoint`` (None when the run is not normalised)."""
    if not run.get("normalize"):
        return None
    path = stats_for(checkpoint)
    if path.suffix != ".pkl":  # model.zip: vecnormalize.pkl beside vecnormalize.json
        path = path.with_suffix(".pkl")
    return str(path)


def latest_checkpoint(run_dir: Path, run: dict | None = None) -> tuple[Path, int, list[str]]:
    """The newest usable model of a run, its env steps, and the newer ones refused (one line
    each, naming the file and why): ``model.zip`` once the run has finished (steps from
    run.json), else the checkpoint in ``checkpoints/`` with the most steps that passes
    :func:`checkpoint_problem` (with its VecNormalize statistics when ``run`` normalises)."""
    final = run_dir / MODEL_FILE
    meta_path = run_dir / "run.json"
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    if final.is_file() and "total_timesteps" in meta:  # else killed between the two writes
        return final, int(meta["total_timesteps"]), []
    found = sorted(
        (
            (int(match.group(1)), path)
            for path in (run_dir / "checkpoints").glob("model_*_steps.zip")
            if (match := CHECKPOINT_NAME.fullmatch(path.name))
        ),
        reverse=True,
    )
    refused = []
    for steps, path in found:
        stats = checkpoint_stats(path, run or {})
        backend = (run or {}).get("backend") or SB3
        problem = checkpoint_problem(path, Path(stats) if stats else None, backend)
        if problem is None:
            return path, steps, refused
        refused.append(f"refused checkpoint {path}: {problem}")
    if not found:
        raise FileNotFoundError(f"{run_dir} has no {MODEL_FILE} and no checkpoint to resume from")
    raise FileNotFoundError(f"{run_dir} has no usable checkpoint: " + "; ".join(refused))
