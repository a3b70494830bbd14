"""Results over training seeds: per-seed held-out numbers, rliable aggregates, learning curves.

    python -m train.aggregate RUN_DIR [RUN_DIR ...] --out docs/figures/Deploy-v1

Reads each run's held-out report (``report/results.json``, written by ``python -m train``) and its
EvalCallback history (``evaluations.npz``); writes ``OUT/summary.md`` / ``summary.json`` (every
seed's result, mean +- std; from ``MIN_RUNS_FOR_IQM`` runs up the interquartile mean with
stratified-bootstrap 95 % CIs from rliable, below that mean, min and max, by the project's rule:
see ``MIN_RUNS_FOR_IQM``; the run directories relative to the repository, see
:func:`portable_paths`) and ``OUT/learning_curve.png`` (EvalCallback
success over runs against env steps, and against wall-clock where every run's
``evaluations.npz`` holds it, drawn with rliable's ``plot_sample_efficiency_curve``: IQM and
95 % CI from ``MIN_RUNS_FOR_IQM`` runs up, else mean and [min, max]; the held-out success of the
classical baselines as horizontal lines). ``--paired A B`` adds, for
each run, an exact McNemar test of two policies' per-episode successes on the report's shared
held-out seeds; A and B name a report row, a baseline (``sine``, ``smooth``, ``damper``) or the
agent (``final``, ``best``).
"""

from __future__ import annotations

import json
import os
import shlex
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from tether_env.cli import ArgumentParser, refusals, writable_dir
from tether_env.figures import agg_figure

from .evaluate import LABELS
from .tables import markdown_table

METRICS = ("success_rate", "return_mean", "slack_fraction_mean", "ripple_median")
BOOTSTRAP_REPS = 5000
# The bootstrap's own random state, so that a rerun over the same runs writes the same CIs (the
# records committed before 2026-12-21 were drawn unseeded: a rerun moves their CIs by ~0.1 %).
BOOTSTRAP_SEED = 0
# The project's rule: an IQM and its stratified-bootstrap CI only from 5 runs up; fewer runs
# report mean, min and max. It is a rule, not an identity: rliable's IQM is scipy's trim_mean
# with a 25 % cut, int(0.25 n) runs from each end, which removes none of 3 runs (the IQM is then
# the mean and the bootstrap CI [min, max]) but one from each end of 4 (the IQM of
# [0.1, 0.5, 0.6, 0.9] is 0.55, its mean 0.525).
MIN_RUNS_FOR_IQM = 5
REPO_ROOT = Path(__file__).resolve().parents[2]


def load_run(run_dir: str | Path, model: str = "final") -> dict:
    """The agent's (``model``: "final" or "best") and the baselines' held-out summaries of one
    run, and its EvalCallback curve."""
    run_dir = Path(run_dir)
    report = run_dir / "report" / "results.json"
    if not report.is_file():
        raise FileNotFoundError(f"{report} is missing (train without --no-report)")
    try:
        result = json.loads(report.read_text())
        result["env_id"], result["summaries"].items()
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise ValueError(f"{report}: not a held-out report of train.evaluate ({exc!r})") from None
    baselines = set(LABELS.values())
    tag = "(final model)" if model == "final" else "(EvalCallback best)"
    agent = [k for k in result["summaries"] if k not in baselines and k.endswith(tag)]
    if len(agent) != 1:
        raise ValueError(f"{report}: expected one {tag} row besides the baselines, got {agent}")
    curve = None
    evals = run_dir / "evaluations.npz"
    if evals.is_file():
        data = np.load(evals)
        if "successes" in data and len(data["timesteps"]):
            wall = data["wall_s"] if "wall_s" in data else None
            curve = (data["timesteps"], data["successes"].mean(axis=1), wall)
    return {
        "run": str(run_dir),
        "env_id": result["env_id"],
        "agent": result["summaries"][agent[0]],
        "baselines": {k: v for k, v in result["summaries"].items() if k in baselines},
        "per_episode": result.get("per_episode", {}),
        "curve": curve,
    }


