"""The docs say what the code and the shipped data say: every number, default, module and scheme
that the README and the docs pages quote is computed here from the code, the YAML configs or the
shipped data, and compared with the text where it now lives.

The data: ``docs/figures/<Env>/summary.json`` (``python -m train.aggregate``: the main job's
distribution over training seeds and the baselines on the same held-out episodes),
``docs/figures/Deploy-v2/seed_table.md`` (its per-seed failure taxonomy),
``docs/figures/<Env>/baselines.json`` (the baselines of the tasks without a trained agent),
``agents/pretrained/*/*/results.json`` (each shipped agent's held-out scores) and
``train/hyperparams/*.yml``. Replacing a data file and the prose that quotes it is one change;
the tests hold no copy of a number.
"""

from __future__ import annotations

import ast
import importlib.util
import json
import math
import re
from functools import cache
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import tether_env
from tether_env import DEFAULT_ENV_ID
from tether_env.envs import TaskConfig, TetherFormationEnv
from tether_env.envs.tasks import NEWEST_VERSION, RewardWeights, v2
from tether_env.evaluation import wilson_interval

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "docs" / "figures"
HYPERPARAMS = ROOT / "train" / "hyperparams"
MAIN_ENV = "Deploy-v2"
README = (ROOT / "README.md").read_text()
DOCS = {path.name: path.read_text() for path in sorted((ROOT / "docs").glob("*.md"))}
TEXTS = {"README.md": README, **DOCS}
ENV_DOC = TetherFormationEnv.__doc__
NUMBER = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"
# modules from outside this repository that the docs may run
EXTERNAL_MODULES = {"pip", "pytest", "venv", "rl_zoo3"}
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


def listing(items: list) -> str:
    """[1, 2, 3] -> "1, 2 and 3"."""
    items = [str(i) for i in items]
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} and {items[-1]}"


# --- the data ---------------------------------------------------------------------------------


@cache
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
def seed_table() -> list[dict]:
    """``seed_table.md`` parsed: per training seed its failure counts by class, its length
    failures by tether (signed errors, m), its mean first action and its training wall time."""
    text = (FIGURES / MAIN_ENV / "seed_table.md").read_text()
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
    totals = ast.literal_eval(re.search(r"taxonomy totals[^{]*(\{.*?\})", text).group(1))
    assert totals == {c: sum(r["failures"][c] for r in rows) for c in FAILURE_CLASSES}
    return rows


def seed_of(run: str) -> int:
    return int(Path(run).name.removeprefix("s"))


@cache
def main_job() -> dict[str, str]:
    """Every fact the docs state about the main job's distribution, formatted as they state it,
    from ``summary.json`` and ``seed_table.md``."""
    s, rows = summary(MAIN_ENV), seed_table()
    success = np.array(s["per_seed"]["success_rate"])
    seeds = [seed_of(r) for r in s["runs"]]
    assert sorted(seeds) == sorted(r["seed"] for r in rows)  # one table, one summary
    n, episodes = len(success), s["episodes"]
    base, _ = baseline_success(MAIN_ENV)
    returns, ripple = s["per_seed"]["return_mean"], s["per_seed"]["ripple_median"]
    rel = s["success_over_runs"]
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
    return {
        "n": str(n),
        "episodes": str(episodes),
        "median": pct(np.median(success)),
        "worst": pct(success.min()),
        "best": pct(success.max()),
        "mean": pct(success.mean()),
        "mean_std": f"{100 * success.mean():.1f} ± {100 * s['std']['success_rate']:.1f} %",
        "iqm": f"{pct(rel['iqm'])} {ci(*rel['iqm_ci95'])}",
        "reach": f"{reach} of {n}",
        "target_verdict": "met" if reach >= n - 1 else "missed",
        "floor_verdict": "met" if success.min() >= WORST_SEED_FLOOR else "missed",
        "worst_seed": str(seeds[int(success.argmin())]),
        "best_seed": str(seeds[int(success.argmax())]),
        "returns": f"{min(returns):.1f} to {max(returns):.1f}",
        "ripple": f"{min(ripple):.3f}-{max(ripple):.3f}",
        **{f"{k}": pct(v) for k, v in base.items()},
        **{f"{k}_round": pct(v, 0) for k, v in base.items()},
        "margin": f"{100 * (success.min() - base['smooth']):.0f}-"
        f"{100 * (success.max() - base['smooth']):.0f} points",
        "failures": str(sum(count.values())),
        **{c: str(k) for c, k in count.items()},
        "length_range": f"{min(errors):.0f}-{max(errors):.0f} m",
        "length_seeds": f"on {len(with_length)} seeds and tethers {listing(tethers)}",
        "length_of_n": f"on {len(with_length)} of the {n} seeds (tethers {listing(tethers)}",
        "length_top": f"{top['failures']['length']} of them on seed {top['seed']}, "
        f"where {' and '.join(where)}",
        "length_top_short": f"{top['failures']['length']} of the {count['length']} such episodes "
        f"on seed {top['seed']}",
        "wall": f"{min(walls):.1f}-{max(walls):.1f} min",
        "p_range": f"{sci(min(p))} to {sci(max(p))}",
        "p_max": max(p),
        "first_actions": f"{min(first):+.2f} to {max(first):+.2f}",
        "early_share": pct(count["slack_early"] / (n * episodes)),
        "all_lose": all(t["success_a"] < t["success_b"] for t in s["paired"]),
    }


