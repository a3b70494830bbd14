"""Env throughput: env-steps per second, with Gymnasium's Pendulum-v1 and CartPole-v1 as references.

Usage: python benchmarks/bench_env.py [--seconds S] [--ids ID ...]

Prints, for each tether_env id: a single env through gym.make (zero and random actions),
SyncVectorEnv x 8, and the native vector env at 16, 64 and 256 envs; then the two Gymnasium
classics measured the same way in the same run, and the ratios.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import tether_env

REFERENCE_IDS = ("Pendulum-v1", "CartPole-v1")


def _timed(step, seconds: float) -> float:
    """Call ``step`` (returns env-steps done) for ``seconds``; return env-steps per second."""
    for _ in range(3):
        step()
    count, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        count += step()
    return count / elapsed


def single(env_id: str, seconds: float, random_actions: bool) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)

    def step():
        action = env.action_space.sample() if random_actions else zero
        if isinstance(env.action_space, gym.spaces.Discrete):
            action = int(rng.integers(2))
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
        return 1

    return _timed(step, seconds)


def vector(env_id: str, seconds: float, num_envs: int, mode: str) -> float:
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode)
    venv.reset(seed=0)
    actions = np.stack([venv.single_action_space.sample() for _ in range(num_envs)])

    def step():
        venv.step(actions)
        return num_envs

    return _timed(step, seconds)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="seconds per measurement")
    parser.add_argument("--ids", nargs="*", default=list(tether_env.ENV_IDS), help="env ids")
    args = parser.parse_args(argv)
    ref = {rid: single(rid, args.seconds, random_actions=True) for rid in REFERENCE_IDS}
    ref_vec = {rid: vector(rid, args.seconds, 8, "sync") for rid in REFERENCE_IDS}
    header = (
        f"{'env':28s} {'measurement':28s} {'steps/s':>12s} {'/ Pendulum':>11s} {'/ CartPole':>11s}"
    )
    print(header)
    print("-" * len(header))
    for rid in REFERENCE_IDS:
        print(f"{rid:28s} {'single, random actions':28s} {ref[rid]:12,.0f}")
        print(f"{rid:28s} {'SyncVectorEnv x 8':28s} {ref_vec[rid]:12,.0f}")
    for env_id in args.ids:
        rows = [
            ("single, zero actions", single(env_id, args.seconds, False), "single"),
            ("single, random actions", single(env_id, args.seconds, True), "single"),
            ("SyncVectorEnv x 8", vector(env_id, args.seconds, 8, "sync"), "vec"),
        ]
        for n in (16, 64, 256):
            rows.append(
                (
                    f"native vector x {n}",
                    vector(env_id, args.seconds, n, "vector_entry_point"),
                    "vec",
                )
            )
        for label, rate, kind in rows:
            refs = ref if kind == "single" else ref_vec
            print(
                f"{env_id:28s} {label:28s} {rate:12,.0f} {rate / refs['Pendulum-v1']:11.2f} "
                f"{rate / refs['CartPole-v1']:11.2f}"
            )


if __name__ == "__main__":
    main()
