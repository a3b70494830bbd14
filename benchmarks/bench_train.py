"""Training throughput: SB3 PPO, SAC or TD3 env-steps/s on a tether_env id vs Pendulum-v1.

Usage: python benchmarks/bench_train.py [--env ID ...] [--n-envs 16] [--n-steps 512] [--rollouts 4]
       python benchmarks/bench_train.py --algo sac [--train-freq 1] [--gradient-steps 4] ...

SAC and TD3 run through the same adapter with ``n_envs`` > 1 (one transition per sub-env per
vector step), ``train_freq`` vector steps between updates of ``gradient_steps`` gradient steps,
after ``learning_starts`` random steps (the warm-up); a timed iteration is ``--rollouts`` updates.

The tether env runs through the native vector env (``TetherSB3VecEnv``, one compiled call per
step), Pendulum-v1 through SB3's ``DummyVecEnv``; both with episode statistics, under
``VecNormalize``, with the same n_envs, n_steps, batch size, epochs, MLP and initial action noise
(``log_std_init``, -1: the v0 setting of train/hyperparams/ppo_zoo.yml; ppo.yml's v1/v2 entries
use -4.5 and -3.5), torch and numba on one thread each (one
training per core, as in ``python -m train.sweep``), in the same run. Each is warmed up by one
rollout + update (numba compilation, torch set-up), then timed over ``--rollouts`` PPO
iterations, alternating the envs ``--repeats`` times. Prints env-steps/s of the whole PPO loop
and of the rollouts alone, the mean episode length (an untrained policy that ends episodes early
makes resets dominate), and the ratio tether / Pendulum (target >= 0.8: the env is not the
bottleneck of training): per repeat (each repeat times the tether env and Pendulum back to back)
and the minimum over the repeats.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import tether_env
from train.running.envs import make_raw_env

REFERENCE_ID = "Pendulum-v1"
DEFAULT_ENVS = [
    e for e in ("tether_env/Deploy-v2", "tether_env/Deploy-v1") if e in tether_env.ENV_IDS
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


def make_model(env, args: argparse.Namespace):
    algo = getattr(args, "algo", "ppo")
    if algo == "ppo":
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
    return {"sac": SAC, "td3": TD3}[algo](
        "MlpPolicy",
        env,
        train_freq=args.train_freq,
        gradient_steps=args.gradient_steps,
        learning_starts=args.learning_starts,
        batch_size=args.off_policy_batch_size,
        buffer_size=100_000,
        policy_kwargs={"net_arch": args.net_arch},
        device="cpu",
        seed=0,
        verbose=0,
    )


def steps_per_iteration(model) -> int:
    """Env-steps of one timed iteration: a PPO rollout, or ``train_freq`` vector steps."""
    if isinstance(model, PPO):
        return model.n_steps * model.n_envs
    return model.train_freq.frequency * model.n_envs


def measure(model, rollouts: int) -> tuple[float, float]:
    """(env-steps/s of the training loop, env-steps/s of the rollouts) over ``rollouts``
    iterations."""
    steps = rollouts * steps_per_iteration(model)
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
    p.add_argument("--algo", choices=("ppo", "sac", "td3"), default="ppo", help="SB3 algorithm")
    p.add_argument("--train-freq", type=int, default=1, help="SAC/TD3 vector steps per update")
    p.add_argument("--gradient-steps", type=int, default=4, help="SAC/TD3 gradient steps")
    p.add_argument("--learning-starts", type=int, default=1000, help="SAC/TD3 random steps")
    p.add_argument("--off-policy-batch-size", type=int, default=256, help="SAC/TD3 minibatch")
    p.add_argument("--rollouts", type=int, default=4, help="timed iterations per repeat")
    p.add_argument("--repeats", type=int, default=2, help="alternating timed repeats")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    import numba

    numba.set_num_threads(min(args.numba_threads, numba.config.NUMBA_NUM_THREADS))

    if args.algo == "ppo":
        setting = (
            f"n_steps={args.n_steps}, batch={args.batch_size}, epochs={args.n_epochs}, "
            f"log_std_init={args.log_std_init}"
        )
    else:
        setting = (
            f"train_freq={args.train_freq}, gradient_steps={args.gradient_steps}, "
            f"learning_starts={args.learning_starts}, batch={args.off_policy_batch_size}"
        )
    print(
        f"SB3 {args.algo.upper()}, n_envs={args.n_envs}, {setting}, net={args.net_arch}, "
        f"torch threads 1, numba threads {numba.get_num_threads()}, gymnasium {gym.__version__}"
    )
    models = {}
    for env_id in (*args.env, REFERENCE_ID):
        models[env_id] = make_model(make_env(env_id, args.n_envs, 0), args)
        warm_up = 1 if args.algo == "ppo" else 1 + args.learning_starts // args.n_envs
        measure(models[env_id], warm_up)  # numba compilation, torch set-up, SAC/TD3 warm-up
    rates: dict[str, list] = {env_id: [] for env_id in models}
    for _ in range(args.repeats):
        for env_id, model in models.items():
            rates[env_id].append(measure(model, args.rollouts))
    best = {env_id: np.max(np.array(r), axis=0) for env_id, r in rates.items()}
    print("| env | vec env | loop env-steps/s | rollout env-steps/s | mean episode length |")
    print("|---|---|---|---|---|")
    for env_id, (loop, rollout) in best.items():
        kind = "native (TetherSB3VecEnv)" if env_id in tether_env.ENV_IDS else "DummyVecEnv"
        length = np.mean([info["l"] for info in models[env_id].ep_info_buffer])
        print(f"| {env_id} | {kind} | {loop:,.0f} | {rollout:,.0f} | {length:.1f} |")
    for env_id in args.env:
        paired = np.array(rates[env_id]) / np.array(rates[REFERENCE_ID])  # (repeats, 2)
        per_repeat = ", ".join(f"{loop:.2f}" for loop in paired[:, 0])
        print(
            f"ratio {env_id} / {REFERENCE_ID} ({args.algo.upper()}): loop min "
            f"{paired[:, 0].min():.2f} (target >= 0.8; per paired repeat {per_repeat}), "
            f"rollouts min {paired[:, 1].min():.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
