"""RLlib PPO (new API stack) on any tether_env id: ``python -m train.rllib --env ID``.

    python -m train.rllib --env tether_env/Deploy-v2 --timesteps 200000
    python -m train.rllib --resume runs/rllib/Deploy-v2_s0_... --timesteps 100000
    python -m train.rllib --evaluate runs/rllib/Deploy-v2_s0_.../checkpoint --episodes 200

Needs the ``rllib`` extra, which pins gymnasium 1.2.2: install it in its own venv (README,
"Distributed training"). The env is registered in Ray's registry (:data:`RLLIB_ENV`); each
env runner steps ``--num-envs`` formations through the native vector env (Gymnasium's
``vector_entry_point`` mode, one compiled call per step). Run directory (``RUN_DIR``)::

    config.json     CLI options and RLlib's full AlgorithmConfig
    command.txt     every command line that wrote to this run
    run.json        seed, git revision, versions, wall time, env steps
    progress.jsonl  one line per training iteration (env steps, mean episode return, ...)
    checkpoint/     the final RLlib checkpoint (Algorithm.save_to_path), restorable
    checkpoints/    periodic checkpoints (--checkpoint-every iterations)
    report/         held-out evaluation vs the baselines: the table of ``train.evaluate``

Evaluation uses ``train.reporting.evaluate`` unchanged: the deterministic policy (the Gaussian's
mean) of the checkpoint's RLModule runs the held-out seeds (2_000_000 + i) next to the three
baselines.
RLlib resets env runner w with the seed ``seed + w``; :class:`EnvRunnerSeeds` turns that into
children w n .. w n + n - 1 of ``SeedSequence(seed)`` (n = ``--num-envs``, see
:mod:`train.running.seeds`), so no two runs or runners share a scenario stream.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import tether_env
from tether_env import DEFAULT_ENV_ID
from tether_env.cli import (
    ArgumentParser,
    nonnegative_int,
    positive_float,
    positive_int,
    refusals,
    writable_dir,
)
from tether_env.evaluation import HELD_OUT_SEED

from ..running.cli import train_seed
from ..running.rundir import (
    RUN_DIR_PATTERN,
    append_command,
    default_run_dir,
    git_revision,
    library_versions,
    merge_run_json,
)
from ..running.seeds import TRAIN_SEED_LIMIT, check_train_seed, sub_env_seeds

RLLIB_ENV = "tether_env_rllib"
CHECKPOINT, CHECKPOINTS = "checkpoint", "checkpoints"
MODULE_PATH = ("learner_group", "learner", "rl_module", "default_policy")


class EnvRunnerSeeds(gym.vector.VectorWrapper):
    """Seed the sub-envs of RLlib env runner w from children w n .. w n + n - 1 of
    ``SeedSequence(run_seed)`` (:func:`train.running.seeds.sub_env_seeds`).

    RLlib resets runner w's vector env with the int seed ``run_seed + w``, which the native
    vector env would turn into the streams run_seed + w + i, shared with other runs' runners.
    """

    def __init__(self, env: gym.vector.VectorEnv, run_seed: int) -> None:
        super().__init__(env)
        self.run_seed = int(run_seed)

    def reset(self, *, seed=None, options=None):
        if isinstance(seed, (int, np.integer)):
            runner = int(seed) - self.run_seed
            if runner < 0:
                raise ValueError(f"reset seed {seed} lies below the run seed {self.run_seed}")
            seed = sub_env_seeds(self.run_seed, self.num_envs, runner * self.num_envs)
        return self.env.reset(seed=seed, options=options)


def make_env(env_config: dict) -> gym.Env | gym.vector.VectorEnv:
    """Env creator of :data:`RLLIB_ENV`: ``{"env_id": ID, "seed": S, **kwargs}``; RLlib adds
    ``num_envs`` when it builds a vector env, which is then the native vector env with
    :class:`EnvRunnerSeeds` (when ``seed`` is given)."""
    kwargs = dict(env_config)
    env_id, num_envs = kwargs.pop("env_id"), kwargs.pop("num_envs", None)
    run_seed = kwargs.pop("seed", None)
    if num_envs is None:
        return gym.make(env_id, **kwargs)
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    return env if run_seed is None else EnvRunnerSeeds(env, run_seed)


def register() -> None:
    """Register :data:`RLLIB_ENV` in Ray's registry (idempotent)."""
    from ray.tune.registry import register_env

    register_env(RLLIB_ENV, make_env)


