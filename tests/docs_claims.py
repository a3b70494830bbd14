"""The docs' text and the shipped data, read and formatted as the docs state them (for
``tests/test_docs.py`` and ``tests/test_docs_results.py``).

The data: ``docs/figures/<Env>/summary.json`` (``python -m train.aggregate``: the main job's
distribution over training seeds and the baselines on the same held-out episodes),
``docs/figures/Deploy-v2/seed_table.md`` (its per-seed failure taxonomy),
``docs/figures/<Env>/baselines.json`` (the baselines of the tasks without a trained agent),
``agents/pretrained/*/*/results.json`` (each shipped agent's held-out scores) and
``train/hyperparams/*.yml``. Nothing here holds a copy of a number.
"""

from __future__ import annotations

import ast
import json
import re
from functools import cache
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

from tether_env import DEFAULT_ENV_ID
from tether_env.envs.tasks import RewardWeights
from tether_env.evaluation import wilson_interval
from train.running.envs import start_share as train_start_share

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "docs" / "figures"
HYPERPARAMS = ROOT / "train" / "hyperparams"
MAIN_ENV = "Deploy-v2"
README = (ROOT / "README.md").read_text()
DOCS = {path.name: path.read_text() for path in sorted((ROOT / "docs").glob("*.md"))}
TEXTS = {"README.md": README, **DOCS}
NUMBER = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"
# the baselines' labels in summaries and reports, by the names the docs' tables use
BASELINES = {
    "sine": "open-loop sine law",
    "smooth": "smooth open loop (1 - cos)",
    "damper": "shaping + damper",
}
# the columns of seed_table.md's failure cell, in order (train.evaluate's taxonomy classes)
FAILURE_CLASSES = ("slack_early", "slack_late", "termination", "length")
# the success target of the main job (issue 17) and its worst-seed floor
TARGET, WORST_SEED_FLOOR = 0.95, 0.85


# --- reading the text -------------------------------------------------------------------------


def section(text: str, heading: str) -> str:
    """The text from ``heading`` to the next heading of the same or a higher level."""
    level = heading.split(" ")[0]
    start = text.index(heading)
    body = start + len(heading)
    depth = len(level) if set(level) == {"#"} else 6  # a bold run-in heading ends at any heading
    ends = [m.start() for m in re.finditer(rf"^#{{1,{depth}}} ", text[body:], re.M)]
    return text[start : body + ends[0]] if ends else text[start:]


def flat(text: str) -> str:
    return " ".join(text.split())


def version_bullets(text: str, pattern: str) -> dict[int, str]:
    """Bullets (``pattern`` with the version as its group) up to the next bullet, by version."""
    starts = [(int(m.group(1)), m.start()) for m in re.finditer(pattern, text, re.M)]
    ends = [s for _, s in starts[1:]] + [len(text)]
    return {v: text[s:e] for (v, s), e in zip(starts, ends, strict=True)}


def quoted_weights(text: str) -> dict[str, float]:
    """``w_NAME = VALUE`` quotes of RewardWeights fields."""
    fields = set(RewardWeights.__dataclass_fields__)
    return {
        name: float(value)
        for name, value in re.findall(rf"\bw_(\w+) = ({NUMBER})", text)
        if name in fields
    }


def cells(line: str) -> list[str]:
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def markdown_tables(text: str) -> list[list[dict[str, str]]]:
    """Every Markdown table of ``text``: its rows as {header: cell}."""
    lines, tables, i = text.splitlines(), [], 0
    while i < len(lines) - 1:
        if lines[i].startswith("|") and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", lines[i + 1]):
            header, rows, i = cells(lines[i]), [], i + 2
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(dict(zip(header, cells(lines[i]), strict=True)))
                i += 1
            tables.append(rows)
        else:
            i += 1
    return tables


def table_with(text: str, column: str) -> list[dict[str, str]]:
    """The one table of ``text`` with a column named ``column``."""
    (table,) = [t for t in markdown_tables(text) if t and column in t[0]]
    return table


def first_table(text: str, after: str) -> list[dict[str, str]]:
    """The first table of ``text`` after the marker ``after``."""
    return markdown_tables(text[text.index(after) :])[0]


def bare(cell: str) -> str:
    return cell.replace("**", "").replace("`", "").strip()


# --- formatting numbers as the docs do --------------------------------------------------------


def pct(x: float, digits: int = 1) -> str:
    return f"{100 * x:.{digits}f} %"


def ci(low: float, high: float) -> str:
    return f"[{100 * low:.1f}, {100 * high:.1f}]"