def success_statistics(scores: np.ndarray) -> dict:
    """The success over runs: rliable's IQM and mean with CIs from ``MIN_RUNS_FOR_IQM`` runs up,
    else mean, min and max (with the reason)."""
    if scores.size >= MIN_RUNS_FOR_IQM:
        return {"method": "rliable", **interval_estimates(scores)}
    return {
        "method": "range",
        "mean": float(scores.mean()),
        "min": float(scores.min()),
        "max": float(scores.max()),
        "why": f"{scores.size} runs < {MIN_RUNS_FOR_IQM}: an IQM and its bootstrap CI are "
        f"reported from {MIN_RUNS_FOR_IQM} runs up",
    }


@contextmanager
def seeded_bootstrap():
    """numpy's global random state seeded with ``BOOTSTRAP_SEED`` for one of rliable's
    bootstraps, and the caller's state restored after it. rliable's ``random_state`` argument
    does not reach its resampling (``StratifiedBootstrap.update_indices`` draws from
    ``np.random.choice``, rliable 1.2), so the global state is what seeds it."""
    state = np.random.get_state()  # noqa: NPY002 (rliable draws from the legacy global)
    np.random.seed(BOOTSTRAP_SEED)  # noqa: NPY002
    try:
        yield
    finally:
        np.random.set_state(state)  # noqa: NPY002


def iqm_columns(scores: np.ndarray) -> np.ndarray:
    """The interquartile mean of each column of ``scores`` (runs, ...): rliable's
    ``aggregate_iqm``, scipy's ``trim_mean(., 0.25)`` (``int(0.25 n)`` runs cut from each end),
    for all columns at once. scipy's per-call overhead made the 5000-rep bootstrap of a 7-run,
    30-evaluation curve take 44 s; this takes a fraction of a second."""
    n = scores.shape[0]
    cut = int(0.25 * n)
    return np.sort(scores, axis=0)[cut : n - cut].mean(axis=0)


def interval_estimates(scores: np.ndarray) -> dict:
    """IQM and mean with stratified-bootstrap 95 % CIs over runs (rliable), scores (runs,)."""
    from rliable import library as rly

    def aggregates(x: np.ndarray) -> np.ndarray:
        return np.array([iqm_columns(x.reshape(-1))[()], x.mean()])

    with seeded_bootstrap():
        point, ci = rly.get_interval_estimates(
            {"agent": scores.reshape(-1, 1)}, aggregates, reps=BOOTSTRAP_REPS
        )
    return {
        "iqm": float(point["agent"][0]),
        "iqm_ci95": [float(ci["agent"][0, 0]), float(ci["agent"][1, 0])],
        "mean": float(point["agent"][1]),
        "mean_ci95": [float(ci["agent"][0, 1]), float(ci["agent"][1, 1])],
    }


def exact_mcnemar(a: np.ndarray, b: np.ndarray) -> dict:
    """Exact (binomial) McNemar test of paired successes ``a`` vs ``b`` (two-sided)."""
    from scipy.stats import binomtest

    a, b = np.asarray(a, bool), np.asarray(b, bool)
    only_a, only_b = int(np.sum(a & ~b)), int(np.sum(~a & b))
    n = only_a + only_b
    p = 1.0 if n == 0 else float(binomtest(only_a, n, 0.5).pvalue)
    return {"only_a": only_a, "only_b": only_b, "p_value": p, "n": int(a.size)}


AGENT_TAGS = {"final": "(final model)", "best": "(EvalCallback best)"}


def policy_label(labels: list[str], name: str) -> str:
    """The report row ``name`` means: a row label, a baseline name or ``final`` / ``best``."""
    if name in labels:
        return name
    if name in LABELS and LABELS[name] in labels:
        return LABELS[name]
    tagged = [k for k in labels if name in AGENT_TAGS and k.endswith(AGENT_TAGS[name])]
    if len(tagged) == 1:
        return tagged[0]
    raise ValueError(
        f"--paired: no report row {name!r}; valid: {[*LABELS, *AGENT_TAGS]} or one of {labels}"
    )