def ppo_config(args: argparse.Namespace):
    """RLlib's PPOConfig from the CLI options (torch, new API stack, local learner)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    return (
        PPOConfig()
        .environment(env=RLLIB_ENV, env_config={"env_id": args.env, "seed": args.seed})
        .framework("torch")
        .env_runners(
            num_env_runners=args.num_env_runners,
            num_envs_per_env_runner=args.num_envs,
            gym_env_vectorize_mode="vector_entry_point",
            rollout_fragment_length="auto",
        )
        .learners(num_learners=0)
        .training(
            lr=args.lr,
            gamma=args.gamma,
            lambda_=0.95,
            clip_param=0.2,
            vf_clip_param=args.vf_clip,
            train_batch_size_per_learner=args.train_batch_size,
            minibatch_size=args.minibatch_size,
            num_epochs=args.num_epochs,
        )
        .rl_module(
            model_config=DefaultModelConfig(fcnet_hiddens=args.hidden, vf_share_layers=False)
        )
        .debugging(seed=args.seed)
    )


class RLlibPolicy:
    """An RLlib RLModule behind SB3's ``predict`` (so ``train.reporting.evaluate`` scores it
    unchanged).

    Deterministic actions are the action distribution's mode (the Gaussian's mean), clipped to
    the action space as RLlib's module-to-env connector does.
    """

    def __init__(self, module, action_space: gym.spaces.Box) -> None:
        self.module = module
        self.low, self.high = action_space.low, action_space.high
        self.dist_cls = module.get_inference_action_dist_cls()

    @classmethod
    def from_checkpoint(cls, checkpoint: str | Path, env_id: str) -> RLlibPolicy:
        """The policy of an Algorithm checkpoint (``RUN_DIR/checkpoint``) or an RLModule dir."""
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(checkpoint).resolve()
        if (path / Path(*MODULE_PATH)).is_dir():
            path = path / Path(*MODULE_PATH)
        if not (path / "module_state.pkl").exists() and not any(path.glob("module_state*")):
            raise FileNotFoundError(f"{checkpoint} is not an RLlib checkpoint of a PPO module")
        env = gym.make(env_id)
        policy = cls(RLModule.from_checkpoint(str(path)), env.action_space)
        env.close()
        return policy

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        import torch

        obs = np.asarray(observation, dtype=np.float32)
        batch = torch.as_tensor(obs.reshape(-1, obs.shape[-1]))
        with torch.no_grad():
            out = self.module.forward_inference({"obs": batch})
            dist = self.dist_cls.from_logits(out["action_dist_inputs"])
            action = (dist.to_deterministic() if deterministic else dist).sample().numpy()
        action = np.clip(action, self.low, self.high).astype(np.float32)
        return action.reshape(*obs.shape[:-1], -1), state


def write_metadata(run_dir: Path, args: argparse.Namespace, **extra: Any) -> dict:
    """run.json, merged with ``extra`` (seed, git revision, versions, progress)."""
    return merge_run_json(
        run_dir,
        env_id=args.env,
        algo="rllib_ppo",
        seed=args.seed,
        git=git_revision(),
        versions=library_versions("ray", "torch", "gymnasium", "tether_env"),
        **extra,
    )


def checkpoint_env_id(checkpoint: str | Path) -> str:
    """The env id a checkpoint was trained on, from its run's metadata: ``run.json`` (or the
    options in ``config.json``) of the run directory holding ``checkpoint/`` or
    ``checkpoints/iter_N/``."""
    path = Path(checkpoint).resolve()
    for run_dir in (path, *path.parents[:2]):
        if (run_dir / "run.json").is_file():
            return json.loads((run_dir / "run.json").read_text())["env_id"]
        if (run_dir / "config.json").is_file():
            return json.loads((run_dir / "config.json").read_text())["options"]["env"]
    raise FileNotFoundError(
        f"no run.json or config.json of a train.rllib run above {checkpoint}; pass --env"
    )


def iteration_summary(result: dict) -> dict:
    """The few numbers of an RLlib training result worth a progress line."""
    runners = result.get("env_runners", {})
    return {
        "iteration": int(result["training_iteration"]),
        "env_steps": int(runners.get("num_env_steps_sampled_lifetime", 0)),
        "episode_return_mean": float(runners.get("episode_return_mean", np.nan)),
        "episode_len_mean": float(runners.get("episode_len_mean", np.nan)),
        "time_s": float(result.get("time_total_s", np.nan)),
    }


def train_rllib(args: argparse.Namespace):
    """Train (or resume) for ``args.timesteps`` more env steps; returns (algo, run_dir)."""
    from ray.rllib.algorithms.algorithm import Algorithm

    register()
    if args.resume:
        run_dir = Path(args.resume)
        saved = json.loads((run_dir / "config.json").read_text())["options"]
        for key in ("env", "seed", "num_envs", "num_env_runners"):
            setattr(args, key, saved[key])
        algo = Algorithm.from_checkpoint(str((run_dir / CHECKPOINT).resolve()))
    else:
        check_train_seed(args.seed)
        run_dir = Path(args.out) if args.out else default_run_dir(args.env, "rllib", args.seed)
        if (run_dir / CHECKPOINT).exists():
            raise FileExistsError(f"{run_dir} already holds a checkpoint; use --resume {run_dir}")
        config = ppo_config(args)
        run_dir.mkdir(parents=True, exist_ok=True)
        options = {k: v for k, v in vars(args).items() if k != "argv"}
        (run_dir / "config.json").write_text(
            json.dumps({"options": options, "rllib": config.to_dict()}, indent=1, default=str)
        )
        algo = config.build_algo()
    append_command(run_dir, args.argv, "train.rllib")
    meta = write_metadata(run_dir, args)
    start_steps = meta.get("env_steps", 0)
    start, steps, summary = time.time(), start_steps, None
    with open(run_dir / "progress.jsonl", "a") as log:
        while steps < start_steps + args.timesteps:
            summary = iteration_summary(algo.train())
            steps = summary["env_steps"]
            log.write(json.dumps(summary) + "\n")
            log.flush()
            if args.verbose:
                print(
                    f"iter {summary['iteration']:4d}  steps {steps:9d}  "
                    f"return {summary['episode_return_mean']:9.2f}  "
                    f"len {summary['episode_len_mean']:6.1f}  {summary['time_s']:7.1f} s"
                )
            if args.checkpoint_every and summary["iteration"] % args.checkpoint_every == 0:
                algo.save_to_path(
                    str((run_dir / CHECKPOINTS / f"iter_{summary['iteration']:05d}").resolve())
                )
    algo.save_to_path(str((run_dir / CHECKPOINT).resolve()))
    write_metadata(
        run_dir,
        args,
        env_steps=int(steps),
        iterations=summary["iteration"] if summary else meta.get("iterations", 0),
        train_wall_s=meta.get("train_wall_s", 0.0) + time.time() - start,
        resumes=meta.get("resumes", -1) + 1,
    )
    return algo, run_dir


def report(
    checkpoint: str | Path, env_id: str, episodes: int, out: str | Path, verbose: int = 1
) -> dict:
    """The held-out table of ``train.evaluate`` for the checkpoint's policy and the baselines."""
    from ..reporting.evaluate import evaluate

    policy = RLlibPolicy.from_checkpoint(checkpoint, env_id)
    named = {"rllib ppo": policy}
    return evaluate(
        env_id, ["sine", "smooth", "damper"], episodes, HELD_OUT_SEED, out, verbose, named
    )


def parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog="python -m train.rllib", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--env",
        default=None,
        choices=tether_env.ENV_IDS,
        metavar="ID",
        help=f"env id, one of {list(tether_env.ENV_IDS)} (None: {DEFAULT_ENV_ID} for training, "
        "the checkpoint's env with --evaluate)",
    )
    p.add_argument(
        "--timesteps",
        type=positive_int,
        default=200_000,
        help="env steps to train, >= 1 (more, with --resume)",
    )
    p.add_argument(
        "--seed",
        type=train_seed,
        default=0,
        help=f"training seed in [0, {TRAIN_SEED_LIMIT - 1}] (sub-env seeds spawned from it)",
    )
    p.add_argument(
        "--num-envs",
        type=positive_int,
        default=16,
        help="formations per env runner (native vector env)",
    )
    p.add_argument(
        "--num-env-runners",
        type=nonnegative_int,
        default=0,
        help="remote env runners (0: sample in the driver, best on 2 cores)",
    )
    p.add_argument("--lr", type=positive_float, default=3e-4, help="learning rate")
    p.add_argument("--gamma", type=discount, default=0.995, help="discount factor, in (0, 1]")
    p.add_argument(
        "--train-batch-size", type=positive_int, default=8192, help="env steps per iteration"
    )
    p.add_argument("--minibatch-size", type=positive_int, default=1024, help="SGD minibatch size")
    p.add_argument("--num-epochs", type=positive_int, default=10, help="SGD epochs per iteration")
    p.add_argument("--vf-clip", type=positive_float, default=1e4, help="value-function loss clip")
    p.add_argument(
        "--hidden", type=positive_int, nargs="+", default=[64, 64], help="MLP hidden sizes"
    )
    p.add_argument(
        "--checkpoint-every",
        type=nonnegative_int,
        default=0,
        help="iterations between checkpoints (0: only the final one)",
    )
    p.add_argument(
        "--episodes",
        type=nonnegative_int,
        default=200,
        help="held-out evaluation episodes (0: no report)",
    )
    p.add_argument(
        "--out",
        type=writable_dir,
        default=None,
        metavar="RUN_DIR",
        help=f"run directory (None: {RUN_DIR_PATTERN.replace('ALGO', 'rllib')})",
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="RUN_DIR",
        help="continue the run in RUN_DIR from its checkpoint",
    )
    p.add_argument(
        "--evaluate",
        default=None,
        metavar="CHECKPOINT",
        help="only evaluate CHECKPOINT (a run's checkpoint/ dir) on the held-out seeds",
    )
    p.add_argument(
        "--num-cpus", type=positive_int, default=None, help="CPUs of the local Ray (None: all)"
    )
    p.add_argument(
        "--address", default=None, help="Ray cluster address (default RAY_ADDRESS, else local)"
    )
    p.add_argument("-v", "--verbose", type=nonnegative_int, default=1, help="verbosity (0: quiet)")
    return p


