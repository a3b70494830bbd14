"""Training throughput: SB3 PPO env-steps/s on a tether_env id vs Pendulum-v1, same settings.

Usage: python benchmarks/bench_train.py [--env ID ...] [--n-envs 16] [--n-steps 512] [--rollouts 4]

The tether env runs through the native vector env (``TetherSB3VecEnv``, one compiled call per
step), Pendulum-v1 through SB3's ``DummyVecEnv``; both with episode statistics, under
``VecNormalize``, with the same n_envs, n_steps, batch size, epochs, MLP and initial action noise
(``log_std_init``, -1 as in train/hyperparams/ppo.yml), torch and numba on one thread each (one
training per core, as in ``python -m train.sweep``), in the same run. Each is warmed up by one
rollout + update (numba compilation, torch set-up), then timed over ``--rollouts`` PPO
iterations, alternating the envs ``--repeats`` times. Prints env-steps/s of the whole PPO loop
and of the rollouts alone, the mean episode length (an untrained policy that ends episodes early
makes resets dominate), and the ratio tether / Pendulum (target >= 0.8: the env is not the
bottleneck of training).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import tether_env
from train.envs import make_raw_env

REFERENCE_ID = "Pendulum-v1"
DEFAULT_ENVS = [
    e for e in ("tether_env/Deploy-v1", "tether_env/Deploy-v0") if e in tether_env.ENV_IDS
]


class RolloutTimer(BaseCallback):
    """Wall time spent collecting rollouts (the rest of ``learn`` is the PPO update)."""

    def __init__(self) -> None:
        super().__init__()
        self.seconds, self._start = 0.0, 0.0

    def _on_rollout_start(self) -> None:
        self._start = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.seconds += time.perf_counter() - self._start

    def _on_step(self) -> bool:
        return True


def make_env(env_id: str, n_envs: int, seed: int):
    if env_id in tether_env.ENV_IDS:
        venv = make_raw_env(env_id, n_envs, seed)  # the training env of python -m train
    else:
        venv = make_vec_env(env_id, n_envs=n_envs, seed=seed, vec_env_cls=DummyVecEnv)
    return VecNormalize(venv, gamma=0.99)


def make_model(env, args: argparse.Namespace) -> PPO:
    return PPO(
        "MlpPolicy",
        env,
        n_steps=args.n_steps,
        batch_size=args.batch_size,
        n_epochs=args.n_epochs,
        policy_kwargs={"net_arch": args.net_arch, "log_std_init": args.log_std_init},
        device="cpu",
        seed=0,
        verbose=0,
    )


def measure(model: PPO, rollouts: int) -> tuple[float, float]:
    """(env-steps/s of the PPO loop, env-steps/s of the rollouts) over ``rollouts`` iterations."""
    steps = rollouts * model.n_steps * model.n_envs
    timer = RolloutTimer()
    start = time.perf_counter()
    model.learn(steps, callback=timer, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start), steps / timer.seconds


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--env", nargs="+", default=DEFAULT_ENVS, choices=tether_env.ENV_IDS, help="tether envs"
    )
    p.add_argument("--n-envs", type=int, default=16, help="parallel envs (both)")
    p.add_argument("--n-steps", type=int, default=512, help="PPO n_steps per env (both)")
    p.add_argument("--batch-size", type=int, default=2048, help="PPO minibatch (both)")
    p.add_argument("--n-epochs", type=int, default=10, help="PPO epochs per update (both)")
    p.add_argument("--net-arch", type=int, nargs="+", default=[64, 64], help="MLP (both)")
    p.add_argument("--log-std-init", type=float, default=-1.0, help="initial log std (both)")
    p.add_argument("--numba-threads", type=int, default=1, help="threads of the native vec env")
    p.add_argument("--rollouts", type=int, default=4, help="timed PPO iterations per repeat")
    p.add_argument("--repeats", type=int, default=2, help="alternating timed repeats")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    import numba

    numba.set_num_threads(min(args.numba_threads, numba.config.NUMBA_NUM_THREADS))

    print(
        f"SB3 PPO, n_envs={args.n_envs}, n_steps={args.n_steps}, batch={args.batch_size}, "
        f"epochs={args.n_epochs}, net={args.net_arch}, log_std_init={args.log_std_init}, "
        f"torch threads 1, numba threads "
        f"{numba.get_num_threads()}, gymnasium {gym.__version__}"
    )
    models = {}
    for env_id in (*args.env, REFERENCE_ID):
        models[env_id] = make_model(make_env(env_id, args.n_envs, 0), args)
        measure(models[env_id], 1)  # warm-up
    rates: dict[str, list] = {env_id: [] for env_id in models}
    for _ in range(args.repeats):
        for env_id, model in models.items():
            rates[env_id].append(measure(model, args.rollouts))
    best = {env_id: np.max(np.array(r), axis=0) for env_id, r in rates.items()}
    print("| env | vec env | PPO loop env-steps/s | rollout env-steps/s | mean episode length |")
    print("|---|---|---|---|---|")
    for env_id, (loop, rollout) in best.items():
        kind = "native (TetherSB3VecEnv)" if env_id in tether_env.ENV_IDS else "DummyVecEnv"
        length = np.mean([info["l"] for info in models[env_id].ep_info_buffer])
        print(f"| {env_id} | {kind} | {loop:,.0f} | {rollout:,.0f} | {length:.1f} |")
    for env_id in args.env:
        loop_ratio, rollout_ratio = best[env_id] / best[REFERENCE_ID]
        print(
            f"ratio {env_id} / {REFERENCE_ID}: PPO loop {loop_ratio:.2f} (target >= 0.8), "
            f"rollouts {rollout_ratio:.2f}  (best of {args.repeats} repeats)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