def paired_comparison(per_episode: dict[str, list[dict]], a: str, b: str) -> dict:
    """Exact McNemar test of policies ``a`` and ``b`` on one report's per-episode successes;
    the two rows must hold the same held-out seeds in the same order."""
    label_a, label_b = policy_label(list(per_episode), a), policy_label(list(per_episode), b)
    rows_a, rows_b = per_episode[label_a], per_episode[label_b]
    if [e["seed"] for e in rows_a] != [e["seed"] for e in rows_b]:
        raise ValueError(f"--paired: {label_a!r} and {label_b!r} ran on different seeds")
    success_a = np.array([e["is_success"] for e in rows_a], bool)
    success_b = np.array([e["is_success"] for e in rows_b], bool)
    return {
        "a": label_a,
        "b": label_b,
        "success_a": float(success_a.mean()),
        "success_b": float(success_b.mean()),
        **exact_mcnemar(success_a, success_b),
    }


def aggregate(
    run_dirs: list[str | Path],
    out: str | Path,
    model: str = "final",
    paired: tuple[str, str] | None = None,
) -> dict:
    """Write the seed summary and the learning-curve plot; returns the summary. ``paired``:
    two policies compared per run with :func:`paired_comparison`."""
    summary, runs = summarize_runs(run_dirs, model, paired)
    write_summary(out, summary, runs, run_dirs)
    return summary


def summarize_runs(
    run_dirs: list[str | Path], model: str = "final", paired: tuple[str, str] | None = None
) -> tuple[dict, list[dict]]:
    """(the seed summary, the loaded runs); every input is checked here, before anything is
    written (a run without its report, runs of two envs, a ``paired`` name that is no row)."""
    runs = [load_run(r, model) for r in run_dirs]
    envs = {r["env_id"] for r in runs}
    if len(envs) != 1:
        raise ValueError(f"runs of one env expected, got {sorted(envs)}")
    for r, path in zip(runs, portable_paths(run_dirs), strict=True):
        r["run"] = path
    per_seed = {m: np.array([r["agent"][m] for r in runs]) for m in METRICS}
    summary = {
        "env_id": envs.pop(),
        "model": model,
        "runs": [r["run"] for r in runs],
        "per_seed": {m: v.tolist() for m, v in per_seed.items()},
        "mean": {m: float(v.mean()) for m, v in per_seed.items()},
        "std": {m: float(v.std(ddof=1)) if len(v) > 1 else 0.0 for m, v in per_seed.items()},
        "success_over_runs": success_statistics(per_seed["success_rate"]),
        "baselines": {k: v["success_rate"] for k, v in runs[0]["baselines"].items()},
        "episodes": int(runs[0]["agent"]["episodes"]),
    }
    if paired:
        summary["paired"] = [
            {"run": r["run"], **paired_comparison(r["per_episode"], *paired)} for r in runs
        ]
    return summary, runs


def write_summary(
    out: str | Path, summary: dict, runs: list[dict], run_dirs: list[str | Path]
) -> None:
    """``OUT/summary.json``, ``OUT/summary.md``, ``OUT/seed_table.md`` and
    ``OUT/learning_curve.png``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    (out / "summary.md").write_text(markdown(summary))
    (out / "seed_table.md").write_text(seed_table(run_dirs))
    plot_curves(runs, out / "learning_curve.png")


TAXONOMY_CLASSES = ("slack_early", "slack_late", "termination", "length")
SEED_TABLE_HEADER = (
    "| training seed | success, final model [95 % CI] | EvalCallback best | failures: slack in "
    "steps 0-19 / slack later / other end / final length | length failures (tether: signed "
    "error m) | mean first action | train wall [min] |"
)


def _has_row(run_dir: Path, model: str) -> bool:
    """Whether the run's report holds the ``model`` ("final"/"best") row."""
    report = json.loads((run_dir / "report" / "results.json").read_text())
    return any(k.endswith(AGENT_TAGS[model]) for k in report["summaries"])