@cache
def start_share() -> dict[str, float]:
    """The share of start states in a rollout under ppo.yml's Deploy-v2 entry: a start is one
    sample per episode, 1/steps of a cut sub-env's samples and 1/(mean episode length) of a
    whole episode's (``train.envs.TruncatedStarts``)."""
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
        "with_cut": share / cut["steps"] + (1.0 - share) / episode,
        "without": 1.0 / episode,
    }


# --- the tests --------------------------------------------------------------------------------


def test_the_weights_the_tasks_page_quotes_are_the_task_modules():
    bullets = version_bullets(section(DOCS["tasks.md"], "**Task versions.**"), r"^\* \*\*v(\d)\b")
    assert set(bullets) >= {1, 2}
    for version, text in bullets.items():
        quotes = quoted_weights(text)
        assert len(quotes) >= 3, (version, text[:80])  # the bullet quotes its weights
        weights = RewardWeights.for_version(version)
        for name, value in quotes.items():
            assert getattr(weights, name) == value, (version, name, value)


def test_the_defaults_and_version_history_of_the_env_docstring_are_the_task_modules():
    fields = set(RewardWeights.__dataclass_fields__)
    lists = re.findall(
        r"Defaults\s+\(``RewardWeights.for_version\((\d)\)``\):(.*?)\.\s", ENV_DOC, re.S
    )
    assert {int(v) for v, _ in lists} >= {1, 2}
    for version, text in lists:
        weights = RewardWeights.for_version(int(version))
        pairs = re.findall(rf"\b(\w+) ({NUMBER})\b", text)
        checked = [(name, float(value)) for name, value in pairs if name in fields]
        assert len(checked) >= 8, (version, text)
        for name, value in checked:
            assert getattr(weights, name) == value, (version, name, value)
    history = version_bullets(section(ENV_DOC, "## Version History"), r"^\s*\* v(\d):")
    assert set(history) == {0, 1, 2}
    for version, text in history.items():
        weights = RewardWeights.for_version(version)
        for name in fields:
            for value in re.findall(rf"\b{name} ({NUMBER})\b", " ".join(text.split())):
                assert getattr(weights, name) == float(value), (version, name, value)
    # the v2 bullet says what the first slack costs against the success it rules out
    assert f"first_slack {v2.DEFAULT_WEIGHTS['first_slack']:g}" in " ".join(history[2].split())
    assert f"success {v2.DEFAULT_WEIGHTS['success']:g}" in " ".join(history[2].split())