def sci(x: float) -> str:
    """1.19e-07 -> "1.2e-7"; 1e6 -> "1e6" (the docs' short exponents)."""
    mantissa, exponent = f"{x:.1e}".split("e")
    mantissa = (
        mantissa.removesuffix(".0") if float(mantissa) == round(float(mantissa)) else mantissa
    )
    return f"{mantissa}e{int(exponent)}"


def p_value(p: float) -> str:
    """A p-value as the docs state it: "2e-3" below 0.01 (:func:`sci`), "0.062" or "1" above."""
    return sci(p) if p < 0.01 else f"{p:.2g}"


def listing(items: list) -> str:
    """[1, 2, 3] -> "1, 2 and 3"."""
    items = [str(i) for i in items]
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} and {items[-1]}"


# --- the data ---------------------------------------------------------------------------------


@cache
def table_lines(path: Path) -> str:
    """The Markdown table rows of a committed file (its lines starting with ``|``), joined."""
    return "\n".join(line for line in path.read_text().splitlines() if line.startswith("|"))


def load_json(path: Path) -> dict:
    return json.loads(path.read_text())


def summary(short: str) -> dict:
    return load_json(FIGURES / short / "summary.json")


def shipped(short: str, algo: str) -> dict:
    return load_json(ROOT / "agents" / "pretrained" / short / algo / "results.json")


def shipped_agents(short: str) -> dict[str, dict]:
    """The held-out summary of every agent shipped for ``short``, by algo."""
    base = ROOT / "agents" / "pretrained" / short
    paths = sorted(base.glob("*/results.json")) if base.is_dir() else []
    return {p.parent.name: load_json(p)["summary"] for p in paths}


def baseline_success(short: str) -> tuple[dict[str, float], int]:
    """The baselines' held-out success by name, and the episodes: from the task's seed summary,
    or, for a task without a trained agent, from its baselines report."""
    if (FIGURES / short / "summary.json").is_file():
        s = summary(short)
        return {k: s["baselines"][label] for k, label in BASELINES.items()}, s["episodes"]
    report = load_json(FIGURES / short / "baselines.json")
    rows = report["summaries"]
    return {k: rows[label]["success_rate"] for k, label in BASELINES.items()}, report["episodes"]


def ppo_entry(env_id: str, file: str = "ppo.yml") -> dict:
    """A YAML entry of ``train/hyperparams`` merged over its ``default`` (the file, read here)."""
    table = yaml.safe_load((HYPERPARAMS / file).read_text())
    return {**table.get("default", {}), **table[env_id]}


@cache
def seed_table(directory: Path = FIGURES / MAIN_ENV) -> list[dict]:
    """``directory``'s ``seed_table.md`` (the main job's by default) parsed: per training seed
    its failure counts by class, its length failures by tether (signed errors, m), its mean
    first action and its training wall time."""
    text = (directory / "seed_table.md").read_text()
    (table,) = markdown_tables(text)

    def column(row: dict, prefix: str) -> str:
        (key,) = [k for k in row if k.startswith(prefix)]
        return row[key]

    rows = []
    for row in table:
        counts = [int(x) for x in column(row, "failures:").split("/")]
        errors = {}
        for part in column(row, "length failures").split(";"):
            if ":" in part:
                tether, values = part.split(":")
                errors[int(tether.split()[-1])] = [float(v) for v in values.split(",")]
        rows.append(
            {
                "seed": int(row["training seed"]),
                "failures": dict(zip(FAILURE_CLASSES, counts, strict=True)),
                "length_errors": errors,
                "first_action": [
                    float(a) for a in column(row, "mean first").strip("()").split(",")
                ],
                "wall_min": float(column(row, "train wall")),
            }
        )
    footer = re.search(r"taxonomy totals[^{]*(\{.*?\})", text)  # the issue-17 table's footer
    if footer:
        totals = ast.literal_eval(footer.group(1))
        assert totals == {c: sum(r["failures"][c] for r in rows) for c in FAILURE_CLASSES}
    return rows


def seed_of(run: str) -> int:
    return int(Path(run).name.removeprefix("s"))


