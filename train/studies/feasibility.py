"""Is every scenario feasible? Search for any action sequence that saves the damper's failures.

    python -m train.feasibility --env tether_env/Retrieve-v1 --episodes 200

For each held-out seed on which :class:`agents.ShapingDamperPolicy` fails, (1) tries the 27
corner actions {-1, 0, 1}^3 held over the first control interval: if every one of them has a
slack substep in that interval, no action can save the start ("infeasible at once"); (2) runs the
cross-entropy method over an additive correction to the damper's first ``--horizon`` actions
(then the damper alone), scored by success and return, on a batch of identical copies of the
scenario; (3) counts the corner sequences that stay taut over the first 1..``--corner-depth``
intervals. Reports the feasible fraction: seeds saved by some sequence, and the ceiling it implies
for any policy on those seeds.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path

import gymnasium as gym
import numpy as np

from agents import ShapingDamperPolicy
from tether_env.evaluation import HELD_OUT_SEED, run_episodes


def scenario_options(env_id: str, seed: int) -> dict:
    """The reset options that reproduce held-out seed ``seed``'s scenario in any row."""
    env = gym.make(env_id)
    _, info = env.reset(seed=seed)
    return asdict(info["scenario"])


def damper_failures(env_id: str, episodes: int, seed: int) -> tuple[list[int], float]:
    """Seeds (of ``seed .. seed + episodes - 1``) on which the damper fails; its success rate."""
    policy = ShapingDamperPolicy(gym.make(env_id).unwrapped)
    out, _ = run_episodes(env_id, policy, episodes, seed, trace=False)
    success = np.array([e["is_success"] for e in out])
    return [e["seed"] for e in out if not e["is_success"]], float(success.mean())


class CorrectedDamper(ShapingDamperPolicy):
    """The damper plus ``corrections[row, k]`` on its action k < horizon (one row per sub-env)."""

    def __init__(self, env, corrections: np.ndarray) -> None:
        super().__init__(env)
        self.corrections, self.k = corrections, 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = super().predict(observation, state, episode_start, deterministic)
        if self.k < self.corrections.shape[1]:
            action = np.clip(action + self.corrections[:, self.k], -1.0, 1.0)
        self.k += 1
        return action, state