def test_every_module_and_script_the_docs_run_exists():
    modules, scripts = set(), set()
    for text in TEXTS.values():
        modules |= set(re.findall(r"python3? -m ([\w.]+)", text))
        scripts |= set(re.findall(r"python3? ((?:benchmarks|scripts|docs)/[\w/]+\.py)", text))
    assert {"train", "train.evaluate", "train.sweep", "train.rllib"} <= modules
    assert "docs/render_deploy.py" in scripts  # the README's picture is regenerated by it
    for module in sorted(m for m in modules if m.split(".")[0] not in EXTERNAL_MODULES):
        top = module.split(".")[0]
        assert (ROOT / top).exists(), module
        assert importlib.util.find_spec(module) is not None, f"python -m {module}: no such module"
    for script in sorted(scripts):
        assert (ROOT / script).is_file(), script


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_every_relative_link_and_figure_path_of_the_docs_exists():
    checked = 0
    for name, text in TEXTS.items():
        here = ROOT if name == "README.md" else ROOT / "docs"
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+://", target):
                continue
            path, _, anchor = target.partition("#")
            page = (here / path) if path else here / name
            assert page.exists(), f"{name}: link to {target}, no such file"
            if anchor:
                headings = re.findall(r"^#+ (.*)$", page.read_text(), re.M)
                assert anchor in {slug(h) for h in headings}, f"{name}: no heading #{anchor}"
            checked += 1
        # paths of shipped figures and data quoted in code spans
        for quoted in re.findall(r"`((?:docs/)?figures/[\w./-]+)`", text):
            base = ROOT if quoted.startswith("docs/") else ROOT / "docs"
            assert (base / quoted).exists(), f"{name}: `{quoted}` does not exist"
            checked += 1
    assert checked >= 20


def test_every_code_block_of_the_docs_is_closed():
    for name, text in TEXTS.items():
        fences = re.findall(r"^```", text, re.M)
        assert len(fences) % 2 == 0, f"{name}: an unclosed code block swallows what follows"


def test_the_default_env_everywhere_is_default_env_id():
    pytest.importorskip("ray.tune")  # the sweep files' search spaces
    import train.evaluate
    from train.run import RunSpec
    from train.sweep import SWEEPS_DIR, SweepSpec, load_sweep

    version = int(DEFAULT_ENV_ID.rsplit("-v", 1)[1])
    assert version == NEWEST_VERSION == TaskConfig().version
    assert TetherFormationEnv().task.version == NEWEST_VERSION
    claims = [m for t in TEXTS.values() for m in re.findall(r"v(\d) is the default everywhere", t)]
    assert claims and {int(c) for c in claims} == {version}
    assert RunSpec().env_id == DEFAULT_ENV_ID
    assert train.evaluate.parser().get_default("env") == DEFAULT_ENV_ID
    # train.rllib's training default: tests/train/test_rllib_cli.py (it needs Ray to run main)
    assert SweepSpec(name="s").env_id == DEFAULT_ENV_ID
    for path in sorted(SWEEPS_DIR.glob("*.yml")):
        assert load_sweep(str(path)).env_id == DEFAULT_ENV_ID, path.name


def main_job_sentences():
    for name, text in TEXTS.items():
        for sentence in re.split(r"(?<=[.;])\s+|\n(?=\S*#)", text):
            if re.search(r"main job", flat(sentence), re.I) and "former" not in sentence:
                yield name, flat(sentence)


def test_the_main_job_the_docs_describe_is_the_codes():
    budget = ppo_entry(DEFAULT_ENV_ID)["n_timesteps"]
    short = DEFAULT_ENV_ID.split("/")[1]
    budgets = envs = 0
    for name, sentence in main_job_sentences():
        for value in re.findall(r"\b(\d+(?:\.\d+)?)M (?:PPO |env )?steps", sentence):
            budgets += 1
            assert float(value) * 1e6 == budget, (name, sentence)
        for env in re.findall(r"main job[^.]*?\bon `?(?:tether_env/)?(\w+-v\d)", sentence, re.I):
            envs += 1
            assert env == short, (name, sentence)
    assert budgets >= 1 and envs >= 2


