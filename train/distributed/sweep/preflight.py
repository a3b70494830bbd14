"""Up-front checks of ``python -m train.sweep``: what a sweep could not use is refused before Ray
starts, naming the flag, file, line or key (:mod:`.grid` validates the sweep file's own keys;
these are the checks that need the running group: its hyperparameter files and their checks)."""

from __future__ import annotations

import argparse
from pathlib import Path

from tether_env.cli import check_writable

from ...running.config import HYPERPARAMS_DIR, check_algo_keys, load_hyperparams, read_yaml
from ...running.runconfig import DEFAULTS, check_hyperparams
from .grid import load_sweep, sweep_path
from .search import SWEEP_FILE  # the sweep file a sweep's directory keeps

COUNT_FLAGS = ("timesteps", "num_samples", "num_cpus")


def check_sweep_args(args: argparse.Namespace) -> None:
    """Refuse the options of a sweep that could not run: a count below 1, an ``--out`` that
    holds a sweep or cannot be written, a ``--resume`` of a directory that holds none, a sweep
    file that is not valid YAML (its line), and a base config (with the search space's keys)
    that the sweep's algorithm does not take."""
    for name in COUNT_FLAGS:
        value = getattr(args, name, None)
        if value is not None and value < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be >= 1, got {value}")
    if args.resume:
        if not (Path(args.resume) / SWEEP_FILE).is_file():
            raise FileNotFoundError(f"--resume {args.resume}: no {SWEEP_FILE}, not a sweep")
        read_yaml(Path(args.resume) / SWEEP_FILE)
        return
    if args.out is not None:
        if (Path(args.out) / SWEEP_FILE).exists():
            raise FileExistsError(f"{args.out} already holds a sweep; use --resume {args.out}")
        try:
            check_writable(args.out)
        except OSError as exc:
            raise type(exc)(f"--out: {exc}") from None
    if args.sweep:
        check_sweep_file(args.sweep, args.env, args.timesteps)


def check_sweep_file(name: str, env_id: str | None = None, timesteps: int | None = None) -> None:
    """The sweep file parses (else its line is named), and its base config, with the space's
    keys and the ``timesteps`` override, suits its algorithm (:func:`check_hyperparams`)."""
    path = sweep_path(name)
    if path.is_file():
        read_yaml(path)  # a syntax error names the line before load_sweep reads it
    spec = load_sweep(name, env_id=env_id, timesteps=timesteps)
    source = f"{path} (base config {spec.config or HYPERPARAMS_DIR / f'{spec.algo}.yml'})"
    hp = {**DEFAULTS, **load_hyperparams(spec.algo, spec.env_id, spec.config)}
    if spec.timesteps is not None:
        hp["n_timesteps"] = spec.timesteps
    if spec.n_envs is not None:
        hp["n_envs"] = spec.n_envs
    check_hyperparams(spec.algo, spec.env_id, hp, source)
    searched = {key.split(".")[0]: hp.get(key.split(".")[0]) for key in spec.space}
    check_algo_keys(spec.algo, {**hp, **searched}, f"{path}: space")