LISTED_ERRORS = 5  # more length failures on a tether than this are summarised


def length_errors(errors: list[float]) -> str:
    """A tether's signed final-length errors: listed, or as "N x, mean [min, max]" when many."""
    if len(errors) <= LISTED_ERRORS:
        return ", ".join(f"{e:+.1f}" for e in errors)
    return f"{len(errors)} x, {np.mean(errors):+.1f} [{min(errors):+.1f}, {max(errors):+.1f}]"


def seed_table(run_dirs: list[str | Path]) -> str:
    """Per training seed, from its held-out report and ``run.json``: the final and best models'
    success, the final model's failure taxonomy, its length failures' signed errors per tether,
    its mean first action and the training wall time (``seed_table.md``)."""
    rows = [SEED_TABLE_HEADER, "|" + "---|" * 7]
    for run_dir in map(Path, run_dirs):
        final = load_run(run_dir, "final")
        best = load_run(run_dir, "best") if _has_row(run_dir, "best") else None
        agent = final["agent"]  # a report without a field shows "-" there
        ci = agent.get("success_ci95")
        ci_text = f" [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]" if ci else ""
        counts = agent.get("failure_taxonomy", {}).get("counts")
        taxonomy = " / ".join(str(counts[c]) for c in TAXONOMY_CLASSES) if counts else "-"
        name = next((k for k in final["per_episode"] if k.endswith(AGENT_TAGS["final"])), None)
        errors: dict[int, list[float]] = {}
        for episode in final["per_episode"].get(name, []):
            if episode.get("failure") == "length":
                for j, off in enumerate(episode["length_out_of_tolerance"]):
                    if off:
                        errors.setdefault(j + 1, []).append(episode["length_error_m"][j])
        lengths = "; ".join(
            f"tether {j}: " + length_errors(errs) for j, errs in sorted(errors.items())
        )
        actions = agent.get("mean_first_actions")
        first = "(" + ", ".join(f"{a:+.3f}" for a in actions[0]) + ")" if actions else "-"
        meta = run_dir / "run.json"
        run = json.loads(meta.read_text()) if meta.is_file() else {}
        wall = f"{run['train_wall_s'] / 60:.1f}" if "train_wall_s" in run else "-"
        best_cell = f"{100 * best['agent']['success_rate']:.1f} %" if best else "-"
        rows.append(
            f"| {run.get('seed', run_dir.name)} | {100 * agent['success_rate']:.1f} %{ci_text} | "
            f"{best_cell} | {taxonomy} | {lengths or '-'} | {first} | {wall} |"
        )
    return "\n".join(rows) + "\n"


def portable_paths(run_dirs: list[str | Path]) -> list[str]:
    """The run directories as a summary stores them: relative to the repository where they lie in
    it, else relative to the common parent of those outside it (so a committed summary holds no
    machine's absolute paths)."""
    paths = [Path(r).resolve() for r in run_dirs]
    outside = [p for p in paths if not p.is_relative_to(REPO_ROOT)]
    parent = Path(os.path.commonpath([p.parent for p in outside])) if outside else REPO_ROOT
    return [
        p.relative_to(REPO_ROOT if p.is_relative_to(REPO_ROOT) else parent).as_posix()
        for p in paths
    ]


def portable_command(argv: list[str]) -> list[str]:
    """``argv`` with its absolute paths (``/a/b`` or ``--flag=/a/b``) as :func:`portable_paths`
    stores them, the other arguments as given: the command line a committed record stores
    (``command.txt``, ``paired.json``)."""
    spots = []
    for i, arg in enumerate(argv):
        flag, eq, value = arg.partition("=") if arg.startswith("-") else ("", "", arg)
        if value.startswith("/") and value != "/":
            spots.append((i, flag + eq, value))
    out = list(argv)
    for (i, prefix, _), path in zip(spots, portable_paths([v for *_, v in spots]), strict=True):
        out[i] = prefix + path
    return out


