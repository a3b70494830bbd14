"""ARS update throughput: agents.ars.ARS (candidates side by side) vs sb3-contrib's ARS.

Usage: python benchmarks/bench_ars.py [--env tether_env/DeployStiff-v2] [--n-delta 4]
       [--episodes 1] [--repeats 2]

Both evaluate the same 2 n_delta candidates of a linear policy (zero weights plus the same
perturbations, delta_std 0.01) for ``--episodes`` episodes each, on the same task, torch and numba
on one thread each, in the same run, alternating ``--repeats`` times:

* reference: sb3-contrib's ``ARS.evaluate_candidates``, one candidate at a time through SB3's
  ``evaluate_policy`` on a vector env of ``--episodes`` sub-envs (its n_envs must not exceed the
  episodes, or sub-envs run episodes nobody counts);
* ours: :meth:`agents.ars.ARS.evaluate_candidates` on one vector env of 2 n_delta x episodes
  sub-envs.

Prints env steps/s of each (env steps actually taken: the sub-envs' steps, whatever either
counts in ``num_timesteps``) and the ratio ours / reference per repeat, and the minimum.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch as th
from sb3_contrib import ARS as ContribARS
from stable_baselines3.common.callbacks import BaseCallback

from agents.ars import ARS
from tether_env.envs.sb3 import TetherSB3VecEnv


class StepCounter(BaseCallback):
    """Counts the vector steps the candidates' episodes took (one call per step and sub-env in
    sb3-contrib, one per vector step in ours)."""

    def _on_step(self) -> bool:
        return True


class CountingEnv(TetherSB3VecEnv):
    """Counts the sub-env steps taken."""

    taken = 0

    def step_wait(self):
        CountingEnv.taken += self.num_envs
        return super().step_wait()


def timed(cls, env_id: str, n_envs: int, n_delta: int, episodes: int, seed: int) -> float:
    env = CountingEnv(env_id, num_envs=n_envs, seed=seed)
    model = cls("LinearPolicy", env, n_delta=n_delta, n_eval_episodes=episodes, seed=seed)
    model._setup_learn(1)
    rng = np.random.default_rng(seed)
    deltas = th.as_tensor(rng.normal(0.0, 0.01, (n_delta, model.n_params)), dtype=th.float32)
    weights = th.cat([model.weights + deltas, model.weights - deltas])
    CountingEnv.taken = 0
    start = time.perf_counter()
    counter = StepCounter()
    counter.init_callback(model)
    model.evaluate_candidates(weights, counter, None)
    seconds = time.perf_counter() - start
    env.close()
    return CountingEnv.taken / seconds


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="tether_env/DeployStiff-v2")
    p.add_argument("--n-delta", type=int, default=4)
    p.add_argument("--episodes", type=int, default=1)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args(argv)
    th.set_num_threads(1)
    pop = 2 * args.n_delta
    print(
        f"{args.env}: {pop} candidates x {args.episodes} episodes; reference: sb3-contrib, "
        f"{args.episodes} sub-env(s); ours: {pop * args.episodes} sub-envs"
    )
    timed(ARS, args.env, 2, 1, 1, 0)  # numba compilation, torch set-up
    ratios = []
    for repeat in range(args.repeats):
        ref = timed(ContribARS, args.env, args.episodes, args.n_delta, args.episodes, repeat)
        ours = timed(ARS, args.env, pop * args.episodes, args.n_delta, args.episodes, repeat)
        ratios.append(ours / ref)
        print(
            f"repeat {repeat}: reference {ref:,.0f} env steps/s, ours {ours:,.0f} env steps/s, "
            f"ratio {ours / ref:.1f}"
        )
    print(f"minimum ratio ours / reference: {min(ratios):.1f}")


if __name__ == "__main__":
    main()
