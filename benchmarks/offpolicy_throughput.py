"""Off-policy training throughput: SB3's SAC against SBX's SAC, TQC and CrossQ on one env.

Usage: python benchmarks/offpolicy_throughput.py [--env tether_env/Deploy-v2] [--steps 2048]
       [--repeats 2] [--learning-starts 1024] [--learner ALGO:BACKEND[:FILE] ...] [--out JSON]

Each learner is built as ``python -m train`` builds it: its resolved config
(``train/hyperparams/ALGO.yml``, or FILE: 16 envs, its networks and batch size, one gradient step
per 8 env steps), the training env (native vector env, VecNormalize) and ``build_model``. Only the
warm-up is shortened (``learning_starts``, random actions with no update) and the replay buffer
made smaller (100,000 transitions: memory, not speed). Each learner is warmed up (its random
steps, then one timed-out block of updates: numba's and XLA's compilation), then timed over
``--steps`` env steps of ``model.learn`` per repeat, the learners alternating within each repeat
so that they share the machine's load. torch, numba and XLA run one thread each
(:func:`train.running.threads.single_thread_xla`, set before JAX is imported), as in a training.

Prints, per learner, the env steps/s of its best repeat, the process's CPU seconds per wall
second while timed (1.0 at most with one busy thread on an idle core, less when the cores are
shared), the env steps per CPU second (what one idle core would give: once compiled, every
learner computes on one thread at a time) and both rates over SB3 SAC's in the same repeat
(paired): the median and the minimum over the repeats. ``--out`` writes the same as JSON
(docs/training.md quotes docs/figures/Deploy-v2/offpolicy_throughput.json).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import tempfile
import time
from pathlib import Path

# one XLA thread, as python -m train has it: before anything imports JAX
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from train.running.threads import single_thread_xla  # noqa: E402

single_thread_xla()

import numpy as np  # noqa: E402

from train.running.config import split  # noqa: E402
from train.running.envs import make_train_env  # noqa: E402
from train.running.run import build_model  # noqa: E402
from train.running.runconfig import RunSpec, resolve  # noqa: E402

DEFAULT_LEARNERS = (
    "sac:sb3",
    "sac:sbx",
    "tqc:sbx",
    "crossq:sbx",
    "crossq:sbx:train/hyperparams/crossq_wide.yml",
)
REFERENCE = "sac:sb3"
BUFFER_SIZE = 100_000


def parse_learner(text: str) -> tuple[str, str, str | None]:
    """``ALGO:BACKEND[:FILE]`` -> (algo, backend, config file or None)."""
    parts = text.split(":", 2)
    if len(parts) < 2:
        raise argparse.ArgumentTypeError(f"expected ALGO:BACKEND[:FILE], got {text!r}")
    return parts[0], parts[1], parts[2] if len(parts) == 3 else None


def build(env_id: str, learner: tuple, learning_starts: int, out: Path):
    """(model, config) of ``learner`` as python -m train builds it, warm-up shortened."""
    algo, backend, config_file = learner
    config = resolve(RunSpec(env_id, algo, backend=backend, config_file=config_file))
    hp = config["hyperparams"]
    hp.update(learning_starts=learning_starts, buffer_size=BUFFER_SIZE)
    run, _ = split(hp)
    env = make_train_env(env_id, hp["n_envs"], 0, run, hp.get("gamma"))
    return build_model(config, env, out), config


def timed_learn(model, steps: int) -> tuple[float, float]:
    """(env steps/s, CPU s per wall s of the process) of ``model.learn(steps)`` going on."""
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(steps, reset_num_timesteps=False)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return steps / wall, cpu / wall


def main(argv: list[str] | None = None) -> int:
    import numba
    import torch

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default="tether_env/Deploy-v2", help="env id")
    p.add_argument("--steps", type=int, default=2048, help="timed env steps per repeat")
    p.add_argument("--repeats", type=int, default=2, help="alternating timed repeats")
    p.add_argument("--learning-starts", type=int, default=1024, help="random warm-up steps")
    p.add_argument(
        "--learner",
        type=parse_learner,
        action="append",
        default=None,
        help=f"ALGO:BACKEND[:FILE], repeatable (default: {' '.join(DEFAULT_LEARNERS)})",
    )
    p.add_argument("--out", default=None, help="write the results as JSON here")
    args = p.parse_args(argv)
    learners = args.learner or [parse_learner(t) for t in DEFAULT_LEARNERS]
    names = [f"{a}:{b}" + (f":{f}" if f else "") for a, b, f in learners]
    if REFERENCE not in names:
        p.error(f"the learners must include the reference {REFERENCE}")
    torch.set_num_threads(1)
    numba.set_num_threads(1)
    load_start = os.getloadavg()
    models, configs = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, learner in zip(names, learners, strict=True):
            models[name], configs[name] = build(args.env, learner, args.learning_starts, Path(tmp))
            n_envs = models[name].n_envs
            # the random steps, then updates until the compiled functions exist
            models[name].learn(args.learning_starts + 4 * n_envs)
        rates = {name: [] for name in names}
        cpu = {name: [] for name in names}
        for _ in range(args.repeats):
            for name, model in models.items():
                rate, busy = timed_learn(model, args.steps)
                rates[name].append(rate)
                cpu[name].append(busy)
        for model in models.values():
            model.env.close()
    per_cpu = {name: np.array(rates[name]) / np.array(cpu[name]) for name in names}
    ratios = {name: np.array(rates[name]) / np.array(rates[REFERENCE]) for name in names}
    cpu_ratios = {name: per_cpu[name] / per_cpu[REFERENCE] for name in names}
    result = {
        "env_id": args.env,
        "command": shlex.join(["python", "benchmarks/offpolicy_throughput.py", *sys.argv[1:]]),
        "date": time.strftime("%Y-%m-%d"),
        "steps_per_repeat": args.steps,
        "repeats": args.repeats,
        "load_average_1min": [load_start[0], os.getloadavg()[0]],
        "cores": os.cpu_count(),
        "learners": {
            name: {
                "env_steps_per_s": rates[name],
                "cpu_per_wall": cpu[name],
                "ratio_to_sb3_sac": ratios[name].tolist(),
                "env_steps_per_cpu_s": per_cpu[name].tolist(),
                "cpu_ratio_to_sb3_sac": cpu_ratios[name].tolist(),
                "n_envs": configs[name]["hyperparams"]["n_envs"],
                "gradient_steps": configs[name]["hyperparams"]["gradient_steps"],
                "net_arch": (configs[name]["hyperparams"].get("policy_kwargs") or {}).get(
                    "net_arch"
                ),
            }
            for name in names
        },
    }
    print(
        f"{args.env}, {args.steps} timed env steps x {args.repeats} repeats per learner, "
        f"load average {load_start[0]:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    print(
        "| learner | env steps/s (best) | CPU s / wall s | ratio to SB3 SAC (median, min) | "
        "env steps / CPU s (best) | ratio to SB3 SAC (median, min) |"
    )
    print("|---|---|---|---|---|---|")
    for name in names:
        r, c = ratios[name], cpu_ratios[name]
        print(
            f"| {name} | {max(rates[name]):,.0f} | {np.median(cpu[name]):.2f} | "
            f"{np.median(r):.2f}, {r.min():.2f} | {per_cpu[name].max():,.0f} | "
            f"{np.median(c):.2f}, {c.min():.2f} |"
        )
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