def test_the_start_share_the_docs_quote_is_the_configs():
    share = start_share()
    quotes = 0
    for name, text in TEXTS.items():
        flat_text = flat(text)
        for m in re.finditer(
            r"~(\d+\.\d+) % of each rollout(?:'s samples)? instead of ~(\S+) %", flat_text
        ):
            quotes += 1
            assert m.group(1) == f"{100 * share['with_cut']:.2f}", (name, m.group(0))
            assert m.group(2) == f"{100 * share['without']:.2f}", (name, m.group(0))
        for m in re.finditer(r"\b(\d\.\d+)/(\d+) \+ (\d\.\d+)/(\d+)\b", flat_text):
            assert float(m.group(1)) == share["share"], (name, m.group(0))
            assert int(m.group(2)) == share["steps"], (name, m.group(0))
            assert float(m.group(3)) == 1.0 - share["share"], (name, m.group(0))
            assert int(m.group(4)) == round(share["episode"]), (name, m.group(0))
        # no other share of the rollout is quoted
        assert len(re.findall(r"% of each rollout", flat_text)) == len(
            re.findall(r"~\d+\.\d+ % of each rollout(?:'s samples)? instead of", flat_text)
        ), name
    assert quotes >= 3  # the README, training.md and results.md


def test_the_readme_main_job_distribution_is_the_summary():
    job = main_job()
    text = section(README, "## The main job over")
    assert f"over {job['n']} random seeds" in text
    (row,) = table_with(text, "median")
    assert f"over {job['n']} seeds" in row[next(iter(row))]
    assert (row["median"], row["worst"], row["best"], row["mean"]) == (
        job["median"],
        job["worst"],
        job["best"],
        job["mean"],
    )
    assert row["IQM [95 % CI]"] == job["iqm"] and row["seeds >= 95 %"] == job["reach"]
    record = shipped(MAIN_ENV, "ppo")
    prose = flat(text)
    for claim in (
        f"on {job['n']} training seeds drawn at random",
        f"on the same {job['episodes']} held-out episodes",
        f"the sine law succeeds in {job['sine']}, the smooth law in {job['smooth']} and the "
        f"damper in {job['damper']}",
        f"every seed beats the smooth law by {job['margin']}",
        f"range from {job['returns']} (the damper's {record['damper']['return_mean']:+.1f}, the "
        f"sine law's {record['sine_law']['return_mean']:.1f})",
        f"Of the {job['failures']} failures in {job['n']} x {job['episodes']} episodes, "
        f"{job['slack_early']} are slack in the first 20 control steps, {job['length']} a final "
        f"length out of tolerance and {job['slack_late']} slack later",
    ):
        assert claim in prose, claim
    assert job["all_lose"] and "loses to the damper" in prose
    # every percentage the section states is one of those computed
    allowed = {job[k] for k in ("median", "worst", "best", "mean", "sine", "smooth", "damper")}
    allowed |= {job["iqm"].split(" [")[0], pct(TARGET, 0)}
    for value in re.findall(r"\d+(?:\.\d+)? %", prose):
        assert value in allowed, value


