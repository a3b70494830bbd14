"""Profile of SB3 PPO rollouts: the shares of reset, compiled step, policy and Python glue.

Usage: python benchmarks/profile_rollout.py [ID] [--rollouts 3]

PPO as in ``bench_train.py`` (16 envs, MLP 64x64, n_steps 256, torch and numba on one thread),
warmed up by one rollout + update, then ``collect_rollouts`` under cProfile. Shares of the
profiled time: reset = the vector env's resets (``_reset_row``/``_reset_rows``, reset infos
included), compiled step = ``core.step_batch_*``, policy = the policy's ``forward`` and
``obs_as_tensor``, Python glue = the rest (infos, the SB3 adapter, VecMonitor, VecNormalize,
the rollout buffer); env + adapter = everything under ``TetherSB3VecEnv.step_wait`` (vector env,
compiled step, resets, infos, the adapter's list of dicts).

Then the same number of rollouts without the profiler (which inflates Python calls), timing
``TetherSB3VecEnv.step_wait`` with ``perf_counter``: the env + adapter share of the rollouts' wall
time, the issue-18 target (<= 15 %). Results: docs/profile_resets.md.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import torch  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from benchmarks.bench_train import make_env, make_model  # noqa: E402

N_ENVS, N_STEPS = 16, 256


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("env_id", nargs="?", default="tether_env/Retrieve-v2")
    p.add_argument("--rollouts", type=int, default=3, help="profiled rollouts")
    p.add_argument("--top", type=int, default=12, help="functions listed by own time")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    ppo = argparse.Namespace(
        algo="ppo", n_steps=N_STEPS, batch_size=2048, n_epochs=10, net_arch=[64, 64],
        log_std_init=-1.0,
    )  # fmt: skip
    model = make_model(make_env(args.env_id, N_ENVS, 0), ppo)
    model.learn(N_STEPS * N_ENVS)  # warm-up: numba compilation, torch set-up
    _, callback = model._setup_learn(10**9, callback=None, reset_num_timesteps=False)
    callback.on_training_start(locals(), globals())
    profile = cProfile.Profile()
    start = time.perf_counter()
    profile.enable()
    for _ in range(args.rollouts):
        model.collect_rollouts(model.env, callback, model.rollout_buffer, n_rollout_steps=N_STEPS)
    profile.disable()
    wall = time.perf_counter() - start
    stats = pstats.Stats(profile)
    total = sum(v[2] for v in stats.stats.values())

    def cumulative(names, module):
        return sum(v[3] for k, v in stats.stats.items() if k[2] in names and k[0].endswith(module))

    reset = cumulative(("_reset_row", "_reset_rows"), "vector_env.py")
    adapter = cumulative(("step_wait",), "sb3.py")
    step = sum(v[2] for k, v in stats.stats.items() if k[2].startswith("step_batch_"))
    policy = cumulative(("forward",), "policies.py") + cumulative(("obs_as_tensor",), "utils.py")
    glue = total - reset - step - policy
    lengths = [info["l"] for info in model.ep_info_buffer]
    steps = args.rollouts * N_STEPS * N_ENVS
    print(
        f"{args.env_id}: {args.rollouts} rollouts x {N_STEPS * N_ENVS} env-steps in {wall:.2f} s "
        f"({steps / wall:,.0f} env-steps/s under the profiler), mean episode length "
        f"{sum(lengths) / max(len(lengths), 1):.1f}"
    )
    print(
        f"shares: reset {reset / total:.1%} | compiled step {step / total:.1%} | policy "
        f"{policy / total:.1%} | Python glue {glue / total:.1%} | env + adapter "
        f"{adapter / total:.1%}"
    )
    stats.sort_stats("tottime").print_stats(args.top)
    in_env, compiled, wall = timed_rollouts(model, callback, args.rollouts)
    print(
        f"without the profiler: {steps / wall:,.0f} env-steps/s; env + adapter (step_wait) "
        f"{in_env:.2f} s of {wall:.2f} s = {in_env / wall:.1%} of the rollouts' wall time, of "
        f"which the compiled step (EpisodeBatch.step) {compiled / wall:.1%} and Python "
        f"{(in_env - compiled) / wall:.1%}"
    )


def _timed(obj, name: str, spent: list, slot: int) -> None:
    """Replace ``obj.name`` by a wrapper adding its wall time to ``spent[slot]``."""
    inner = getattr(obj, name)

    def timed(*args, **kwargs):
        start = time.perf_counter()
        out = inner(*args, **kwargs)
        spent[slot] += time.perf_counter() - start
        return out

    setattr(obj, name, timed)


def timed_rollouts(model, callback, rollouts: int) -> tuple[float, float, float]:
    """(seconds inside the adapter's ``step_wait``, of those in the compiled batch step, wall
    seconds) of ``rollouts`` rollouts without the profiler."""
    adapter = model.env.unwrapped
    batch = adapter.venv._batch
    spent = [0.0, 0.0]
    _timed(adapter, "step_wait", spent, 0)  # VecEnv.step and every wrapper call it on the instance
    _timed(batch, "step", spent, 1)
    start = time.perf_counter()
    for _ in range(rollouts):
        model.collect_rollouts(model.env, callback, model.rollout_buffer, n_rollout_steps=N_STEPS)
    wall = time.perf_counter() - start
    del adapter.step_wait, batch.step
    return spent[0], spent[1], wall


if __name__ == "__main__":
    main()
