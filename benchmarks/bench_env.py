"""Env throughput: env-steps per second, with Gymnasium's Pendulum-v1 and CartPole-v1 as references.

Usage: python benchmarks/bench_env.py [--seconds S] [--ids ID ...]
       python benchmarks/bench_env.py --targets [--rounds R] [--seconds S] [--ids ID ...]

Prints, for each tether_env id: a single env through gym.make (zero and random actions),
SyncVectorEnv x 8, and the native vector env at 16, 64 and 256 envs; then the two Gymnasium
classics measured the same way in the same run, and the ratios.

``--targets`` measures the issue-13 targets instead, in ``--rounds`` alternating rounds (each
round: Pendulum-v1, then every id's single env and native vector env x 64): Gymnasium's
``benchmark_step`` (sampled actions, resets included) of Pendulum-v1 is the reference; the single
env is timed by the same ``benchmark_step``, the vector env x 64 steps a freshly sampled batch of
actions each call (autoresets included). Prints each round's ratios and their median; targets:
vector x 64 >= 8x and single >= 0.5x Pendulum-v1.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from gymnasium.utils.performance import benchmark_step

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


VECTOR_TARGET_ENVS = 64
TARGETS = {"single": 0.5, f"vector x {VECTOR_TARGET_ENVS}": 8.0}  # x Pendulum-v1 benchmark_step
TARGET_IDS = ("tether_env/Deploy-v2", "tether_env/Retrieve-v2")


def vector_sampled(env_id: str, seconds: float, num_envs: int) -> float:
    """Env-steps/s of the native vector env stepping freshly sampled actions (autoresets in)."""
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    venv.action_space.seed(0)

    def step():
        venv.step(venv.action_space.sample())
        return num_envs

    return _timed(step, seconds)


def targets(ids: list[str], seconds: float, rounds: int) -> None:
    """The issue-13 throughput targets, alternating the reference and the measurements."""
    ratios: dict[tuple[str, str], list[float]] = {}
    for r in range(rounds):
        pendulum = benchmark_step(gym.make("Pendulum-v1"), target_duration=seconds, seed=0)
        line = [f"round {r + 1}: Pendulum-v1 benchmark_step {pendulum:,.0f} steps/s"]
        for env_id in ids:
            rates = {
                "single": benchmark_step(gym.make(env_id), target_duration=seconds, seed=0),
                f"vector x {VECTOR_TARGET_ENVS}": vector_sampled(
                    env_id, seconds, VECTOR_TARGET_ENVS
                ),
            }
            for label, rate in rates.items():
                ratios.setdefault((env_id, label), []).append(rate / pendulum)
                line.append(f"{env_id} {label} {rate:,.0f} ({rate / pendulum:.2f}x)")
        print("; ".join(line), flush=True)
    print(
        f"\n{'env':26s} {'measurement':14s} {'median x Pendulum':>18s} {'min':>6s} {'target':>7s}"
    )
    for (env_id, label), values in ratios.items():
        target = TARGETS[label]
        median = float(np.median(values))
        verdict = "ok" if median >= target else "MISSED"
        print(
            f"{env_id:26s} {label:14s} {median:18.2f} {min(values):6.2f} {target:>6.1f}x {verdict}"
        )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="seconds per measurement")
    parser.add_argument("--ids", nargs="*", default=None, help="env ids (default: all)")
    parser.add_argument("--targets", action="store_true", help="the issue-13 target ratios")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds (--targets)")
    args = parser.parse_args(argv)
    if args.targets:
        targets(args.ids or list(TARGET_IDS), args.seconds, args.rounds)
        return
    args.ids = args.ids or list(tether_env.ENV_IDS)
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
