"""``python -m train.sweep``: the command line."""

from __future__ import annotations

import argparse
from pathlib import Path

from tether_env.cli import ArgumentParser, refusals

from . import __doc__ as PACKAGE_DOC
from .grid import load_sweep
from .preflight import check_sweep_args
from .search import run_sweep


def parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog="python -m train.sweep", description=PACKAGE_DOC.split("\n\n")[0])
    p.add_argument(
        "sweep",
        nargs="?",
        help="sweep name (train/distributed/sweeps/NAME.yml) or path to a sweep file",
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
    with refusals(p):  # one line, before Ray starts (:mod:`.preflight`)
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