def test_the_results_page_on_the_main_job_is_the_data():
    job = main_job()
    text = section(DOCS["results.md"], "### Deploy-v2 from scratch: the main job's recipe")
    table = "\n".join(
        line
        for line in (FIGURES / MAIN_ENV / "seed_table.md").read_text().splitlines()
        if line.startswith("|")
    )
    assert table in text  # the per-seed table is the shipped one
    prose = flat(text)
    for claim in (
        f"Over the {job['n']} seeds (final models): **median {job['median']}, worst "
        f"{job['worst']} (seed {job['worst_seed']}), best {job['best']}**, mean "
        f"{job['mean_std']}, IQM {job['iqm']}",
        f"on at least {int(job['n']) - 1} of {job['n']}: **{job['target_verdict']} "
        f"({job['reach']})**",
        f"worst seed >= {pct(WORST_SEED_FLOOR, 0)}: {job['floor_verdict']}",
        f"({job['wall']} of training)",
        f"exact McNemar p from {job['p_range']}",
        f"Of the {job['failures']} failures in {int(job['n']) * int(job['episodes'])} episodes, "
        f"**{job['slack_early']} are slack in the first 20 control steps**, {job['length']} a "
        f"final length {job['length_range']} off ({job['length_seeds']}; {job['length_top']}) "
        f"and {job['slack_late']} slack later; the mean first actions are {job['first_actions']}",
        f"The shipped `ppo` is seed {job['best_seed']}'s final model ({job['best']}",
        f"that {job['early_share']} of scenarios need ({job['slack_early']} of the "
        f"{int(job['n']) * int(job['episodes'])} episodes",
    ):
        assert claim in prose, claim
    assert job["all_lose"] and "every seed loses" in prose
    assert pct(shipped(MAIN_ENV, "ppo")["summary"]["success_rate"]) == job["best"]


def test_the_training_page_on_the_main_job_is_the_data():
    job = main_job()
    text = flat(section(DOCS["training.md"], "## The main job"))
    for claim in (
        f"over {job['n']} training seeds drawn at random",
        f"**median {job['median']}, worst {job['worst']}, best {job['best']}** (mean "
        f"{job['mean']}, IQM {job['iqm']}) against {job['sine_round']} for the sine law, "
        f"{job['smooth_round']} for the smooth open loop and {job['damper_round']} for the "
        f"damper; {job['reach']} seeds reach 95 %",
        f"Of the {job['failures']} failures over the {job['n']} x {job['episodes']} episodes, "
        f"{job['slack_early']} are slack in the first 20 control steps, {job['length']} a final "
        f"length {job['length_range']} off (tolerance 10 m; {job['length_seeds']}) and "
        f"{job['slack_late']} slack later",
        f"Returns per seed range from {job['returns']}",
        f"Training took {job['wall']} per seed",
    ):
        assert claim in text, claim
    agents = flat(section(DOCS["training.md"], "## Trained agents"))
    for claim in (
        f"reaches {job['worst'].removesuffix(' %')}-{job['best']} over {job['n']} random training",
        f"beats the smooth open loop by {job['margin']} on every seed",
        f"a final length {job['length_range']} off {job['length_of_n']}; "
        f"{job['length_top_short']})",
    ):
        assert claim in agents, claim
    bound = re.search(r"p <= (\S+);", agents)
    assert bound and job["p_max"] <= float(bound.group(1)) and job["all_lose"]


def success_cell(cell: str) -> tuple[str, str | None]:
    """("94.0 %", "[89.8, 96.5]") of a table's success cell; the interval may be absent."""
    m = re.match(r"(\d+\.\d %)(?: (\[[\d.]+, [\d.]+\]))?", bare(cell))
    assert m, cell
    return m.group(1), m.group(2)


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
        record = next((r[same[policy]] for r in records if same.get(policy) in r), None)
        return base[policy], episodes, record
    if policy == "sine" and records:
        record = records[0]["sine_law"]
        return record["success_rate"], record["episodes"], record
    if policy in agents:
        return agents[policy]["success_rate"], agents[policy]["episodes"], agents[policy]
    if "not shipped" in row["policy"]:
        s = summary(short)
        (success,) = s["per_seed"]["success_rate"]
        (ret,) = s["per_seed"]["return_mean"]
        (ripple,) = s["per_seed"]["ripple_median"]
        return success, s["episodes"], {"return_mean": ret, "ripple_median": ripple}
    return None


