"""Integration-step decision for task v1: accuracy and verdicts at ``phase_per_step_rad``.

For each env id: (1) the largest end-of-interval strain error, relative to the mean steady strain,
of the damper's episodes at the candidate step against a 4x finer step (the same actions replayed),
over ``--accuracy-episodes`` seeds; (2) the per-seed success verdicts of the three classical
baselines on ``--episodes`` held-out seeds at the candidate and at the v0 step; (3) the vector-env
speed ratio of the two steps, measured in the same run.

    python benchmarks/step_size.py --candidate 0.8 --reference 0.5
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401 - registers the ids
from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from train.reporting.evaluate import run_episodes

HELD_OUT = 2_000_000
POLICIES = {"sine": SineLawPolicy, "smooth": SmoothShapingPolicy, "damper": ShapingDamperPolicy}


def run_episode(env_id: str, seed: int, phase: float, actions=None, policy_cls=None):
    """(strain observations per step, actions, success) of one episode."""
    env = gym.make(env_id, phase_per_step_rad=phase)
    obs, _ = env.reset(seed=seed)
    policy = policy_cls(env.unwrapped) if policy_cls else None
    strains, taken = [obs[:3].copy()], []
    for k in range(10**7):
        if actions is not None:
            if k == len(actions):
                break
            act = actions[k]
        else:
            act, _ = policy.predict(obs)
        obs, _, terminated, _, info = env.step(act)
        strains.append(obs[:3].copy())
        taken.append(act)
        if terminated:
            return np.array(strains), taken, bool(info["is_success"])
    return np.array(strains), taken, None


def strain_error(env_id: str, phase: float, seeds) -> float:
    worst = 0.0
    for seed in seeds:
        fine, actions, _ = run_episode(env_id, seed, phase / 4.0, policy_cls=ShapingDamperPolicy)
        coarse, _, _ = run_episode(env_id, seed, phase, actions=actions)
        n = min(len(fine), len(coarse))
        worst = max(worst, float(np.max(np.abs(coarse[:n] - fine[:n]))))
    return worst


def verdicts(env_id: str, phase: float, policy_cls, n: int) -> tuple[np.ndarray, float]:
    """Per-seed success on ``n`` held-out seeds at ``phase`` and the env steps per second."""
    policy = policy_cls(gym.make(env_id, phase_per_step_rad=phase).unwrapped)
    start = time.perf_counter()
    out, _ = run_episodes(env_id, policy, n, HELD_OUT, trace=False, phase_per_step_rad=phase)
    elapsed = time.perf_counter() - start
    steps = sum(e["episode_steps"] for e in out)
    return np.array([e["is_success"] for e in out]), steps / elapsed


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", action="append", default=None, help="env id (repeatable)")
    p.add_argument("--candidate", type=float, default=0.8)
    p.add_argument("--reference", type=float, default=0.5)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--accuracy-episodes", type=int, default=3)
    args = p.parse_args()
    env_ids = args.env or ["tether_env/Deploy-v1", "tether_env/Retrieve-v1"]
    for env_id in env_ids:
        err = strain_error(
            env_id, args.candidate, range(HELD_OUT, HELD_OUT + args.accuracy_episodes)
        )
        print(
            f"{env_id}: max strain error at {args.candidate} rad/step vs 4x finer: "
            f"{err:.2e} of the mean strain"
        )
        for name, cls in POLICIES.items():
            ref, ref_sps = verdicts(env_id, args.reference, cls, args.episodes)
            cand, cand_sps = verdicts(env_id, args.candidate, cls, args.episodes)
            changed = np.flatnonzero(ref != cand)
            print(
                f"  {name:7s} success {ref.mean():.2f} ({args.reference}) vs {cand.mean():.2f} "
                f"({args.candidate}); verdicts changed on {len(changed)} of {args.episodes} seeds "
                f"{(HELD_OUT + changed).tolist()}; speed x{cand_sps / ref_sps:.2f}"
            )


if __name__ == "__main__":
    main()