def discount(text: str) -> float:
    """``type=`` of ``--gamma``: a number in (0, 1]."""
    value = positive_float(text)
    if value > 1.0:
        raise argparse.ArgumentTypeError(f"must lie in (0, 1], got {text!r}")
    return value


def check_args(args: argparse.Namespace) -> None:
    """Refuse what the run could not use, before Ray starts: a ``--resume`` of a directory that
    is no train.rllib run or whose env is not ``--env``, a fresh ``--out`` that holds a
    checkpoint, an ``--evaluate`` path that is no checkpoint (or whose env is unknown)."""
    if args.evaluate:
        if not Path(args.evaluate).is_dir():
            raise FileNotFoundError(f"--evaluate {args.evaluate}: no checkpoint directory there")
        if args.env is None:
            checkpoint_env_id(args.evaluate)
        return
    if args.resume:
        run_dir = Path(args.resume)
        config = run_dir / "config.json"
        if not config.is_file():
            also = " (a python -m train run: resume it with python -m train)"
            train_run = (run_dir / "config.yml").is_file()
            raise FileNotFoundError(
                f"--resume {run_dir}: not a train.rllib run directory (no config.json)"
                + (also if train_run else "")
            )
        try:
            saved = json.loads(config.read_text())["options"]
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{config}: not a train.rllib config ({exc!r})") from None
        if args.env is not None and args.env != saved.get("env"):
            raise ValueError(
                f"--resume {run_dir} is a run on {saved.get('env')}; --env {args.env} is not "
                "(leave it out)"
            )
        if not (run_dir / CHECKPOINT).is_dir():
            raise FileNotFoundError(f"--resume {run_dir}: no {CHECKPOINT}/ to resume from")
        return
    if args.out is not None and (Path(args.out) / CHECKPOINT).exists():
        raise FileExistsError(f"{args.out} already holds a checkpoint; use --resume {args.out}")


def main(argv: list[str] | None = None) -> int:
    import ray

    from .sweep import init_ray, set_threads

    argv = sys.argv[1:] if argv is None else list(argv)
    p = parser()
    args = p.parse_args(argv)
    args.argv = argv
    with refusals(p):  # before Ray starts
        check_args(args)
    set_threads(1)
    if args.evaluate:
        env_id = args.env or checkpoint_env_id(args.evaluate)
        out = Path(args.out or Path(args.evaluate).parent / "report")
        report(args.evaluate, env_id, args.episodes, out, args.verbose)
        return 0
    args.env = args.env or DEFAULT_ENV_ID
    init_ray(args.address, args.num_cpus, 1)
    try:
        algo, run_dir = train_rllib(args)
        algo.stop()
    finally:
        ray.shutdown()
    if args.episodes:
        report(run_dir / CHECKPOINT, args.env, args.episodes, run_dir / "report", args.verbose)
    print(f"run directory: {run_dir}")
    return 0
