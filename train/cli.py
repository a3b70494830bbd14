"""Command line of ``python -m train`` (thin argparse over :func:`train.run.train`).

With no arguments it runs the main job: PPO from scratch on ``tether_env/Deploy-v1`` with the
budget of ``train/hyperparams/ppo.yml``, then evaluates the agent against the three baselines on
200 held-out episodes, prints the table and writes the report into the run directory (the
README gives the measured time).
"""

from __future__ import annotations

import argparse
import sys

import tether_env

from .config import ALGOS
from .run import RunSpec, train


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m train",
        description=__doc__.split("\n\n")[1],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument(
        "--env",
        default=tether_env.DEFAULT_ENV_ID,
        choices=tether_env.ENV_IDS,
        metavar="ID",
        help=f"env id, one of {list(tether_env.ENV_IDS)}",
    )
    p.add_argument(
        "--algo",
        default="ppo",
        choices=ALGOS,
        help="algorithm; a plain name learns from scratch, bc_* starts from a behaviour clone of "
        "the damper, residual_ppo learns a correction on the damper",
    )
    p.add_argument(
        "--timesteps",
        type=int,
        default=None,
        help="env steps to train (None: n_timesteps of the config); not with --resume, which "
        "trains to the budget of the run's config.yml",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="training seed; the sub-env seeds are spawned from SeedSequence(seed), see "
        "train/seeds.py (must stay below 1_000_000)",
    )
    p.add_argument(
        "--n-envs", type=int, default=None, help="parallel envs (None: the config's n_envs)"
    )
    p.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="hyperparameter YAML keyed by env id, or a run's config.yml "
        "(None: train/hyperparams/ALGO.yml)",
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="RUN_DIR",
        help="continue the interrupted run in RUN_DIR from its latest checkpoint (model and "
        "VecNormalize statistics) up to its budget (its config is reused)",
    )
    p.add_argument(
        "--out",
        default=None,
        metavar="RUN_DIR",
        help="run directory (None: runs/ALGO/ENV_sSEED_TIMESTAMP)",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="hide the progress display (a bar in a terminal, a line every 30 s otherwise)",
    )
    p.add_argument(
        "--no-report", action="store_true", help="skip the held-out evaluation report at the end"
    )
    p.add_argument("-v", "--verbose", type=int, default=1, help="verbosity (0 = quiet)")
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parser().parse_args(argv)
    spec = RunSpec(
        env_id=args.env,
        algo=args.algo,
        timesteps=args.timesteps,
        seed=args.seed,
        n_envs=args.n_envs,
        config_file=args.config,
        out=args.out,
        progress_bar=not args.no_progress,
        report=not args.no_report,
        verbose=args.verbose,
    )
    run_dir = train(spec, resume=args.resume, argv=argv)  # the report prints its own table
    print(f"run directory: {run_dir}")
    return 0