@cache
def main_job(directory: Path = FIGURES / MAIN_ENV) -> dict[str, str]:
    """Every fact the docs state about a job's distribution over training seeds, formatted as
    they state it, from ``directory``'s ``summary.json`` and ``seed_table.md``: the main job's by
    default, a former main job's (``docs/figures/Deploy-v2/issue17``) where given."""
    s, rows = load_json(directory / "summary.json"), seed_table(directory)
    success = np.array(s["per_seed"]["success_rate"])
    seeds = [seed_of(r) for r in s["runs"]]
    assert sorted(seeds) == sorted(r["seed"] for r in rows)  # one table, one summary
    n, episodes = len(success), s["episodes"]
    base = {k: s["baselines"][label] for k, label in BASELINES.items()}
    count = {c: sum(r["failures"][c] for r in rows) for c in FAILURE_CLASSES}
    errors = [abs(e) for r in rows for es in r["length_errors"].values() for e in es]
    with_length = [r for r in rows if r["failures"]["length"]]
    tethers = sorted({t for r in with_length for t in r["length_errors"]})
    top = max(rows, key=lambda r: r["failures"]["length"])
    per_tether = [(t, len(e)) for t, e in sorted(top["length_errors"].items())]
    where = [f"tether {per_tether[0][0]} is off in {per_tether[0][1]}"]
    where += [f"tether {t} in {k}" for t, k in per_tether[1:]]
    p = [t["p_value"] for t in s["paired"]]
    first = [a for r in rows for a in r["first_action"]]
    walls = [r["wall_min"] for r in rows]
    reach = int(np.sum(success >= TARGET))
    tether_word = "tethers" if len(tethers) > 1 else "tether"
    return {
        **seed_facts(directory / "summary.json"),  # n, median, worst, best, iqm, returns, ripple
        "episodes": str(episodes),
        "mean": pct(success.mean()),
        "mean_std": f"{100 * success.mean():.1f} ± {100 * s['std']['success_rate']:.1f} %",
        "reach": f"{reach} of {n}",
        "target_verdict": "met" if reach >= n - 1 else "missed",
        "floor_verdict": "met" if success.min() >= WORST_SEED_FLOOR else "missed",
        "worst_seed": str(seeds[int(success.argmin())]),
        "best_seed": str(seeds[int(success.argmax())]),
        **{f"{k}": pct(v) for k, v in base.items()},
        **{f"{k}_round": pct(v, 0) for k, v in base.items()},
        "margin": f"{100 * (success.min() - base['smooth']):.0f}-"
        f"{100 * (success.max() - base['smooth']):.0f} points",
        "failures": str(sum(count.values())),
        **{c: str(k) for c, k in count.items()},
        "length_range": f"{min(errors):.0f}-{max(errors):.0f} m",
        "length_seeds": f"on {len(with_length)} seeds and {tether_word} {listing(tethers)}",
        "length_of_n": f"on {len(with_length)} of the {n} seeds ({tether_word} {listing(tethers)}",
        "length_top": f"{top['failures']['length']} of them on seed {top['seed']}, "
        f"where {' and '.join(where)}",
        "length_top_short": f"{top['failures']['length']} of the {count['length']} such episodes "
        f"on seed {top['seed']}",
        "wall": f"{min(walls):.1f}-{max(walls):.1f} min",
        "p_range": f"{p_value(min(p))} to {p_value(max(p))}",
        "p_max": max(p),
        "first_actions": f"{min(first):+.2f} to {max(first):+.2f}",
        "early_share": pct(count["slack_early"] / (n * episodes)),
        "all_lose": all(t["success_a"] < t["success_b"] for t in s["paired"]),
    }


@cache
def start_share() -> dict[str, float]:
    """The share of start states in a rollout under ppo.yml's Deploy-v2 entry: a start is one
    sample per episode, 1/steps of a cut sub-env's samples and 1/(mean episode length) of a
    whole episode's (``train.running.envs.TruncatedStarts``)."""
    entry = ppo_entry(DEFAULT_ENV_ID)
    cut = entry["truncated_starts"]
    share = round(cut["share"] * entry["n_envs"]) / entry["n_envs"]
    task = gym.make(DEFAULT_ENV_ID).unwrapped.task
    orbits = np.mean(task.duration_orbits_range) + task.settle_orbits
    episode = orbits * 360.0 / task.control_interval_deg
    return {
        "share": share,
        "steps": cut["steps"],
        "episode": episode,
        "with_cut": train_start_share(share, cut["steps"], episode),
        "without": 1.0 / episode,
    }


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def main_job_sentences():
    for name, text in TEXTS.items():
        for sentence in re.split(r"(?<=[.;])\s+|\n(?=\S*#)", text):
            if re.search(r"main job", flat(sentence), re.I) and "former" not in sentence:
                yield name, flat(sentence)


def success_cell(cell: str) -> tuple[str, str | None]:
    """("94.0 %", "[89.8, 96.5]") of a table's success cell; the interval may be absent."""
    m = re.match(r"(\d+\.\d %)(?: (\[[\d.]+, [\d.]+\]))?", bare(cell))
    assert m, cell
    return m.group(1), m.group(2)


def policy_of(cell: str) -> str:
    """The baseline name or the shipped algo a table's policy cell names."""
    text = bare(cell)
    for name, label in BASELINES.items():
        if text.startswith(label.split(" (")[0]):
            return name
    return text.split(" ")[0]