def test_the_agent_tables_of_the_training_page_are_the_shipped_results():
    page = DOCS["training.md"]
    checked = 0
    for heading in ("**Task v2, from scratch**", "**Task v1, from scratch**", "**Task v0"):
        for row in first_table(page, heading):
            data = row_data(bare(row["env"]), row)
            if data is not None:
                checked += check_row(row, *data[:2], bare(row["env"]), data[2])
    assert checked >= 40
    # the distributions over training seeds
    v2_rows = first_table(page, "**Task v2, from scratch**")
    job = main_job()
    (ten,) = [r for r in v2_rows if f"{job['n']} random training seeds" in r["policy"]]
    assert bare(ten["success [95 % CI]"]) == (
        f"median {job['median']}, worst {job['worst']}, IQM {job['iqm']}"
    )
    assert (ten["return"], ten["median ripple"]) == (job["returns"], job["ripple"])
    earlier = load_json(FIGURES / MAIN_ENV / "pilots" / "constant_lr_3seeds_summary.json")
    (three,) = [r for r in v2_rows if "earlier defaults" in r["policy"]]
    success, returns = (np.array(earlier["per_seed"][k]) for k in ("success_rate", "return_mean"))
    assert three["success [95 % CI]"] == (
        f"mean {pct(success.mean())}, min {pct(success.min())}, max {pct(success.max())}"
    )
    assert three["return"] == f"{returns.min():.1f} to {returns.max():.1f}"
    assert f"{len(success)} seeds of the earlier defaults" in three["policy"]


def task_claims(env_id: str) -> list[str]:
    """What a task asks, as the README's task table states it, from the env's own task."""
    task = gym.make(env_id).unwrapped.task
    (li,), (lf,) = set(task.initial_lengths_m), set(task.final_lengths_m)
    low, high = task.spin_rate_range
    return [
        f"{li:.0f} -> {lf:.0f} m",
        f"spin U[{low:g}, {high:g}]",
        f"C = {sci(task.stiffness_m)} m",
        f"a control every {task.control_interval_deg:g} deg",
        f"end within {task.success_length_tolerance * lf:.0f} m",
    ]


def test_the_readme_task_table_is_the_tasks_and_the_shipped_data():
    rows = table_with(section(README, "## Tasks"), "what it asks")
    ids = [bare(r["task"]) for r in rows]
    assert ids == [i for i in tether_env.ENV_IDS if i.endswith(f"-v{NEWEST_VERSION}")]
    episodes = {}
    for row, env_id in zip(rows, ids, strict=True):
        short = env_id.split("/")[1]
        for claim in task_claims(env_id):
            assert claim in row["what it asks"], (env_id, claim)
        base, episodes[short] = baseline_success(short)
        for name, column in (("sine", "sine law"), ("smooth", "smooth law"), ("damper", "damper")):
            assert row[column] == pct(base[name]), (env_id, column)
        agents = shipped_agents(short)
        if not agents:
            assert row["best shipped agent"] == "none", env_id
            continue
        algo = max(agents, key=lambda a: agents[a]["success_rate"])
        assert row["best shipped agent"].startswith(
            f"{pct(agents[algo]['success_rate'])} (`{algo}`"
        )
    notes = flat(section(README, "## Tasks"))
    for short, n in episodes.items():
        assert re.search(rf"{short} {n}\b|the stiff tasks {n}\b", notes), (short, n)


def test_the_stiff_baselines_equal_the_v1_table_as_the_tasks_page_says():
    page = DOCS["tasks.md"]
    assert "DeployStiff-v2 and RetrieveStiff-v2 equal v1's below" in flat(page)
    v1 = first_table(page, "Task v1 (the same 100 seeds")
    for short in ("DeployStiff-v2", "RetrieveStiff-v2"):
        base, episodes = baseline_success(short)
        assert episodes == 100
        rows = {policy_of(r["policy"]): r for r in v1 if r["env"] == short.replace("-v2", "-v1")}
        for name, success in base.items():
            assert success_cell(rows[name]["success [95 % CI]"])[0] == pct(success), (short, name)


