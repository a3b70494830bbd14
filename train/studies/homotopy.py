"""The learnability landscape: the return along the straight path from the zero action (the sine
law) to a classical controller, a = alpha x baseline(obs), alpha in [0, 1].

A local learner started at the zero action (PPO from a fresh policy) follows this path; where the
mean return falls or stays flat along it, small exploration sees no way towards the solution.

    python -m train.homotopy --env tether_env/Retrieve-v2 --compare tether_env/Retrieve-v1

prints, per env id and baseline path, the mean return over ``--episodes`` scenarios (episode i
uses seed ``--seed`` + i; the default range lies outside training, EvalCallback and held-out
seeds), the median episode length in steps and the mean slack fraction.

The ``hold`` path keeps the damper's strain feedback whole and scales only its hold-back, the
open-loop offset target (``shaping_scale`` = alpha: 0 the sine law's lengths with the damper's
feedback, 1 the damper): it isolates the start, where the sine law pays out at its full rate.
``--gamma G`` adds the discounted return from the start, sum_k G^k r_k, the objective a learner
with that discount ranks the start by, and its rise row; ``--reward NAME=VALUE`` (repeatable) sets
a reward weight of the env, e.g. a training config's weights or ``shaping_gamma``:

    python -m train.homotopy --env tether_env/DeployStiff-v2 --path hold --gamma 0.9995 \
        --reward final_length=1500 --reward collapse=700 --reward shaping_gamma=0.9995
"""

from __future__ import annotations

from argparse import ArgumentTypeError
from dataclasses import dataclass

import numpy as np

import tether_env
from agents import ShapingDamperPolicy, SmoothShapingPolicy
from tether_env.cli import (
    ArgumentParser,
    finite_float,
    nonnegative_int,
    positive_int,
    refusals,
)

from ..reporting.evaluate import run_episodes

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


def _scaled(baseline):
    return lambda env, alpha: ScaledPolicy(baseline(env), alpha)


def _hold(env, alpha):
    return ShapingDamperPolicy(env, shaping_scale=alpha)


# path -> (env, alpha) -> the policy at alpha
PATHS = {
    "smooth": _scaled(SmoothShapingPolicy),
    "damper": _scaled(ShapingDamperPolicy),
    "hold": _hold,
}


@dataclass(frozen=True)
class PathPoint:
    """Mean return, median episode steps, mean slack fraction and success rate at one alpha;
    the mean discounted return from the start where a discount was given (else None)."""

    alpha: float
    return_mean: float
    steps_median: float
    slack_fraction_mean: float
    success_rate: float
    discounted_mean: float | None = None


def path_returns(
    env_id: str,
    path: str,
    alphas=DEFAULT_ALPHAS,
    episodes: int = 24,
    seed: int = HOMOTOPY_SEED,
    gamma: float | None = None,
    **env_kwargs,
) -> list[PathPoint]:
    """The return along ``path`` (a key of ``PATHS``) on the same ``episodes`` scenarios at each
    alpha; with ``gamma``, the discounted return from the start too."""
    if path not in PATHS:
        raise ValueError(f"path must be one of {sorted(PATHS)}, got {path!r}")
    if int(episodes) < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes!r}")
    import gymnasium as gym

    probe = gym.make(env_id, **env_kwargs).unwrapped
    points = []
    for alpha in alphas:
        policy = PATHS[path](probe, alpha)
        eps, _ = run_episodes(
            env_id, policy, int(episodes), seed, trace=False, gamma=gamma, **env_kwargs
        )
        keys = ("episode_return", "episode_steps", "slack_fraction", "is_success")
        keys += ("discounted_return",) if gamma is not None else ()
        col = {k: np.array([e[k] for e in eps], dtype=float) for k in keys}
        points.append(
            PathPoint(
                alpha=float(alpha),
                return_mean=float(col["episode_return"].mean()),
                steps_median=float(np.median(col["episode_steps"])),
                slack_fraction_mean=float(col["slack_fraction"].mean()),
                success_rate=float(col["is_success"].mean()),
                discounted_mean=(
                    float(col["discounted_return"].mean()) if gamma is not None else None
                ),
            )
        )
    probe.close()
    return points


