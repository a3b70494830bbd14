"""Held-out evaluation of baselines and trained agents: Markdown table, PNG plots, JSON.

    python -m train.evaluate --env tether_env/Deploy-v1 --policy sine --policy smooth \\
        --policy damper --policy ppo --episodes 200 --seed 2000000 --out runs/eval/deploy

``--policy`` takes ``sine``, ``smooth``, ``damper``, a shipped agent's algo name (``ppo``,
``residual_ppo``, ... for ``--env``), or a path to a run directory / agent directory / model.zip.
The open-loop sine law is always evaluated. Episode i uses seed S + i (S defaults to the held-out
range, 2_000_000; training and EvalCallback seeds lie below it, see :mod:`train.running.seeds`). The
evaluation env is the registered env with its default reward, whatever reward shaping an agent
was trained with, so every row is scored on the same task.
"""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import tether_env
from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from agents.learners import SB3
from agents.pretrained import (
    PretrainedAgentError,
    available_pretrained,
    load_agent,
    pretrained_path,
)
from tether_env.cli import (
    ArgumentParser,
    nonnegative_int,
    positive_float,
    positive_int,
    refusals,
    writable_dir,
)
from tether_env.evaluation import (  # noqa: F401 - EPISODE_KEYS, Trace, wilson_interval re-exported
    EARLY_SLACK_STEPS,
    EPISODE_KEYS,
    FAILURE_CLASSES,
    FAILURE_LABELS,
    FIRST_ACTION_STEPS,
    HELD_OUT_SEED,
    Trace,
    run_episodes,
    summarize,
    wilson_interval,
)
from tether_env.figures import agg_figure

from .tables import markdown_table

BASELINES = {"sine": SineLawPolicy, "smooth": SmoothShapingPolicy, "damper": ShapingDamperPolicy}
LABELS = {
    "sine": "open-loop sine law",
    "smooth": "smooth open loop (1 - cos)",
    "damper": "shaping + damper",
}


def how_made(algo: str) -> str:
    """Short provenance label of an agent from its algo name, for a table row (the long form,
    in a run's metadata, is ``train.running.config.PROVENANCE``)."""
    if algo.startswith("bc_"):
        return "behaviour-cloned damper + RL fine-tuning"
    if algo.startswith("residual_"):
        return "residual on the damper"
    return "from scratch"


def agent_label(agent) -> str:
    """An agent's algo name, with the backend where it is not SB3 (``tqc on SBX``)."""
    return agent.algo if agent.backend == SB3 else f"{agent.algo} on {agent.backend.upper()}"


def policy_names(env_id: str) -> list[str]:
    """Valid ``--policy`` names for ``env_id`` (paths are accepted too)."""
    shipped = [algo for env, algo in available_pretrained() if env == env_id]
    return [*BASELINES, *shipped]


def resolve_policy(name: str, env_id: str, env, allow_other_task: bool = False):
    """(label, predictor) for a ``--policy`` value; an agent must have been trained on ``env``'s
    task and version unless ``allow_other_task``."""
    if name in BASELINES:
        return LABELS[name], BASELINES[name](env)
    path = Path(name)
    if path.exists():
        from .aggregate import portable_paths  # it imports this module

        agent = load_agent(path)
        agent.check_env(env, allow_other_task)
        shown = portable_paths([path])[0] if path.is_absolute() else path  # no machine's paths
        return f"{agent_label(agent)} ({how_made(agent.algo)}, {shown})", agent
    if any(env == env_id and algo == name for env, algo in available_pretrained()):
        agent = load_agent(pretrained_path(env_id, name))
        agent.check_env(env, allow_other_task)
        # the shipped name, not the algo: decentralised_ppo and ppo are both PPO agents
        shipped = name if agent.backend == SB3 else f"{name} on {agent.backend.upper()}"
        return f"{shipped} ({how_made(name)}, shipped)", agent
    raise PretrainedAgentError(
        f"unknown policy {name!r} for {env_id!r}; valid: {policy_names(env_id)} or a path to a "
        f"run directory, agent directory or model.zip"
    )