def rollout(env_id: str, options: dict, corrections: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(success, return) of each row: the damper plus ``corrections[row, k]`` for k < horizon."""
    policy = CorrectedDamper(gym.make(env_id).unwrapped, corrections)
    rows = corrections.shape[0]  # one batch: the corrections are indexed by row
    out, _ = run_episodes(env_id, policy, rows, 0, trace=False, options=options, chunk_size=rows)
    success = np.array([e["is_success"] for e in out])
    return success, np.array([e["episode_return"] for e in out])


def slack_in_first_interval(env_id: str, options: dict) -> bool:
    """True if every corner action {-1, 0, 1}^3 has a slack substep in the first interval."""
    corners = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * 3)).reshape(3, -1).T
    venv = gym.make_vec(env_id, num_envs=len(corners), vectorization_mode="vector_entry_point")
    venv.reset(seed=0, options=options)
    _, _, _, _, info = venv.step(corners.astype(np.float32))
    return bool(np.all(info["cost"] > 0))


def taut_corner_sequences(env_id: str, options: dict, depth: int) -> list[int]:
    """For k = 1 .. ``depth``: how many of the 27^k sequences of corner actions {-1, 0, 1}^3 keep
    every tether taut through the first k intervals (stops early at 0)."""
    corners = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * 3)).reshape(3, -1).T.astype(np.float32)
    counts = []
    for k in range(1, depth + 1):
        sequences = np.array(np.meshgrid(*[np.arange(27)] * k, indexing="ij")).reshape(k, -1).T
        venv = gym.make_vec(
            env_id, num_envs=len(sequences), vectorization_mode="vector_entry_point"
        )
        venv.reset(seed=0, options=options)
        taut = np.ones(len(sequences), dtype=bool)
        for step in range(k):
            _, _, terminated, truncated, info = venv.step(corners[sequences[:, step]])
            taut &= ~(terminated | truncated) & (info["cost"] == 0)
        venv.close()
        counts.append(int(taut.sum()))
        if counts[-1] == 0:
            break
    return counts


def cem(
    env_id: str,
    options: dict,
    horizon: int,
    population: int,
    iterations: int,
    sigma: float,
    rng: np.random.Generator,
) -> dict:
    """Cross-entropy search over damper corrections; stops at the first successful sequence."""
    mean = np.zeros((horizon, 3))
    std = np.full((horizon, 3), sigma)
    elite_n = max(2, population // 8)
    best = -np.inf
    for it in range(iterations):
        samples = mean + std * rng.standard_normal((population, horizon, 3))
        samples[0] = mean  # keep the current mean in the population
        success, ret = rollout(env_id, options, samples)
        best = max(best, float(ret.max()))
        if success.any():
            return {"saved": True, "iterations": it + 1, "best_return": best}
        elite = samples[np.argsort(ret)[-elite_n:]]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.02
    return {"saved": False, "iterations": iterations, "best_return": best}


def study(
    env_id: str,
    episodes: int,
    seed: int,
    horizon: int,
    population: int,
    iterations: int,
    sigma: float,
    corner_depth: int = 2,
) -> dict:
    for name, value in (
        ("episodes", episodes),
        ("horizon", horizon),
        ("population", population),
        ("iterations", iterations),
        ("corner_depth", corner_depth),
    ):
        if int(value) != value or value < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be an integer >= 1, got {value!r}")
    if not (np.isfinite(sigma) and sigma > 0):
        raise ValueError(f"--sigma must be finite and > 0, got {sigma!r}")
    failed, damper_success = damper_failures(env_id, episodes, seed)
    rng = np.random.default_rng(0)
    per_seed = {}
    for s in failed:
        options = scenario_options(env_id, s)
        at_once = slack_in_first_interval(env_id, options)
        result = {
            "slack_in_first_interval_for_every_action": at_once,
            "taut_corner_sequences": taut_corner_sequences(env_id, options, corner_depth),
        }
        if not at_once:
            result.update(cem(env_id, options, horizon, population, iterations, sigma, rng))
        else:
            result["saved"] = False
        per_seed[s] = result
    saved = sum(r["saved"] for r in per_seed.values())
    at_once = sum(r["slack_in_first_interval_for_every_action"] for r in per_seed.values())
    return {
        "env_id": env_id,
        "seeds": [seed, seed + episodes - 1],
        "damper_success": damper_success,
        "damper_failures": len(failed),
        "saved_by_search": saved,
        "infeasible_at_once": at_once,
        "feasible_fraction": 1.0 - (len(failed) - saved) / episodes,
        "search": {
            "horizon": horizon,
            "population": population,
            "iterations": iterations,
            "sigma": sigma,
            "corner_depth": corner_depth,
        },
        "per_seed": per_seed,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m train.feasibility", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--env", default="tether_env/Retrieve-v1", help="env id")
    p.add_argument("--episodes", type=int, default=200, help="held-out seeds to study")
    p.add_argument("--seed", type=int, default=HELD_OUT_SEED, help="first held-out seed")
    p.add_argument("--horizon", type=int, default=20, help="corrected first actions")
    p.add_argument("--population", type=int, default=64, help="CEM population")
    p.add_argument("--iterations", type=int, default=10, help="CEM iterations")
    p.add_argument("--sigma", type=float, default=0.3, help="initial CEM std")
    p.add_argument(
        "--corner-depth",
        type=int,
        default=2,
        help="count the taut corner-action sequences over the first 1..N intervals (27^N rows)",
    )
    p.add_argument("--out", default=None, help="write the result as JSON here")
    args = p.parse_args(argv)
    result = study(
        args.env,
        args.episodes,
        args.seed,
        args.horizon,
        args.population,
        args.iterations,
        args.sigma,
        args.corner_depth,
    )
    text = json.dumps(result, indent=1)
    if args.out:
        Path(args.out).write_text(text)
    summary = {k: v for k, v in result.items() if k != "per_seed"}
    print(json.dumps(summary, indent=1))
    return 0