def portable_command_line(line: str) -> str:
    """A shell command line (a ``command.txt`` line) through :func:`portable_command`; a comment
    line, or one that does not split as shell words, as it is."""
    if line.lstrip().startswith("#"):
        return line
    try:
        words = shlex.split(line)
    except ValueError:
        return line
    return shlex.join(portable_command(words)) if words else line


def statistics_sentence(summary: dict) -> str:
    """The success over runs: IQM with its CI (rliable), or mean, min and max below 5 runs."""
    s = summary["success_over_runs"]
    spread = (
        f"Success over seeds: mean {100 * summary['mean']['success_rate']:.1f} ± "
        f"{100 * summary['std']['success_rate']:.1f} % (std)"
    )
    if s["method"] == "range":
        low, high = 100 * s["min"], 100 * s["max"]
        return f"{spread}, min {low:.1f} %, max {high:.1f} % (no IQM: {s['why']})."
    return (
        f"{spread}; IQM {100 * s['iqm']:.1f} % [{100 * s['iqm_ci95'][0]:.1f}, "
        f"{100 * s['iqm_ci95'][1]:.1f}] (95 % stratified bootstrap, rliable, "
        f"{BOOTSTRAP_REPS} reps)."
    )


def markdown(summary: dict) -> str:
    rows = [
        [Path(run).name, f"{100 * sr:.1f} %", f"{ret:.1f}", f"{slack:.4f}", f"{rip:.3f}"]
        for run, sr, ret, slack, rip in zip(
            summary["runs"], *(summary["per_seed"][m] for m in METRICS), strict=True
        )
    ]
    base = ", ".join(f"{k} {100 * v:.1f} %" for k, v in summary["baselines"].items())
    return "\n".join(
        [
            f"{summary['env_id']}, {summary['model']} model: {len(rows)} training seeds, "
            f"{summary['episodes']} held-out episodes each. Baselines on the same episodes: "
            f"{base}.",
            "",
            markdown_table(["run", "success", "return", "slack fraction", "median ripple"], rows),
            "",
            statistics_sentence(summary),
            "",
            *paired_lines(summary.get("paired", [])),
        ]
    )


def paired_lines(tests: list[dict]) -> list[str]:
    """One sentence per run's exact McNemar test (empty without ``--paired``)."""
    return [
        f"{Path(t['run']).name}: {t['a']} {100 * t['success_a']:.1f} % vs {t['b']} "
        f"{100 * t['success_b']:.1f} % on {t['n']} paired episodes; discordant: {t['only_a']} "
        f"only {t['a']}, {t['only_b']} only {t['b']}; exact McNemar p = {t['p_value']:.3g}.\n"
        for t in tests
    ]


