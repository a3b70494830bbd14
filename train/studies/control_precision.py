"""How precisely must a controller act? The classical laws acting every k control steps, or with
white noise on their actions.

    python -m train.control_precision --env tether_env/DeployStiff-v2 --holds 1 2 5 10 \
        --noise 0 1e-4 3e-4 1e-3 3e-3 --episodes 100

Two things a learner brings to a task bound what it can learn there, and this study measures
both on the classical laws:

* **An action repeat** (acting every k control steps, "frame skip") makes episodes k times
  shorter, the usual remedy for a long horizon such as the stiff tasks' 0.1 deg step (~9,000
  decisions an episode). A learner that acts that seldom is at most as good as the best
  controller that does. Here the smooth law and the damper hold each action for k steps, their
  rates computed for the k-step interval (the law built for a control interval k times the
  task's, so that a deadbeat correction is spread over the interval it is held for rather than
  repeated k times).
* **Exploration noise.** A Gaussian policy's rollouts act with its noise. If the best controller
  fails once white noise of std sigma (in units of the action range) is added to its actions, a
  learner exploring at that std sees no success in its rollouts.

Each row is a law with one hold k and one noise std on the held-out seeds: success, slack and
the failure taxonomy. Noise rows hold no action (k = 1); hold rows add no noise. ``--stiffness
C`` runs the same on a tether of that C (the laws told it): how the tolerance scales with the
stiffness, which sets the exploration schedule of a curriculum in C
(:mod:`train.running.stiffness`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from agents import ShapingDamperPolicy, SmoothShapingPolicy
from tether_env.evaluation import FAILURE_CLASSES, HELD_OUT_SEED, run_episodes, summarize

from ..reporting.tables import markdown_table

LAWS = {"smooth": SmoothShapingPolicy, "damper": ShapingDamperPolicy}


class HeldNoisyPolicy:
    """``policy``'s action, recomputed every ``hold``-th call and repeated in between, plus white
    Gaussian noise of std ``noise`` drawn from ``rng`` at every call (then clipped to [-1, 1]).
    The calls count from construction, so every row must start its episode together
    (``run_episodes`` with ``chunk_size`` = the episodes: the rows step in lockstep)."""

    def __init__(self, policy, hold: int = 1, noise: float = 0.0, rng=None) -> None:
        if int(hold) != hold or hold < 1:
            raise ValueError(f"hold must be an integer >= 1, got {hold!r}")
        if not (np.isfinite(noise) and noise >= 0):
            raise ValueError(f"noise must be a finite std >= 0, got {noise!r}")
        if noise > 0 and rng is None:
            raise ValueError("noise > 0 needs rng (a numpy Generator)")
        self.policy, self.hold, self.noise, self.rng = policy, int(hold), float(noise), rng
        self.calls, self.action = 0, None

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if self.calls % self.hold == 0:
            self.action = np.asarray(self.policy.predict(observation, deterministic=True)[0])
        self.calls += 1
        if self.noise == 0:
            return self.action, state
        noisy = self.action + self.noise * self.rng.standard_normal(self.action.shape)
        return np.clip(noisy, -1.0, 1.0).astype(self.action.dtype), state


def law_for(
    env_id: str,
    law: str,
    hold: int = 1,
    noise: float = 0.0,
    seed: int = 0,
    stiffness_m: float | None = None,
):
    """The ``law`` (a key of :data:`LAWS`) built for a control interval ``hold`` times the
    task's (and the tether ``stiffness_m`` if given), its actions held for ``hold`` steps, with
    noise of std ``noise`` (seeded)."""
    task = gym.make(env_id, **stiffness_kwargs(stiffness_m)).unwrapped.task
    longer = dataclasses.replace(task, control_interval_deg=task.control_interval_deg * hold)
    return HeldNoisyPolicy(LAWS[law](longer), hold, noise, np.random.default_rng(seed))


def stiffness_kwargs(stiffness_m: float | None) -> dict:
    """The env kwargs of a study run on another tether: ``{stiffness_m: C}``, or none."""
    return {} if stiffness_m is None else {"stiffness_m": float(stiffness_m)}


def study(
    env_id: str, holds, noises, episodes: int, seed: int, stiffness_m: float | None = None
) -> list[dict]:
    """One row per (law, hold) and per (law, noise): success, mean slack fraction, failures
    (on the task's tether, or on one of stiffness ``stiffness_m`` with the task's spread)."""
    if int(episodes) != episodes or episodes < 1:
        raise ValueError(f"--episodes must be an integer >= 1, got {episodes!r}")
    # each (hold, noise) once: --holds 1 and --noise 0 are the same row
    cases = list(dict.fromkeys([(k, 0.0) for k in holds] + [(1, float(s)) for s in noises]))
    rows = []
    for law in LAWS:
        for hold, noise in cases:
            policy = law_for(env_id, law, hold, noise, stiffness_m=stiffness_m)
            out, _ = run_episodes(
                env_id,
                policy,
                episodes,
                seed,
                trace=False,
                chunk_size=episodes,
                **stiffness_kwargs(stiffness_m),
            )
            s = summarize(out)
            rows.append(
                {
                    "law": law,
                    "hold": hold,
                    "noise": noise,
                    "success_rate": s["success_rate"],
                    "slack_fraction_mean": s["slack_fraction_mean"],
                    "failures": s["failure_taxonomy"]["counts"],
                }
            )
    return rows


def markdown(
    env_id: str, rows: list[dict], episodes: int, seed: int, stiffness_m: float | None = None
) -> str:
    """The rows as a Markdown table, with its episodes (and a tether other than the task's)
    named."""
    headers = ["law", "k", "sigma", "success", "slack fraction", *FAILURE_CLASSES]
    cells = [
        [r["law"], r["hold"], f"{r['noise']:g}", f"{100 * r['success_rate']:.1f} %"]
        + [f"{r['slack_fraction_mean']:.3f}", *(r["failures"][c] for c in FAILURE_CLASSES)]
        for r in rows
    ]
    tether = "" if stiffness_m is None else f" with C = {stiffness_m:g} m"
    title = (
        f"### {env_id}{tether}: actions held for k control steps, or with white noise of std sigma "
        f"({episodes} held-out episodes, seeds {seed}..{seed + episodes - 1})"
    )
    return f"{title}\n\n{markdown_table(headers, cells)}\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m train.control_precision", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--env", default="tether_env/DeployStiff-v2", help="env id")
    p.add_argument("--holds", type=int, nargs="*", default=[1, 2, 5, 10], help="k, >= 1")
    p.add_argument("--noise", type=float, nargs="*", default=[1e-4, 1e-3], help="stds, >= 0")
    p.add_argument("--episodes", type=int, default=100, help="held-out episodes per row")
    p.add_argument("--seed", type=int, default=HELD_OUT_SEED, help="first held-out seed")
    p.add_argument(
        "--stiffness",
        type=float,
        default=None,
        help="run on a tether of this C [m] (the task's spread kept) instead of the task's",
    )
    p.add_argument("--out", default=None, help="write results.json and results.md here")
    args = p.parse_args(argv)
    if any(k < 1 for k in args.holds):
        p.error(f"--holds must be integers >= 1, got {args.holds}")
    if any(not (np.isfinite(s) and s >= 0) for s in args.noise):
        p.error(f"--noise must be finite stds >= 0, got {args.noise}")
    if args.stiffness is not None and not (np.isfinite(args.stiffness) and args.stiffness > 0):
        p.error(f"--stiffness must be a stiffness C > 0 [m], got {args.stiffness}")
    if not args.holds and not args.noise:
        p.error("give --holds or --noise (or both)")
    rows = study(args.env, args.holds, args.noise, args.episodes, args.seed, args.stiffness)
    text = markdown(args.env, rows, args.episodes, args.seed, args.stiffness)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        record = {"env_id": args.env, "episodes": args.episodes, "seed": args.seed, "rows": rows}
        if args.stiffness is not None:
            record["stiffness_m"] = args.stiffness
        (out / "results.json").write_text(json.dumps(record, indent=1))
        (out / "results.md").write_text(text)
    print(text, end="")
    return 0
