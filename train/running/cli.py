"""Command line of ``python -m train`` (thin argparse over :mod:`train.running.runconfig` and
:func:`train.running.run.execute`).

With no arguments it runs the main job: PPO from scratch on the default env
(``tether_env.DEFAULT_ENV_ID``) with the budget of ``train/hyperparams/ppo.yml``, then evaluates
the agent against the three baselines on held-out episodes, prints the table and writes the
report into the run directory (the README gives the measured time). Bad input is refused before
any work, in one line (:mod:`tether_env.cli`).
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

import tether_env
from agents.learners import BACKENDS, JAX_EXTRA
from tether_env.cli import ArgumentParser, nonnegative_int, positive_int, refusals, writable_dir

from .config import ALGOS, DEFAULT_ALGO, HYPERPARAMS_DIR, load_hyperparams
from .runconfig import DEFAULTS, RunSpec, resolve_run
from .rundir import RUN_DIR_PATTERN
from .seeds import TRAIN_SEED_LIMIT, check_train_seed
from .threads import single_thread_xla

REPO = Path(__file__).resolve().parents[2]


def train_seed(text: str) -> int:
    """``type=`` of ``--seed``: an integer in the training range (:mod:`train.running.seeds`)."""
    import argparse

    value = nonnegative_int(text)
    try:
        return check_train_seed(value)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--seed ")) from None


def main_job() -> str:
    """The sentence of ``--help`` on what no arguments run, from the code's defaults."""
    hp = {**DEFAULTS, **load_hyperparams(DEFAULT_ALGO, tether_env.DEFAULT_ENV_ID)}
    budget, episodes = hp["n_timesteps"], hp["report_episodes"]
    config = (HYPERPARAMS_DIR / f"{DEFAULT_ALGO}.yml").relative_to(REPO)
    return (
        f"With no arguments it runs the main job: {DEFAULT_ALGO.upper()} from scratch on "
        f"{tether_env.DEFAULT_ENV_ID} for {budget:,} env steps (the budget of {config}), then "
        f"evaluates the agent against the three baselines on {episodes} held-out episodes, "
        "prints the table and writes the report into the run directory."
    )


def progress_interval_s() -> float:
    """Seconds between the progress lines written when stdout is not a terminal."""
    from .callbacks import ProgressLines

    return inspect.signature(ProgressLines).parameters["interval_s"].default


def parser() -> ArgumentParser:
    config_dir = HYPERPARAMS_DIR.relative_to(REPO)
    p = ArgumentParser(prog="python -m train", description=main_job())
    p.add_argument(
        "--env",
        default=None,
        choices=tether_env.ENV_IDS,
        metavar="ID",
        help=f"env id, one of {list(tether_env.ENV_IDS)} (None: {tether_env.DEFAULT_ENV_ID}, "
        "or the run's with --resume)",
    )
    p.add_argument(
        "--algo",
        default=None,
        choices=ALGOS,
        help="algorithm; a plain name learns from scratch, bc_* starts from a behaviour clone of "
        f"the damper, residual_ppo learns a correction on the damper (None: {DEFAULT_ALGO}, or "
        "the run's with --resume)",
    )
    p.add_argument(
        "--timesteps",
        type=positive_int,
        default=None,
        help="env steps to train, >= 1 (None: n_timesteps of the config); not with --resume, "
        "which trains to the budget of the run's config.yml",
    )
    p.add_argument(
        "--seed",
        type=train_seed,
        default=None,
        help=f"training seed in [0, {TRAIN_SEED_LIMIT - 1}]; the sub-env seeds are spawned from "
        "SeedSequence(seed), see train/running/seeds.py (None: 0, or the run's with --resume)",
    )
    p.add_argument(
        "--n-envs",
        type=positive_int,
        default=None,
        help="parallel envs, >= 1 (None: the config's n_envs)",
    )
    p.add_argument(
        "--backend",
        default=None,
        choices=BACKENDS,
        help="the library the algorithm runs on: sb3 (Stable-Baselines3, torch) or sbx (SBX, "
        f"JAX: {JAX_EXTRA}); tqc and crossq run on sbx only (None: the config's backend key, "
        "else the algorithm's first: sb3 where it has one)",
    )
    p.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="hyperparameter YAML keyed by env id, or a run's config.yml "
        f"(None: {config_dir}/ALGO.yml)",
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="RUN_DIR",
        help="continue the interrupted run in RUN_DIR from its latest usable checkpoint (model "
        "and VecNormalize statistics; a corrupt one is refused by name and the one before it "
        "used) up to its budget (its config is reused)",
    )
    p.add_argument(
        "--out",
        type=writable_dir,
        default=None,
        metavar="RUN_DIR",
        help=f"run directory (None: {RUN_DIR_PATTERN})",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="hide the progress display (a bar in a terminal, a line every "
        f"{progress_interval_s():g} s otherwise)",
    )
    p.add_argument(
        "--no-report", action="store_true", help="skip the held-out evaluation report at the end"
    )
    p.add_argument("-v", "--verbose", type=nonnegative_int, default=1, help="verbosity (0: quiet)")
    return p


def main(argv: list[str] | None = None) -> int:
    single_thread_xla()  # before anything imports JAX (an SBX algorithm, when resolved)
    from .run import execute

    argv = sys.argv[1:] if argv is None else list(argv)
    p = parser()
    args = p.parse_args(argv)
    spec = RunSpec(
        env_id=args.env,
        algo=args.algo,
        timesteps=args.timesteps,
        seed=args.seed,
        n_envs=args.n_envs,
        backend=args.backend,
        config_file=args.config,
        out=None if args.out is None else str(args.out),
        progress_bar=not args.no_progress,
        report=not args.no_report,
        verbose=args.verbose,
    )
    if args.resume and args.config:
        p.error("--config with --resume: a resumed run trains with its own config.yml")
    with refusals(p):  # every check of the input; the work below is outside
        run = resolve_run(spec, args.resume, argv)
    run_dir = execute(run)  # the report prints its own table
    print(f"run directory: {run_dir}")
    return 0