def row_data(short: str, row: dict) -> tuple[float, int, dict | None] | None:
    """(success, episodes, held-out summary or None) of the policy a table row names, from the
    shipped data; None for a row the data do not hold (a distribution, a v0 baseline)."""
    policy, agents = policy_of(row["policy"]), shipped_agents(short)
    records = [shipped(short, algo) for algo in agents]
    same = {"sine": "sine_law", "damper": "damper"}
    if policy in BASELINES and (FIGURES / short / "summary.json").is_file():
        base, episodes = baseline_success(short)
        # a shipped agent's record holds the baselines' returns only on its own episodes
        record = next(
            (
                r[same[policy]]
                for r in records
                if same.get(policy) in r and r[same[policy]]["episodes"] == episodes
            ),
            None,
        )
        return base[policy], episodes, record
    if policy == "sine" and records:
        record = records[0]["sine_law"]
        return record["success_rate"], record["episodes"], record
    if policy in agents and "not shipped" not in row["policy"]:
        return agents[policy]["success_rate"], agents[policy]["episodes"], agents[policy]
    if "not shipped" in row["policy"]:
        s = summary(short)
        (success,) = s["per_seed"]["success_rate"]
        (ret,) = s["per_seed"]["return_mean"]
        (ripple,) = s["per_seed"]["ripple_median"]
        return success, s["episodes"], {"return_mean": ret, "ripple_median": ripple}
    return None


def task_claims(env_id: str) -> list[str]:
    """What a task asks, as the README's task table states it, from the env's own task."""
    task = gym.make(env_id).unwrapped.task
    low, high = task.spin_rate_range
    (li,) = set(task.initial_lengths_m)
    if task.manoeuvre == "reconfigure":
        t_low, t_high = task.target_lengths_range_m
        return [
            f"{li:.0f} m -> a triangle drawn per reset, sides in [{t_low:.0f}, {t_high:.0f}] m",
            f"spin U[{low:g}, {high:g}]",
            f"C = {sci(task.stiffness_m)} m",
            f"a control every {task.control_interval_deg:g} deg",
            f"end within {100 * task.success_length_tolerance:g} %",
        ]
    if task.manoeuvre == "station_keep":
        e_low, e_high = task.eccentricity_range
        return [
            f"hold {li:.0f} m for {task.duration_orbits_range[0]:g} orbits",
            f"spin U[{low:g}, {high:g}]",
            f"e U({e_low:g}, {e_high:g})",
            f"C = {sci(task.stiffness_m)} m",
            f"a control every {task.control_interval_deg:g} deg",
            f"end within {task.success_length_tolerance * li:.0f} m",
        ]
    (lf,) = set(task.final_lengths_m)
    return [
        f"{li:.0f} -> {lf:.0f} m",
        f"spin U[{low:g}, {high:g}]",
        f"C = {sci(task.stiffness_m)} m",
        f"a control every {task.control_interval_deg:g} deg",
        f"end within {task.success_length_tolerance * lf:.0f} m",
    ]


# --- a seed summary and a table row, as the docs' tables state them ---------------------------


def check_row(row: dict, success: float, episodes: int, where: str, summary_row=None) -> int:
    """The success cell of ``row`` against ``success`` over ``episodes`` (Wilson 95 % CI), and
    its return and ripple cells against ``summary_row`` where given; returns the cells checked."""
    (success_key,) = [k for k in row if k.startswith("success")]
    value, interval = success_cell(row[success_key])
    assert value == pct(success), (where, row)
    if interval is not None:
        k = round(success * episodes)
        assert interval == ci(*wilson_interval(k, episodes)), (where, row)
    checked = 1
    if summary_row is not None:
        for key, field, digits in (
            ("return", "return_mean", 1),
            ("median ripple", "ripple_median", 3),
        ):
            column = [c for c in row if c.startswith(key)]
            if column and re.fullmatch(NUMBER, row[column[0]].split(" ±")[0]):
                assert row[column[0]].split(" ±")[0] == f"{summary_row[field]:.{digits}f}", (
                    where,
                    row,
                )
                checked += 1
    return checked


def seed_facts(path) -> dict[str, str]:
    """A seed summary's distribution as the docs' tables state it."""
    s = load_json(path)
    success = np.array(s["per_seed"]["success_rate"])
    rel = s["success_over_runs"]
    returns, ripple = s["per_seed"]["return_mean"], s["per_seed"]["ripple_median"]
    return {
        "n": str(len(success)),
        "median": pct(np.median(success)),
        "worst": pct(success.min()),
        "best": pct(success.max()),
        "iqm": f"{pct(rel['iqm'])} {ci(*rel['iqm_ci95'])}",
        "returns": f"{min(returns):.1f} to {max(returns):.1f}",
        "ripple": f"{min(ripple):.3f}-{max(ripple):.3f}",
    }