def curve_estimates(success: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
    """Per evaluation (columns of ``success``, (runs, evaluations)): the point estimate, its
    interval (2, evaluations) and their name; rliable's IQM and 95 % stratified-bootstrap CI
    from ``MIN_RUNS_FOR_IQM`` runs up, else the mean and [min, max]."""
    if success.shape[0] < MIN_RUNS_FOR_IQM:
        return success.mean(axis=0), np.stack([success.min(axis=0), success.max(axis=0)]), "mean"
    from rliable import library as rly

    def iqm(scores: np.ndarray) -> np.ndarray:  # scores (runs, 1 task, evaluations)
        return iqm_columns(scores[:, 0, :])

    with seeded_bootstrap():
        point, ci = rly.get_interval_estimates(
            {"agent": success[:, None, :]}, iqm, reps=BOOTSTRAP_REPS
        )
    return point["agent"], ci["agent"], "IQM"


def plot_curves(runs: list[dict], path: Path) -> None:
    """EvalCallback success over runs against env steps (and wall-clock, where every run holds
    it), with rliable's ``plot_sample_efficiency_curve``, the baselines as horizontal lines."""
    plot_groups({"": runs}, path)


def group_curve(runs: list[dict]) -> tuple | None:
    """One group's curve over its runs, at the evaluations every run holds: (env steps, point
    estimate [%], interval [%] (2, evaluations), the estimate's name, mean wall-clock [s] per
    evaluation or None where a run lacks it); None where no run has a curve."""
    curves = [r["curve"] for r in runs if r["curve"] is not None]
    steps = sorted(set.intersection(*(set(c[0].tolist()) for c in curves))) if curves else []
    if not steps:
        return None
    cols = [[c[0].tolist().index(t) for t in steps] for c in curves]
    success = 100 * np.array([c[1][k] for c, k in zip(curves, cols, strict=True)])
    point, interval, name = curve_estimates(success)
    wall = None
    if all(len(c) > 2 and c[2] is not None for c in curves):
        wall = np.array([c[2][k] for c, k in zip(curves, cols, strict=True)]).mean(axis=0)
    return np.array(steps), point, interval, f"{name} of {len(curves)} runs", wall


def plot_groups(groups: dict[str, list[dict]], path: Path) -> None:
    """Each group's EvalCallback success over its runs (:func:`group_curve`, drawn with rliable's
    ``plot_sample_efficiency_curve``) against env steps, and against wall-clock where every group
    holds it; the first run's baselines (held-out success) as horizontal lines."""
    from rliable import plot_utils

    curves = {name: group_curve(runs) for name, runs in groups.items()}
    curves = {name: c for name, c in curves.items() if c is not None}
    walls = bool(curves) and all(c[4] is not None for c in curves.values())
    fig = agg_figure((11.5 if walls else 6.4, 3.8))
    axes = fig.subplots(1, 2 if walls else 1, squeeze=False)[0]
    colours = ["C0", "C1", "C2", "C3", "C4", "C5"]
    for k, (name, (steps, point, interval, estimate, wall)) in enumerate(curves.items()):
        bars = " (95 % CI)" if estimate.startswith("IQM") else " [min, max]"
        label = f"{name}: {estimate}{bars}" if name else estimate + bars
        xs = [(steps, "env steps")]
        if walls:
            xs.append((wall / 60.0, "wall-clock [min] (mean over runs)"))
        for ax, (x, xlabel) in zip(axes, xs, strict=False):
            plot_utils.plot_sample_efficiency_curve(
                x,
                {label: point},
                {label: interval},
                algorithms=[label],
                colors={label: colours[k % len(colours)]},
                xlabel=xlabel,
                ylabel="EvalCallback success [%]",
                ax=ax,
                labelsize="small",
                ticklabelsize="small",
            )
    first = next(iter(groups.values()))[0]
    for ax in axes:
        styles = iter(["--", ":", "-."])
        for label, s in first["baselines"].items():
            ax.axhline(100 * s["success_rate"], color="k", ls=next(styles), lw=0.8, label=label)
        ax.set_ylim(-2, 102)
        ax.legend(fontsize=6, loc="lower right")
    axes[0].set_title(first["env_id"], fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m train.aggregate", description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", help="run directories (one env)")
    p.add_argument("--out", type=writable_dir, required=True, help="output directory")
    p.add_argument("--model", choices=tuple(AGENT_TAGS), default="final", help="which model")
    p.add_argument(
        "--paired",
        nargs=2,
        metavar=("A", "B"),
        default=None,
        help="exact McNemar test of policies A and B per run (a report row, sine, smooth, "
        "damper, final or best)",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    with refusals(p):  # every run is read and checked before anything is written
        summary, runs = summarize_runs(args.runs, args.model, args.paired)
    write_summary(args.out, summary, runs, args.runs)
    print(markdown(summary))
    return 0
