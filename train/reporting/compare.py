"""The baseline table across learners, as benchmark papers publish it.

    python -m train.compare --out docs/figures/Deploy-v2/baseline_table \\
        --group ppo RUN [RUN ...] --group sac RUN [RUN ...] --group tqc RUN [RUN ...]

Each ``--group LABEL RUN...`` is one learner's training seeds, read as ``python -m
train.aggregate`` reads them (each run's held-out report and EvalCallback history) and its
``run.json`` (budget, training wall time, algorithm and backend). Writes ``OUT/compare.md``
(one row per learner: seeds, budget in env steps, training wall-clock, held-out success as the
IQM with its 95 % stratified-bootstrap CI from ``MIN_RUNS_FOR_IQM`` runs up, the mean, min and
max, and the failure taxonomy summed over seeds; the baselines below), ``OUT/compare.json``
(everything the table and the curves hold) and ``OUT/learning_curves.png`` (every learner's
EvalCallback success against env steps and against wall-clock, the baselines as lines). Every
group must hold runs of one env scored on the same held-out episodes (the baselines' per-episode
results agree), which is checked before anything is written.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tether_env.cli import ArgumentParser, refusals, writable_dir

from .aggregate import (
    MIN_RUNS_FOR_IQM,
    TAXONOMY_CLASSES,
    group_curve,
    plot_groups,
    summarize_runs,
)
from .evaluate import LABELS
from .tables import markdown_table

HEADERS = (
    "learner",
    "training seeds",
    "budget [env steps]",
    "train wall [min]",
    "success IQM [95 % CI]",
    "mean",
    "min",
    "max",
    "held-out return",
    "failures, all seeds: slack in steps 0-19 / slack later / other end / final length",
)


def load_group(label: str, run_dirs: list[str | Path], model: str = "final") -> dict:
    """One learner's seeds: the seed summary of :func:`train.reporting.aggregate.summarize_runs`,
    each run's ``run.json`` facts and failure counts, and the group's curve."""
    summary, runs = summarize_runs(run_dirs, model)
    metas = []
    for run_dir in map(Path, run_dirs):
        meta = run_dir / "run.json"
        if not meta.is_file():
            raise FileNotFoundError(f"{meta} is missing (not a run directory of python -m train)")
        metas.append(json.loads(meta.read_text()))
    counts = []
    for run in runs:
        taxonomy = run["agent"].get("failure_taxonomy", {}).get("counts")
        if taxonomy is None:
            raise ValueError(f"{run['run']}: the report has no failure taxonomy")
        counts.append({c: int(taxonomy[c]) for c in TAXONOMY_CLASSES})
    curve = group_curve(runs)
    return {
        "label": label,
        "algo": sorted({m["algo"] for m in metas}),
        "backend": sorted({m.get("backend", "sb3") for m in metas}),
        "seeds": [m["seed"] for m in metas],
        "from_scratch": all(m.get("from_scratch", False) for m in metas),
        "budget_env_steps": [int(m["total_timesteps"]) for m in metas],
        "train_wall_s": [float(m["train_wall_s"]) for m in metas],
        "failure_counts": counts,
        "summary": summary,
        "curve": None
        if curve is None
        else {
            "env_steps": curve[0].tolist(),
            "success_pct": curve[1].tolist(),
            "interval_pct": np.asarray(curve[2]).tolist(),
            "estimate": curve[3],
            "wall_s": None if curve[4] is None else curve[4].tolist(),
        },
        "_runs": runs,
    }


def baseline_episodes(runs: list[dict]) -> dict[str, list[tuple]]:
    """The baselines' per-episode (seed, success) of a run's report: equal for runs scored on the
    same held-out episodes."""
    out = {}
    for label in LABELS.values():
        episodes = runs[0]["per_episode"].get(label, [])
        out[label] = [(e.get("seed"), bool(e.get("is_success"))) for e in episodes]
    return out


def check_groups(groups: list[dict]) -> None:
    """One env, and every run on the same held-out episodes (the baselines' results agree)."""
    envs = {g["summary"]["env_id"] for g in groups}
    if len(envs) != 1:
        raise ValueError(f"--group: runs of one env expected, got {sorted(envs)}")
    labels = [g["label"] for g in groups]
    if len(set(labels)) != len(labels):
        raise ValueError(f"--group: each label once, got {labels}")
    reference = baseline_episodes(groups[0]["_runs"][:1])
    for g in groups:
        for run in g["_runs"]:
            if baseline_episodes([run]) != reference:
                raise ValueError(
                    f"{run['run']}: its baselines' held-out episodes differ from "
                    f"{groups[0]['_runs'][0]['run']}'s; every run must be scored on the same "
                    "episodes (the report's --episodes and --seed)"
                )


def span(values: list[float], spec: str) -> str:
    """One value, or "min-max" of several."""
    low, high = min(values), max(values)
    return (
        format(low, spec)
        if format(low, spec) == format(high, spec)
        else (f"{format(low, spec)}-{format(high, spec)}")
    )


def row(group: dict) -> list[str]:
    """The table row of one learner."""
    summary = group["summary"]
    success = 100 * np.array(summary["per_seed"]["success_rate"])
    stats = summary["success_over_runs"]
    if stats["method"] == "range":
        iqm = f"- (below {MIN_RUNS_FOR_IQM} runs)"
    else:
        low, high = (100 * x for x in stats["iqm_ci95"])
        iqm = f"{100 * stats['iqm']:.1f} % [{low:.1f}, {high:.1f}]"
    totals = [sum(c[k] for c in group["failure_counts"]) for k in TAXONOMY_CLASSES]
    return [
        group["label"],
        str(len(success)),
        span(group["budget_env_steps"], ",.0f"),
        span([w / 60 for w in group["train_wall_s"]], ".1f"),
        iqm,
        f"{success.mean():.1f} %",
        f"{success.min():.1f} %",
        f"{success.max():.1f} %",
        f"{np.mean(summary['per_seed']['return_mean']):.1f}",
        " / ".join(map(str, totals)),
    ]


def baseline_rows(group: dict) -> list[list[str]]:
    """The classical baselines on the same held-out episodes (one report's rows: they are equal
    in every run, :func:`check_groups`), success and return as the learners' cells."""
    rows = []
    for label, result in group["_runs"][0]["baselines"].items():
        counts = result.get("failure_taxonomy", {}).get("counts")
        failures = " / ".join(str(counts[c]) for c in TAXONOMY_CLASSES) if counts else "-"
        success = f"{100 * result['success_rate']:.1f} %"
        rows.append(
            [label, "-", "-", "-", "-", success, success, success,
             f"{result['return_mean']:.1f}", failures]
        )  # fmt: skip
    return rows


def markdown(groups: list[dict]) -> str:
    """``compare.md``: the learners' table, then the baselines on the same episodes."""
    first = groups[0]["summary"]
    per_seed = [
        f"- {g['label']} ({', '.join(g['algo'])} on {', '.join(g['backend'])}"
        f"{', from scratch' if g['from_scratch'] else ''}): "
        + ", ".join(
            f"{s} {100 * r:.1f} %"
            for s, r in zip(g["seeds"], g["summary"]["per_seed"]["success_rate"], strict=True)
        )
        for g in groups
    ]
    return "\n".join(
        [
            f"{first['env_id']}, {first['model']} models, {first['episodes']} held-out episodes "
            "per training seed.",
            "",
            markdown_table(HEADERS, [*map(row, groups), *baseline_rows(groups[0])]),
            "",
            "The classical baselines' rows are their results on the same episodes (one report's: "
            "every run's agree); the learners' return is the mean over seeds of each seed's mean.",
            "",
            "Per training seed:",
            *per_seed,
            "",
        ]
    )


def write(groups: list[dict], out: str | Path) -> None:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "compare.md").write_text(markdown(groups))
    public = [{k: v for k, v in g.items() if not k.startswith("_")} for g in groups]
    (out / "compare.json").write_text(json.dumps(public, indent=1))
    plot_groups({g["label"]: g["_runs"] for g in groups}, out / "learning_curves.png")


def parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m train.compare", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--group",
        nargs="+",
        action="append",
        required=True,
        metavar=("LABEL", "RUN"),
        help="a learner's label, then its run directories (repeat per learner)",
    )
    p.add_argument("--out", type=writable_dir, required=True, help="output directory")
    p.add_argument("--model", choices=("final", "best"), default="final", help="which model")
    return p


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    groups = {}
    for label, *runs in args.group:
        if not runs:
            p.error(f"--group {label}: no run directories after the label")
        if label in groups:
            p.error(f"--group {label}: given twice")
        groups[label] = runs
    with refusals(p):  # every run is read and checked before anything is written
        loaded = [load_group(label, runs, args.model) for label, runs in groups.items()]
        check_groups(loaded)
    write(loaded, args.out)
    print(markdown(loaded))
    return 0