SUMMARY_HEADERS = (
    "success [95 % CI]",
    "return (mean ± std)",
    "slack fraction",
    "median ripple",
    "max strain",
    "final length error [m]",
)


def summary_cells(s: dict) -> list[str]:
    """The table cells of one policy's summary, in the order of ``SUMMARY_HEADERS``."""
    low, high = s["success_ci95"]
    return [
        f"{100 * s['success_rate']:.1f} % [{100 * low:.1f}, {100 * high:.1f}]",
        f"{s['return_mean']:.1f} ± {s['return_std']:.1f}",
        f"{s['slack_fraction_mean']:.4f}",
        f"{s['ripple_median']:.3f}",
        f"{s['max_strain_mean']:.2e}",
        f"{s['final_length_error_m_mean']:.2f}",
    ]


def tether_words(env_kwargs: dict | None) -> str:
    """ " with C = 1e+06 m" for a report on another tether (``--stiffness``), else ""."""
    c = (env_kwargs or {}).get("stiffness_m")
    return "" if c is None else f" with C = {c:g} m"


def results_table(
    env_id: str, summaries: dict[str, dict], seed: int, env_kwargs: dict | None = None
) -> str:
    """The held-out report: the success table (one row per policy, with a note on what each
    column averages), the failure taxonomy and the mean first actions."""
    n = next(iter(summaries.values()))["episodes"]
    rows = [[label, *summary_cells(s)] for label, s in summaries.items()]
    lines = [
        f"### {env_id}{tether_words(env_kwargs)}: {n} held-out episodes "
        f"(seeds {seed}..{seed + n - 1})",
        "",
        markdown_table(["policy", *SUMMARY_HEADERS], rows),
        "",
        "slack fraction: mean over episodes of the fraction of substeps with a slack "
        "tether; median ripple: median over episodes of each episode's median relative strain "
        "ripple; max strain: mean over episodes of the episode's peak strain; final length "
        "error: mean over episodes of max_j |l_j - l_f,j|.",
        "",
        "Failures (count, share of all episodes), one class each: slack first seen in the first "
        f"{EARLY_SLACK_STEPS} control steps or later; else an end before the horizon (its "
        "reason); else a final length out of tolerance (tether: signed error final - target, "
        "mean and range over those episodes).",
        "",
        markdown_table(
            ["policy", "failures", *(FAILURE_LABELS[c] for c in FAILURE_CLASSES), "details"],
            [[label, *taxonomy_cells(s["failure_taxonomy"])] for label, s in summaries.items()],
        ),
        "",
        f"Mean action over episodes at control steps 0..{FIRST_ACTION_STEPS - 1} (tethers 1, 2, "
        "3; the zero action is the sine law, whose reel rate jumps at the start):",
        "",
        markdown_table(
            ["policy", *(f"step {k}" for k in range(FIRST_ACTION_STEPS))],
            [
                [label, *first_action_cells(s["mean_first_actions"])]
                for label, s in summaries.items()
            ],
        ),
        "",
    ]
    return "\n".join(lines)


def taxonomy_cells(t: dict) -> list[str]:
    """The taxonomy cells of one policy: failures, one "count (share)" per class, details."""
    share = lambda k: 100 * k / max(t["episodes"], 1)  # noqa: E731
    cells = [f"{t['failures']} ({share(t['failures']):.1f} %)"]
    cells += [f"{t['counts'][c]} ({100 * t['shares'][c]:.1f} %)" for c in FAILURE_CLASSES]
    details = [f"{reason} {k}" for reason, k in t["termination_reasons"].items()]
    details += [
        f"{tether}: {len(e)} x, {np.mean(e):+.1f} m [{min(e):+.1f}, {max(e):+.1f}]"
        for tether, e in t["length_errors_m"].items()
    ]
    return [*cells, "; ".join(details) or "-"]


