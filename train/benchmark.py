"""The benchmark table of docs/results.md: every shipped agent and the baselines, held-out seeds.

    python -m train.benchmark --episodes 200 --out runs/benchmark

For each env with shipped agents, runs :func:`train.evaluate.evaluate` (table, plots, JSON in
``OUT/<EnvName>/``) and prints one rl-zoo-style Markdown table with the baselines as rows.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.pretrained import available_pretrained

from .evaluate import evaluate
from .seeds import HELD_OUT_SEED

HEADER = (
    "| env | policy | success [95 % CI] | return (mean ± std) | slack fraction | median ripple "
    "| max strain | final length error [m] |\n|---|---|---|---|---|---|---|---|"
)


def row(env_id: str, label: str, s: dict) -> str:
    low, high = s["success_ci95"]
    return (
        f"| {env_id.split('/')[-1]} | {label} | {100 * s['success_rate']:.1f} % "
        f"[{100 * low:.1f}, {100 * high:.1f}] | {s['return_mean']:.1f} ± {s['return_std']:.1f} "
        f"| {s['slack_fraction_mean']:.4f} | {s['ripple_median']:.3f} "
        f"| {s['max_strain_mean']:.2e} | {s['final_length_error_m_mean']:.2f} |"
    )


def benchmark(episodes: int, seed: int, out: str | Path, verbose: int = 0) -> str:
    out = Path(out)
    envs = sorted({env for env, _ in available_pretrained()})
    lines = [HEADER]
    for env_id in envs:
        algos = [algo for env, algo in available_pretrained() if env == env_id]
        result = evaluate(
            env_id,
            ["sine", "smooth", "damper", *algos],
            episodes,
            seed,
            out / env_id.split("/")[-1],
            verbose,
        )
        lines += [row(env_id, label, s) for label, s in result["summaries"].items()]
    table = "\n".join(lines)
    (out / "benchmark.md").write_text(
        f"{episodes} held-out episodes per policy (seeds {seed}..{seed + episodes - 1}).\n\n"
        f"{table}\n"
    )
    return table


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m train.benchmark", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--episodes", type=int, default=200, help="held-out episodes per policy")
    p.add_argument("--seed", type=int, default=HELD_OUT_SEED, help="first held-out seed")
    p.add_argument("--out", default="runs/benchmark", help="output directory")
    args = p.parse_args(argv)
    print(benchmark(args.episodes, args.seed, args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
