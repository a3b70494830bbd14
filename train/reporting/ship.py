"""Copy a trained run into ``agents/pretrained/<EnvName>/<algo>/`` and record its held-out results.

    python -m train.ship RUN_DIR [--model final|best|checkpoints/model_N_steps.zip] [--name ALGO]
        [--episodes 200]

Copies the chosen model (as ``model.zip``) with the VecNormalize statistics saved alongside it (as
``vecnormalize.json``; the pickle is not shipped), ``config.yml``, ``command.txt`` (its absolute
paths made relative, :func:`train.reporting.aggregate.portable_command`) and ``run.json`` (with
the chosen model recorded), then evaluates the shipped agent on held-out seeds and writes
``results.json`` and ``results.md`` there. An SBX model ships as its acting copy
(:func:`agents.learners.save_for_acting`: the actor without the critics and optimiser states,
which only a resume needs); an SB3 model as it is.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from agents.learners import SB3, save_for_acting
from agents.pretrained import PRETRAINED_DIR, load_agent, stats_for
from tether_env.evaluation import HELD_OUT_SEED

from .aggregate import portable_command_line
from .evaluate import evaluate

MAX_FILE_BYTES = 2_000_000


def portable_archive(src: Path, dest: Path) -> None:
    """Copy an SB3 ``model.zip``, its ``data`` member's ``tensorboard_log`` (the training
    machine's directory, which acting never reads) set to null: a shipped archive then holds no
    path of the machine that trained it. Every other member is copied byte for byte."""
    import zipfile

    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "data":
                fields = json.loads(data)
                if fields.get("tensorboard_log") is not None:
                    fields["tensorboard_log"] = None
                    data = json.dumps(fields, indent=4).encode()
            zout.writestr(item, data)


def model_path(run_dir: Path, which: str) -> Path:
    if which == "final":
        return run_dir / "model.zip"
    if which == "best":
        return run_dir / "best_model.zip"
    return run_dir / which


def ship(
    run_dir: str | Path,
    which: str = "final",
    name: str | None = None,
    episodes: int = 200,
    seed: int = HELD_OUT_SEED,
    verbose: int = 1,
) -> Path:
    """Ship ``which`` model of ``run_dir``; returns the agent directory."""
    import yaml

    run_dir = Path(run_dir)
    model = model_path(run_dir, which)
    stats = stats_for(model)
    for path in (model, stats, run_dir / "config.yml"):
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing")
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    algo = name or config["algo"]
    dest = PRETRAINED_DIR / config["env_id"].split("/")[-1] / algo
    dest.mkdir(parents=True, exist_ok=True)
    trained = load_agent(model)
    if trained.backend == SB3:
        portable_archive(model, dest / "model.zip")
    else:
        save_for_acting(trained.model, dest / "model.zip")
    shutil.copyfile(stats, dest / "vecnormalize.json")
    shutil.copyfile(run_dir / "config.yml", dest / "config.yml")
    lines = (run_dir / "command.txt").read_text().splitlines()  # with no machine's paths
    (dest / "command.txt").write_text("".join(f"{portable_command_line(x)}\n" for x in lines))
    meta = json.loads((run_dir / "run.json").read_text())
    meta["shipped_model"] = str(model.relative_to(run_dir))
    meta["shipped_archive"] = "whole" if trained.backend == SB3 else "acting copy (actor only)"
    (dest / "run.json").write_text(json.dumps(meta, indent=1))
    for path in dest.iterdir():
        if path.stat().st_size > MAX_FILE_BYTES:
            raise ValueError(
                f"{path} is {path.stat().st_size} bytes (> {MAX_FILE_BYTES}); use a smaller network"
            )
    agent = load_agent(dest)
    result = evaluate(
        config["env_id"],
        ["damper"],
        episodes,
        seed,
        dest / "eval",
        verbose=0,
        named={f"{algo} (shipped)": agent},
    )
    summary = result["summaries"][f"{algo} (shipped)"]
    (dest / "results.json").write_text(
        json.dumps(
            {
                "env_id": config["env_id"],
                "algo": algo,
                "seed_range": result["seed_range"],
                "summary": summary,
                "sine_law": result["summaries"]["open-loop sine law"],
                "damper": result["summaries"]["shaping + damper"],
                "from_scratch": bool(config.get("from_scratch", False)),
                "backend": agent.backend,
            },
            indent=1,
        )
    )
    shutil.copyfile(dest / "eval" / "results.md", dest / "results.md")
    shutil.rmtree(dest / "eval")
    if verbose:
        print(
            f"shipped {model} -> {dest}: success {100 * summary['success_rate']:.1f} % on "
            f"{episodes} held-out episodes"
        )
    return dest


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m train.ship", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", help="training run directory")
    p.add_argument(
        "--model",
        default="final",
        help="final | best | a checkpoint path relative to the run directory",
    )
    p.add_argument("--name", default=None, help="algo name to ship under (default: the run's)")
    p.add_argument("--episodes", type=int, default=200, help="held-out episodes to record")
    args = p.parse_args(argv)
    ship(args.run_dir, args.model, args.name, args.episodes)
    return 0
