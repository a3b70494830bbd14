"""The learnability landscape: the return along the straight path from the zero action (the sine
law) to a classical controller, a = alpha x baseline(obs), alpha in [0, 1].

A local learner started at the zero action (PPO from a fresh policy) follows this path; where the
mean return falls or stays flat along it, small exploration sees no way towards the solution.

    python -m train.homotopy --env tether_env/Retrieve-v2 --compare tether_env/Retrieve-v1

prints, per env id and baseline path, the mean return over ``--episodes`` scenarios (episode i
uses seed ``--seed`` + i; the default range lies outside training, EvalCallback and held-out
seeds), the median episode length in steps and the mean slack fraction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import tether_env
from agents import ShapingDamperPolicy, SmoothShapingPolicy
from tether_env.cli import ArgumentParser, finite_float, nonnegative_int, positive_int

from ..reporting.evaluate import run_episodes

PATHS = {"smooth": SmoothShapingPolicy, "damper": ShapingDamperPolicy}
DEFAULT_ALPHAS = (0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0)
DEFAULT_PATHS = ("smooth", "damper")  # the paths of a run without --path, in table order
HOMOTOPY_SEED = 4_000_000  # outside the training, EvalCallback, held-out and test seed ranges


class ScaledPolicy:
    """alpha x ``policy``'s action (SB3 ``predict`` interface); alpha = 0 is the sine law."""

    def __init__(self, policy, alpha: float) -> None:
        if not np.isfinite(alpha):
            raise ValueError(f"alpha must be finite, got {alpha!r}")
        self.policy = policy
        self.alpha = float(alpha)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        action, state = self.policy.predict(observation, state, episode_start, deterministic)
        return (self.alpha * np.asarray(action)).astype(np.float32), state


@dataclass(frozen=True)
class PathPoint:
    """Mean return, median episode steps and mean slack fraction at one alpha."""

    alpha: float
    return_mean: float
    steps_median: float
    slack_fraction_mean: float
    success_rate: float


def path_returns(
    env_id: str,
    path: str,
    alphas=DEFAULT_ALPHAS,
    episodes: int = 24,
    seed: int = HOMOTOPY_SEED,
    **env_kwargs,
) -> list[PathPoint]:
    """The return along ``path`` (a key of ``PATHS``) on the same ``episodes`` scenarios at each
    alpha."""
    if path not in PATHS:
        raise ValueError(f"path must be one of {sorted(PATHS)}, got {path!r}")
    if int(episodes) < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes!r}")
    import gymnasium as gym

    probe = gym.make(env_id, **env_kwargs)
    baseline = PATHS[path](probe)
    probe.close()
    points = []
    for alpha in alphas:
        eps, _ = run_episodes(
            env_id, ScaledPolicy(baseline, alpha), int(episodes), seed, trace=False, **env_kwargs
        )
        col = {
            k: np.array([e[k] for e in eps], dtype=float)
            for k in ("episode_return", "episode_steps", "slack_fraction", "is_success")
        }
        points.append(
            PathPoint(
                alpha=float(alpha),
                return_mean=float(col["episode_return"].mean()),
                steps_median=float(np.median(col["episode_steps"])),
                slack_fraction_mean=float(col["slack_fraction"].mean()),
                success_rate=float(col["is_success"].mean()),
            )
        )
    return points


def rise_report(points: list[PathPoint], min_step_share: float = 0.005, upto: float = 0.6):
    """(non-decreasing, every step on [0, ``upto``] rises by >= ``min_step_share`` of the total
    rise, the total rise) of a path."""
    ret = np.array([p.return_mean for p in points])
    alpha = np.array([p.alpha for p in points])
    total = float(ret[-1] - ret[0])
    monotone = bool(np.all(np.diff(ret) >= 0.0))
    early = np.flatnonzero(alpha <= upto + 1e-12)
    steps = np.diff(ret[early])
    graded = bool(total > 0 and np.all(steps >= min_step_share * total))
    return monotone, graded, total


def table(env_id: str, rows: dict[str, list[PathPoint]]) -> str:
    """Markdown table: one row per path, one column per alpha."""
    alphas = [p.alpha for p in next(iter(rows.values()))]
    head = "| " + env_id + ", path | " + " | ".join(f"α = {a:g}" for a in alphas) + " |"
    lines = [head, "|---" * (len(alphas) + 1) + "|"]
    for name, points in rows.items():
        cells = [
            f"{p.return_mean:.1f} ({p.steps_median:.0f}; {p.slack_fraction_mean:.3f})"
            for p in points
        ]
        mono, graded, total = rise_report(points)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append(
            f"| {name}: rises | non-decreasing {mono}, graded on [0, 0.6] {graded}, "
            f"total rise {total:.1f} |" + " |" * (len(alphas) - 1)
        )
    return "\n".join(lines)


def parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m train.homotopy", description=__doc__.split("\n\n")[0])
    ids = {"choices": tether_env.ENV_IDS, "metavar": "ID"}
    p.add_argument("--env", action="append", required=True, help="env id (repeatable)", **ids)
    p.add_argument(
        "--compare", action="append", default=[], help="more env ids, e.g. the v1 id", **ids
    )
    p.add_argument(
        "--path",
        action="append",
        choices=sorted(PATHS),
        help=f"baseline path, repeatable (None: {' and '.join(DEFAULT_PATHS)})",
    )
    p.add_argument(
        "--alphas",
        type=finite_float,
        nargs="+",
        default=list(DEFAULT_ALPHAS),
        help="scales of the baseline action along the path (0: the sine law)",
    )
    p.add_argument("--episodes", type=positive_int, default=24, help="scenarios per alpha, >= 1")
    p.add_argument(
        "--seed",
        type=nonnegative_int,
        default=HOMOTOPY_SEED,
        help="first seed (episode i uses seed+i), outside the training and evaluation ranges",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    print("cells: mean return (median episode steps; mean slack fraction)")
    for env_id in [*args.env, *args.compare]:
        rows = {
            name: path_returns(env_id, name, args.alphas, args.episodes, args.seed)
            for name in (args.path or DEFAULT_PATHS)
        }
        print(table(env_id, rows), "\n", flush=True)
    return 0
