"""Run directories and their metadata, shared by ``python -m train`` and ``train.rllib``.

Layout of a ``python -m train`` run (``RUN_DIR``; ``train.rllib`` documents its own)::

    config.yml            resolved hyperparameters (+ env id, algo, seed, timesteps)
    command.txt           every command line that wrote to this run (train, then resumes)
    run.json              seed, git revision, library versions, seed ranges, wall time
    model.zip             final model            vecnormalize.pkl / .json  its obs statistics
    best_model.zip        EvalCallback's best    evaluations.npz           EvalCallback results
    checkpoints/          periodic model + VecNormalize checkpoints of SB3's CheckpointCallback
                          (model_N_steps.zip, model_vecnormalize_N_steps.pkl; ``--resume``
                          starts from the latest one, or from model.zip, and trains to the budget)
    tb/                   TensorBoard logs
    report/               held-out evaluation vs the baselines (results.md, results.json, *.png)
"""

from __future__ import annotations

import importlib
import json
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

from agents.pretrained import stats_for
from tether_env.evaluation import HELD_OUT_SEED

from .config import PROVENANCE, to_yaml
from .seeds import eval_callback_seed

MODEL_FILE = "model.zip"
EVALUATIONS_FILE = "evaluations.npz"
# SB3's CheckpointCallback(name_prefix=CHECKPOINT_PREFIX, save_vecnormalize=True) writes
# checkpoints/model_N_steps.zip and checkpoints/model_vecnormalize_N_steps.pkl
CHECKPOINT_PREFIX = "model"
CHECKPOINT_NAME = re.compile(rf"{CHECKPOINT_PREFIX}_(\d+)_steps\.zip")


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


def default_run_dir(env_id: str, algo: str, seed: int) -> Path:
    """``runs/ALGO/ENV_sSEED_TIMESTAMP`` (ENV without the namespace)."""
    name = env_id.split("/")[-1]
    return Path("runs") / algo / f"{name}_s{seed}_{time.strftime('%Y%m%d-%H%M%S')}"


def append_command(run_dir: Path, argv: list[str] | None = None, module: str = "train") -> None:
    """Append ``python -m MODULE ARGV`` (default: this process's arguments) to command.txt."""
    run_dir.mkdir(parents=True, exist_ok=True)
    argv = sys.argv[1:] if argv is None else argv
    with open(run_dir / "command.txt", "a") as f:
        f.write(shlex.join(["python", "-m", module, *argv]) + "\n")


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


def update_metadata(run_dir: Path, config: dict, **extra) -> dict:
    """Write config.yml and merge ``extra`` into run.json (seed, git revision, versions, ...)."""
    meta = merge_run_json(
        run_dir,
        env_id=config["env_id"],
        algo=config["algo"],
        seed=config["seed"],
        from_scratch=bool(config.get("from_scratch", False)),
        made_by=PROVENANCE.get(config["algo"], config["algo"]),
        git=git_revision(),
        versions=library_versions("torch", "stable_baselines3", "gymnasium", "tether_env"),
        seed_ranges={  # see train/seeds.py
            "train": f"SeedSequence({config['seed']}) children, n_envs per block",
            "eval_callback": f"SeedSequence({eval_callback_seed(config['seed'])}) children",
            "held_out_report": HELD_OUT_SEED,
        },
        **extra,
    )
    (run_dir / "config.yml").write_text(to_yaml(config))
    return meta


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
    path = stats_for(checkpoint)
    if path.suffix != ".pkl":  # model.zip: vecnormalize.pkl beside vecnormalize.json
        path = path.with_suffix(".pkl")
    if not path.is_file():
        raise FileNotFoundError(f"{path} (the VecNormalize statistics of {checkpoint}) is missing")
    return str(path)
