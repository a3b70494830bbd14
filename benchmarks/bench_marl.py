"""Throughput of the shared-parameter agent rows against the single-agent native vector env.

Usage: python benchmarks/bench_marl.py [--env ID] [--formations N] [--seconds S] [--rounds R]
       [--sb3] [--clock process|wall]

In one run, alternating ``--rounds`` times: the native vector env of N formations
(``TetherFormationVectorEnv``, one row per formation) and the agent rows over it
(``SharedParameterVectorEnv``, 3 N rows), each stepped with freshly sampled actions for S
seconds (autoresets included); with ``--sb3`` also SB3's pair (``TetherSB3VecEnv`` and
``SharedParameterSB3VecEnv``). The clock is this process's CPU time by default, so that other
load on the machine does not enter the ratio. Prints formation steps per second of each,
agent-row steps per second, and the ratio agent rows / native in formation steps (1.0: the
adapter costs nothing; the physics is the same call), as the median of the rounds' ratios and
as the ratio of each one's best round (timeit's estimate, the least disturbed by other load).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import tether_env
from tether_env.multiagent.vector import SharedParameterVectorEnv

CLOCKS = {"process": time.process_time, "wall": time.perf_counter}


def _timed(step, seconds: float, clock) -> float:
    """Calls of ``step`` per second of ``clock`` over ``seconds`` of it (after 3 warm-ups)."""
    for _ in range(3):
        step()
    count, start = 0, clock()
    while (elapsed := clock() - start) < seconds:
        step()
        count += 1
    return count / elapsed


def gym_stepper(venv, seed: int):
    venv.reset(seed=seed)
    venv.action_space.seed(seed)
    return lambda: venv.step(venv.action_space.sample())


def sb3_stepper(venv, seed: int):
    venv.seed(seed)
    venv.reset()
    rng = np.random.default_rng(seed)
    shape = (venv.num_envs, *venv.action_space.shape)
    return lambda: venv.step(rng.uniform(-1, 1, shape).astype(np.float32))


def envs(env_id: str, n: int, sb3: bool) -> dict:
    """(stepper, formations per step, rows per step) by label."""
    out = {
        "native vector env": (
            gym_stepper(
                gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point"), 0
            ),
            n,
        ),
        "agent rows (SharedParameterVectorEnv)": (
            gym_stepper(SharedParameterVectorEnv(env_id, num_formations=n), 0),
            n,
        ),
    }
    if sb3:
        from tether_env.envs.sb3 import TetherSB3VecEnv
        from tether_env.multiagent.sb3 import SharedParameterSB3VecEnv

        out["SB3 adapter"] = (sb3_stepper(TetherSB3VecEnv(env_id, num_envs=n), 0), n)
        out["agent rows (SharedParameterSB3VecEnv)"] = (
            sb3_stepper(SharedParameterSB3VecEnv.make(env_id, num_formations=n), 0),
            n,
        )
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default=tether_env.DEFAULT_ENV_ID, choices=tether_env.ENV_IDS)
    p.add_argument("--formations", type=int, default=16)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--sb3", action="store_true", help="also SB3's adapter and its agent rows")
    p.add_argument(
        "--clock",
        choices=sorted(CLOCKS),
        default="process",
        help="process: CPU seconds of this process (other load on the machine does not enter; "
        "right with NUMBA_NUM_THREADS=1), wall: elapsed seconds",
    )
    args = p.parse_args()
    steppers = envs(args.env, args.formations, args.sb3)
    rates: dict[str, list[float]] = {label: [] for label in steppers}
    for r in range(args.rounds):
        for label, (step, n) in steppers.items():
            rates[label].append(n * _timed(step, args.seconds, CLOCKS[args.clock]))
        print(f"round {r + 1}: " + ", ".join(f"{k} {v[-1]:,.0f}" for k, v in rates.items()))
    print(
        f"\n{args.env}, {args.formations} formations, formation steps per {args.clock} second "
        "(median of rounds):"
    )
    for label, values in rates.items():
        rows = 1 if "native" in label or label == "SB3 adapter" else 3
        median = statistics.median(values)
        print(f"  {label:40s} {median:10,.0f}  ({rows * median:,.0f} agent-row steps/s)")
    pairs = [("agent rows (SharedParameterVectorEnv)", "native vector env")]
    if args.sb3:
        pairs.append(("agent rows (SharedParameterSB3VecEnv)", "SB3 adapter"))
    for rows_label, base in pairs:
        per_round = statistics.median(
            a / b for a, b in zip(rates[rows_label], rates[base], strict=True)
        )
        best = max(rates[rows_label]) / max(rates[base])
        print(
            f"ratio {rows_label} / {base}: {per_round:.3f} (median of the rounds' ratios), "
            f"{best:.3f} (best round of each)"
        )


if __name__ == "__main__":
    main()