def first_action_cells(mean_actions: list[list[float]]) -> list[str]:
    """One "(a1, a2, a3)" cell per control step (the three tethers' entries)."""
    return ["(" + ", ".join(f"{a:+.3f}" for a in step[:3]) + ")" for step in mean_actions]


def plot_all(
    out: Path, env_id: str, summaries: dict, traces: dict, agent_label: str | None
) -> list:
    """Three PNGs: strain/length vs theta, formation path, success bars. Returns their paths."""
    sine = LABELS["sine"]
    other = agent_label or next((k for k in traces if k != sine), None)
    shown = [k for k in (sine, other) if k is not None and traces.get(k) is not None]
    paths = []
    fig = agg_figure((9, 7))
    axes = fig.subplots(2, 1, sharex=True)
    for label in shown:
        t = traces[label].arrays()
        deg = np.degrees(t["theta"] - t["theta"][0])
        axes[0].plot(deg, t["strain"][:, 0], label=f"{label}, tether 1", lw=0.8)
        axes[1].plot(deg, t["lengths"][:, 0], label=label, lw=1.0)
    axes[0].axhline(0.0, color="k", lw=0.5)
    axes[0].set_ylabel("strain of tether 1")
    axes[1].set_ylabel("unstretched length of tether 1 [m]")
    axes[1].set_xlabel("true anomaly since start [deg]")
    axes[0].legend(fontsize=8)
    axes[1].legend(fontsize=8)
    fig.suptitle(f"{env_id}: strain and unstretched length, same seed")
    paths.append(_save(fig, out / "strain_length.png"))

    fig = agg_figure((5 * len(shown), 5))
    axes = fig.subplots(1, len(shown), squeeze=False)
    for ax, label in zip(axes[0], shown, strict=True):
        pos = traces[label].arrays()["position"]
        for i in range(3):
            ax.plot(pos[:, i, 2], pos[:, i, 1], lw=0.4, label=f"satellite {i + 1}")
        ax.set_aspect("equal")
        ax.set_xlabel("along-track z0 [m]")
        ax.set_ylabel("local vertical y0 [m]")
        ax.set_title(label, fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle(f"{env_id}: satellite paths in the orbital frame")
    paths.append(_save(fig, out / "formation_path.png"))

    fig = agg_figure((max(6, 1.6 * len(summaries)), 4))
    ax = fig.subplots()
    labels = list(summaries)
    rates = np.array([100 * summaries[k]["success_rate"] for k in labels])
    ci = np.array(
        [
            [100 * summaries[k]["success_ci95"][0] for k in labels],
            [100 * summaries[k]["success_ci95"][1] for k in labels],
        ]
    )
    ax.bar(
        range(len(labels)),
        rates,
        color="tab:blue",
        yerr=np.maximum(0.0, [rates - ci[0], ci[1] - rates]),
        capsize=4,
    )
    ax.set_xticks(range(len(labels)), [k.replace(" (", "\n(") for k in labels], fontsize=7)
    ax.set_ylabel("success rate [%] (95 % Wilson CI)")
    ax.set_ylim(0, 105)
    ax.set_title(f"{env_id}: success rate per policy")
    paths.append(_save(fig, out / "success_rate.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def policies_to_score(
    env_id: str,
    policies: list[str],
    allow_other_task: bool = False,
    named: dict | None = None,
    env_kwargs: dict | None = None,
) -> dict:
    """{label: predictor} of the sine law, ``policies`` (names, paths) and ``named``; refuses
    an unknown env id or policy, a path that is not an agent and an agent of another task
    (unless ``allow_other_task``), before any episode runs. The baselines are built for the env
    with ``env_kwargs`` (a tether of another stiffness: the damper is told its C)."""
    if env_id not in tether_env.ENV_IDS:
        raise ValueError(f"unknown env id {env_id!r}; valid ids: {list(tether_env.ENV_IDS)}")
    probe = gym.make(env_id, **(env_kwargs or {}))
    named = named or {}
    sine = [] if LABELS["sine"] in named else ["sine"]  # every report has the sine law, once
    names = [*sine, *[p for p in policies if p != "sine"]]
    pairs = [(n, *resolve_policy(n, env_id, probe, allow_other_task)) for n in names]
    pairs += [(label, label, predictor) for label, predictor in named.items()]
    probe.close()
    resolved, given = {}, {}
    for name, label, predictor in pairs:
        if label in resolved:  # one row per label: a second one would overwrite the first
            raise ValueError(
                f"policies {given[label]!r} and {name!r} would share the row label {label!r}; "
                "give each policy once"
            )
        resolved[label], given[label] = predictor, name
    return resolved


def evaluate(
    env_id: str,
    policies: list[str],
    episodes: int,
    seed: int,
    out: str | Path,
    verbose: int = 1,
    named: dict | None = None,
    allow_other_task: bool = False,
    env_kwargs: dict | None = None,
) -> dict:
    """Evaluate ``policies`` (names, paths) and ``named`` ({label: predictor}); write the report.
    ``allow_other_task``: score agents trained on another task or version too; ``env_kwargs``:
    the episodes' env arguments beyond the id's (``{"stiffness_m": C}`` for ``--stiffness``)."""
    if episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {episodes}")
    env_kwargs = dict(env_kwargs or {})
    resolved = policies_to_score(env_id, policies, allow_other_task, named, env_kwargs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)  # once every policy is known to load
    per_episode, summaries, traces = {}, {}, {}
    for label, predictor in resolved.items():
        eps, rec = run_episodes(env_id, predictor, episodes, seed, **env_kwargs)
        per_episode[label], summaries[label], traces[label] = eps, summarize(eps), rec
    agent_label = next((k for k in resolved if k not in LABELS.values()), None)
    table = results_table(env_id, summaries, seed, env_kwargs)
    (out / "results.md").write_text(table)
    plots = plot_all(out, env_id, summaries, traces, agent_label)
    result = {
        "env_id": env_id,
        "seed": seed,
        "episodes": episodes,
        "seed_range": [seed, seed + episodes - 1],
        **({"env_kwargs": env_kwargs} if env_kwargs else {}),
        "summaries": summaries,
        "per_episode": per_episode,
        "plots": [p.name for p in plots],
    }
    (out / "results.json").write_text(json.dumps(result, indent=1))
    if verbose:  # the report once: the tables, then where they went
        print(
            f"\n{table}\nwrote {out / 'results.md'}, {out / 'results.json'} and {len(plots)} plots"
        )
    return result


def report_run(
    run_dir: str | Path, episodes: int = 200, seed: int = HELD_OUT_SEED, verbose: int = 1
) -> dict:
    """Held-out report of a training run (final and best model) vs the three baselines."""
    import yaml

    run_dir = Path(run_dir)
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    final = load_agent(run_dir / "model.zip")
    named = {f"{agent_label(final)} (final model)": final}
    if (run_dir / "best_model.zip").is_file():
        best = load_agent(run_dir / "best_model.zip")
        named[f"{agent_label(best)} (EvalCallback best)"] = best
    return evaluate(
        config["env_id"],
        ["sine", "smooth", "damper"],
        episodes,
        seed,
        run_dir / "report",
        verbose,
        named,
    )


def parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m train.evaluate", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--env",
        default=tether_env.DEFAULT_ENV_ID,
        metavar="ID",
        choices=tether_env.ENV_IDS,
        help=f"env id, one of {list(tether_env.ENV_IDS)}",
    )
    p.add_argument(
        "--policy",
        action="append",
        default=None,
        metavar="NAME_OR_PATH",
        help=f"{' | '.join(BASELINES)} | a shipped algo name (ppo, sac, residual_ppo, ...) | "
        f"a run/agent directory or model.zip; repeat for several (None: {', '.join(BASELINES)}; "
        "sine is always in)",
    )
    p.add_argument(
        "--episodes", type=positive_int, default=200, help="held-out episodes per policy, >= 1"
    )
    p.add_argument(
        "--seed",
        type=nonnegative_int,
        default=HELD_OUT_SEED,
        help=f"first seed (episode i uses seed+i); keep it >= {HELD_OUT_SEED:_} (held-out range)",
    )
    p.add_argument(
        "--out", type=writable_dir, default="runs/eval", metavar="DIR", help="output directory"
    )
    p.add_argument(
        "--stiffness",
        type=positive_float,
        default=None,
        metavar="C",
        help="score on a tether of this C [m] instead of the task's (its spread kept; the "
        "baselines are told it): e.g. a stiffness curriculum's checkpoints on the tether they "
        "trained on",
    )
    p.add_argument(
        "--allow-other-task",
        action="store_true",
        help="score an agent on --env although it was trained on another task or version",
    )
    p.add_argument(
        "--paired",
        nargs=2,
        default=None,
        metavar=("A", "B"),
        help="two of the --policy values (or sine): write paired.json, the exact McNemar test "
        "of their successes on the same episodes",
    )
    p.add_argument(
        "--suite",
        action="store_true",
        help="one table for every registered task of the newest version: every baseline and "
        "shipped agent (--env and --policy not allowed)",
    )
    p.add_argument("-v", "--verbose", type=nonnegative_int, default=1, help="verbosity (0: quiet)")
    return p


def paired_labels(names: list[str], labels: list[str], paired: list[str]) -> tuple[str, str]:
    """The report rows of the ``--paired`` names; ``labels`` are the rows of ``["sine",
    *names]`` in that order."""
    rows = dict(zip(["sine", *[n for n in names if n != "sine"]], labels, strict=True))
    missing = [n for n in paired if n not in rows]
    if missing or paired[0] == paired[1]:
        raise ValueError(
            f"--paired {' '.join(paired)}: give two different --policy values; valid: {list(rows)}"
        )
    return rows[paired[0]], rows[paired[1]]


def argv_has(argv: list[str] | None, flag: str) -> bool:
    """Whether ``flag`` was given on the command line (``--flag value`` or ``--flag=value``)."""
    words = sys.argv[1:] if argv is None else argv
    return any(w == flag or w.startswith(flag + "=") for w in words)


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    if args.suite:
        given = [
            f
            for f, v in (
                ("--env", argv_has(argv, "--env")),
                ("--policy", args.policy),
                ("--paired", args.paired),
                ("--stiffness", args.stiffness),
            )
            if v
        ]
        if given:
            p.error(f"--suite scores every task and every policy: drop {' and '.join(given)}")
        from .baseline_table import baseline_table, suite_ids  # it imports this module

        quiet = max(0, args.verbose - 1)  # one table, not one report per task
        print(baseline_table(args.episodes, args.seed, args.out, quiet, suite_ids()))
        return 0
    names = args.policy or list(BASELINES)
    env_kwargs = {} if args.stiffness is None else {"stiffness_m": args.stiffness}
    with refusals(p):  # every policy loads and fits --env before any episode runs
        named = policies_to_score(args.env, names, args.allow_other_task, env_kwargs=env_kwargs)
        pair = paired_labels(names, list(named), args.paired) if args.paired else None
    result = evaluate(
        args.env, [], args.episodes, args.seed, args.out, args.verbose, named, env_kwargs=env_kwargs
    )
    if pair:
        from .aggregate import paired_comparison, portable_command

        words = portable_command(list(sys.argv[1:] if argv is None else argv))
        paired = {
            "command": shlex.join(["python", "-m", "train.evaluate", *words]),
            "seed_range": result["seed_range"],
            "episodes": args.episodes,
            "paired": paired_comparison(result["per_episode"], *pair),
        }
        (Path(args.out) / "paired.json").write_text(json.dumps(paired, indent=1))
        if args.verbose:
            c = paired["paired"]
            print(
                f"paired: {c['a']} {c['success_a']:.1%} vs {c['b']} {c['success_b']:.1%}; "
                f"only {c['only_a']} / {c['only_b']}, exact McNemar p = {c['p_value']:.2g}"
            )
    return 0