def test_the_other_libraries_section_gives_the_shipped_recipe():
    text = flat(section(DOCS["training.md"], "## Using other libraries' defaults"))
    default = ppo_entry(DEFAULT_ENV_ID)
    log_std = default["policy_kwargs"]["log_std_init"]
    assert f"`log_std_init: {log_std:g}` (sigma = {math.exp(log_std):.3f})" in text
    assert ("`norm_obs: false`" in text) == (default["normalize"]["norm_obs"] is False)
    assert ("`norm_reward: true`" in text) == (default["normalize"]["norm_reward"] is True)
    assert f"gamma {default['gamma']:g}" in text
    assert f"log_std_init={log_std:g})" in text  # SB3's policy_kwargs
    assert f", {log_std:g}))` instead of `torch.zeros(...)`" in text  # CleanRL's actor_logstd
    zoo = yaml.safe_load((HYPERPARAMS / "ppo_zoo.yml").read_text())[DEFAULT_ENV_ID]
    assert f'`policy_kwargs: "{zoo["policy_kwargs"]}"`' in text
    assert f'`normalize: "{zoo["normalize"]}"`' in text
    assert (
        f"log_std_init={log_std:g}" in zoo["policy_kwargs"]
        and "'norm_obs': False" in zoo["normalize"]
    )
    sine = shipped(MAIN_ENV, "ppo")["sine_law"]["return_mean"]
    assert f"below the sine law's {sine:.0f}" in text
    assert "`agents.policies.StartStdPolicy`" in text
    assert importlib.util.find_spec("agents.policies") is not None


def test_the_aggregation_rule_the_training_page_states_is_the_codes():
    from train.aggregate import MIN_RUNS_FOR_IQM

    text = flat(section(DOCS["training.md"], "## Training, evaluating, aggregating"))
    assert f"CIs from {MIN_RUNS_FOR_IQM} runs up (below {MIN_RUNS_FOR_IQM} runs" in text


def test_the_seed_tables_in_the_docs_are_the_one_in_train_seeds():
    import train.seeds
    from train.seeds import sub_env_seeds

    table = [line.strip() for line in train.seeds.__doc__.splitlines() if line.startswith("|")]
    for name, text in TEXTS.items():
        for match in re.finditer(r"^\| use\b.*(?:\n\|.*)*", text, re.M):
            assert match.group(0).splitlines() == table, name
    assert "\n".join(table) in DOCS["results.md"]
    # the scheme the table names: SeedSequence children, not consecutive integers
    seeds = sub_env_seeds(7, 4)
    children = np.random.SeedSequence(7).spawn(4)
    assert seeds == [int(c.generate_state(1, np.uint64)[0]) for c in children]
    assert seeds != list(range(7, 11))
    seeds_section = flat(section(DOCS["training.md"], "## Seeds"))
    for constant in ("TRAIN_SEED_LIMIT", "EVAL_CALLBACK_SEED", "HELD_OUT_SEED", "TEST_SEED"):
        assert f"{getattr(train.seeds, constant):,}" in seeds_section, constant


def test_the_returns_the_v2_module_quotes_are_the_shipped_record():
    record = shipped(MAIN_ENV, "ppo")
    doc = flat(v2.__doc__)
    assert f"sine law {record['sine_law']['return_mean']:.0f}" in doc
    assert f"damper {record['damper']['return_mean']:+.1f}" in doc


@pytest.mark.parametrize("short", ["Deploy-v1", "Deploy-v2"])
def test_the_mean_success_the_limitations_quote_is_the_seeds_mean(short):
    s = summary(short)
    success = np.array(s["per_seed"]["success_rate"])
    limitations = flat(section(DOCS["troubleshooting.md"], "## Known limitations"))
    quotes = re.findall(rf"({NUMBER}) % over (\d+)(?: training seeds)? on {short}\b", limitations)
    assert quotes, limitations[:200]
    for value, n in quotes:
        assert (value, int(n)) == (f"{100 * success.mean():.1f}", len(success))
    if short == MAIN_ENV:
        assert f"worst seed {pct(success.min())}" in limitations


def test_the_package_default_env_id_is_registered():
    assert DEFAULT_ENV_ID in tether_env.ENV_IDS
