"""The baseline table of docs/results.md: every shipped agent and the baselines, held-out seeds.

    python -m train.baseline_table --episodes 200 --out runs/baseline_table
    python -m train.evaluate --suite --episodes 200 --out runs/suite   # every current task

For each env with shipped agents (``--suite``: every registered task of the newest version, with
or without agents), runs :func:`train.reporting.evaluate.evaluate` (table, plots, JSON in
``OUT/<EnvName>/``) and prints one rl-zoo-style Markdown table with the baselines as rows; each
env's failure taxonomy and mean first actions are in its ``results.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import tether_env
from agents.pretrained import available_pretrained
from tether_env.envs.tasks import NEWEST_VERSION
from tether_env.evaluation import HELD_OUT_SEED

from .evaluate import SUMMARY_HEADERS, evaluate, summary_cells
from .tables import markdown_table


def suite_ids() -> list[str]:
    """Every registered task of the newest version, in registration order (the suite)."""
    return [i for i in tether_env.ENV_IDS if i.endswith(f"-v{NEWEST_VERSION}")]


def baseline_table(
    episodes: int, seed: int, out: str | Path, verbose: int = 0, env_ids=None
) -> str:
    """The table over ``env_ids`` (None: the envs with shipped agents), written to
    ``OUT/baseline_table.md`` and returned."""
    out = Path(out)
    if env_ids is None:
        envs = sorted({env for env, _ in available_pretrained()})
    else:
        envs = list(env_ids)
    rows = []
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
        name = env_id.split("/")[-1]
        rows += [[name, label, *summary_cells(s)] for label, s in result["summaries"].items()]
    table = markdown_table(["env", "policy", *SUMMARY_HEADERS], rows)
    (out / "baseline_table.md").write_text(
        f"{episodes} held-out episodes per policy (seeds {seed}..{seed + episodes - 1}).\n\n"
        f"{table}\n"
    )
    return table


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m train.baseline_table", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--episodes", type=int, default=200, help="held-out episodes per policy")
    p.add_argument("--seed", type=int, default=HELD_OUT_SEED, help="first held-out seed")
    p.add_argument("--out", default="runs/baseline_table", help="output directory")
    args = p.parse_args(argv)
    print(baseline_table(args.episodes, args.seed, args.out))
    return 0