def rise_report(
    points: list[PathPoint],
    min_step_share: float = 0.005,
    upto: float = 0.6,
    discounted: bool = False,
):
    """(non-decreasing, every step on [0, ``upto``] rises by >= ``min_step_share`` of the total
    rise, the total rise) of a path's mean return (``discounted``: its discounted return)."""
    ret = np.array([p.discounted_mean if discounted else p.return_mean for p in points])
    alpha = np.array([p.alpha for p in points])
    total = float(ret[-1] - ret[0])
    monotone = bool(np.all(np.diff(ret) >= 0.0))
    early = np.flatnonzero(alpha <= upto + 1e-12)
    steps = np.diff(ret[early])
    graded = bool(total > 0 and np.all(steps >= min_step_share * total))
    return monotone, graded, total


def table(env_id: str, rows: dict[str, list[PathPoint]], gamma: float | None = None) -> str:
    """Markdown table: one row per path, one column per alpha; with ``gamma`` (the points carry
    discounted returns), a row of discounted returns and success rates and its rise row too."""
    alphas = [p.alpha for p in next(iter(rows.values()))]
    head = "| " + env_id + ", path | " + " | ".join(f"α = {a:g}" for a in alphas) + " |"
    lines = [head, "|---" * (len(alphas) + 1) + "|"]
    pad = " |" * (len(alphas) - 1)
    for name, points in rows.items():
        cells = [
            f"{p.return_mean:.1f} ({p.steps_median:.0f}; {p.slack_fraction_mean:.3f})"
            for p in points
        ]
        mono, graded, total = rise_report(points)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append(
            f"| {name}: rises | non-decreasing {mono}, graded on [0, 0.6] {graded}, "
            f"total rise {total:.1f} |" + pad
        )
        if gamma is None:
            continue
        cells = [f"{p.discounted_mean:.1f} ({p.success_rate:.0%})" for p in points]
        lines.append(f"| {name}, γ = {gamma:g} | " + " | ".join(cells) + " |")
        mono, graded, total = rise_report(points, discounted=True)
        lines.append(
            f"| {name}, γ = {gamma:g}: rises | non-decreasing {mono}, graded on [0, 0.6] "
            f"{graded}, total rise {total:.1f} |" + pad
        )
    return "\n".join(lines)


def reward_entry(text: str) -> tuple[str, float | None]:
    """``NAME=VALUE`` of ``--reward``: a weight name and a finite float (``none``: None)."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise ArgumentTypeError(f"expected NAME=VALUE (e.g. shaping_gamma=0.9995), got {text!r}")
    if value.strip().lower() == "none":
        return name, None
    return name, finite_float(value)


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
        help=(
            "scales of the baseline action along the path (0: the sine law; on the hold path, the "
            "sine law's lengths with the damper's feedback)"
        ),
    )
    p.add_argument("--episodes", type=positive_int, default=24, help="scenarios per alpha, >= 1")
    p.add_argument(
        "--gamma",
        type=finite_float,
        default=None,
        help="also the discounted return from the start with this discount, in (0, 1]",
    )
    p.add_argument(
        "--reward",
        type=reward_entry,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a reward weight of the env (repeatable), e.g. shaping_gamma=0.9995",
    )
    p.add_argument(
        "--seed",
        type=nonnegative_int,
        default=HOMOTOPY_SEED,
        help="first seed (episode i uses seed+i), outside the training and evaluation ranges",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    if args.gamma is not None and not 0.0 < args.gamma <= 1.0:
        p.error(f"argument --gamma: must lie in (0, 1], got {args.gamma!r}")
    env_kwargs = {"reward": dict(args.reward)} if args.reward else {}
    import gymnasium as gym

    with refusals(p):  # an unknown weight, or weights that break the task's guarantees
        for env_id in [*args.env, *args.compare]:
            gym.make(env_id, **env_kwargs).close()
    print("cells: mean return (median episode steps; mean slack fraction)")
    if args.gamma is not None:
        print(f"γ rows: mean discounted return from the start, γ = {args.gamma:g} (success rate)")
    if args.reward:
        print("reward weights:", ", ".join(f"{k} = {v}" for k, v in args.reward))
    for env_id in [*args.env, *args.compare]:
        rows = {
            name: path_returns(
                env_id, name, args.alphas, args.episodes, args.seed, args.gamma, **env_kwargs
            )
            for name in (args.path or DEFAULT_PATHS)
        }
        print(table(env_id, rows, args.gamma), "\n", flush=True)
    return 0
