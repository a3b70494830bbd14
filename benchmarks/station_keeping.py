"""Where the constant-length law fails on StationKeep-v2, as a function of spin and eccentricity.

For each cell of a (spin, e) grid, ``--episodes`` scenarios of the task (seeds ``--seed`` + i,
the task's own perturbations, spin and e set by reset options) are run under the zero action
(the lengths held constant) and under the shaping + damper baseline; the failure share of each is
written as a figure and a JSON (``--out``, default docs/figures/StationKeep-v2/):

    python benchmarks/station_keeping.py --episodes 6

The task's ranges (``tether_env/StationKeep-v2``: spin U[0.65, 1.2], e U(0, 0.3)) were chosen
from this map: the constant law fails in a large share of it, the damper in a small one.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import tether_env  # noqa: F401 - registers the ids
from agents import ShapingDamperPolicy, SineLawPolicy
from tether_env.evaluation import run_episodes
from tether_env.figures import agg_figure

ENV_ID = "tether_env/StationKeep-v2"
SPINS = (0.65, 0.75, 0.85, 0.95, 1.05, 1.2)
ECCENTRICITIES = (0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
POLICIES = {
    "constant lengths (zero action)": SineLawPolicy,
    "shaping + damper": ShapingDamperPolicy,
}
STUDY_SEED = 5_000_000  # outside the training, EvalCallback, held-out and homotopy ranges
OUT = Path(__file__).resolve().parent.parent / "docs" / "figures" / "StationKeep-v2"


def failure_map(episodes: int, seed: int) -> dict[str, list[list[float]]]:
    """{policy label: failure share [spin index][e index]} over ``episodes`` scenarios a cell."""
    import gymnasium as gym

    env = gym.make(ENV_ID).unwrapped
    out = {}
    for label, cls in POLICIES.items():
        policy = cls(env)
        rows = []
        for spin in SPINS:
            row = []
            for ecc in ECCENTRICITIES:
                options = {"spin_rate": spin, "eccentricity": ecc}
                eps, _ = run_episodes(ENV_ID, policy, episodes, seed, trace=False, options=options)
                row.append(1.0 - float(np.mean([e["is_success"] for e in eps])))
            rows.append(row)
            print(label, spin, np.round(row, 2).tolist(), flush=True)
        out[label] = rows
    return out


def plot(maps: dict, episodes: int, path: Path) -> None:
    fig = agg_figure((4.2 * len(maps), 3.4), 100)
    for k, (label, share) in enumerate(maps.items()):
        ax = fig.add_subplot(1, len(maps), k + 1)
        image = ax.imshow(
            np.asarray(share), origin="lower", vmin=0.0, vmax=1.0, cmap="magma_r", aspect="auto"
        )
        ax.set_xticks(range(len(ECCENTRICITIES)), [f"{e:g}" for e in ECCENTRICITIES], fontsize=7)
        ax.set_yticks(range(len(SPINS)), [f"{s:g}" for s in SPINS], fontsize=7)
        ax.set_xlabel("eccentricity e", fontsize=8)
        ax.set_ylabel("spin beta'_0 at perigee", fontsize=8)
        ax.set_title(f"{label}: failure share", fontsize=8)
        for i in range(len(SPINS)):
            for j in range(len(ECCENTRICITIES)):
                ax.text(j, i, f"{share[i][j]:.2f}", ha="center", va="center", fontsize=6)
        fig.colorbar(image, ax=ax, fraction=0.046)
    fig.suptitle(f"{ENV_ID}: {episodes} scenarios per cell", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=6, help="scenarios per cell")
    p.add_argument("--seed", type=int, default=STUDY_SEED, help="first seed")
    p.add_argument("--out", type=Path, default=OUT, help="output directory")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    args.out.mkdir(parents=True, exist_ok=True)
    maps = failure_map(args.episodes, args.seed)
    result = {
        "env_id": ENV_ID,
        "command": "python benchmarks/station_keeping.py " + " ".join(argv or []),
        "episodes_per_cell": args.episodes,
        "seed": args.seed,
        "spins": list(SPINS),
        "eccentricities": list(ECCENTRICITIES),
        "failure_share": maps,
        "mean_failure_share": {k: float(np.mean(v)) for k, v in maps.items()},
    }
    (args.out / "failure_map.json").write_text(json.dumps(result, indent=1) + "\n")
    plot(maps, args.episodes, args.out / "failure_map.png")
    print(json.dumps(result["mean_failure_share"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
