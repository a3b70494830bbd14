"""The docs say what the code does: every number, default, module and scheme the README, the docs
and the env docstrings quote is computed here from the code (or the shipped data) and compared.

Each test catches one kind of contradiction found in issue 18: weights and the success bonus
quoted against the task modules, modules the README runs, the default env, the main job's env
and budget, the seed scheme, order-of-magnitude return claims, the mean success of the trained
seeds, and resets said to run in Python.
"""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import numpy as np
import pytest

import tether_env
from tether_env import DEFAULT_ENV_ID
from tether_env.envs import TaskConfig, TetherFormationEnv
from tether_env.envs.tasks import NEWEST_VERSION, RewardWeights, v2

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
DOCS = {path.name: path.read_text() for path in sorted((ROOT / "docs").glob("*.md"))}
TEXTS = {"README.md": README, **DOCS}
ENV_DOC = TetherFormationEnv.__doc__
NUMBER = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"
# modules from outside this repository that the docs may run
EXTERNAL_MODULES = {"pip", "pytest", "venv", "rl_zoo3"}


def section(text: str, heading: str) -> str:
    """The text from ``heading`` to the next heading of the same or a higher level."""
    level = heading.split(" ")[0]
    start = text.index(heading)
    body = start + len(heading)
    depth = len(level) if set(level) == {"#"} else 6  # a bold run-in heading ends at any heading
    ends = [m.start() for m in re.finditer(rf"^#{{1,{depth}}} ", text[body:], re.M)]
    return text[start : body + ends[0]] if ends else text[start:]


def version_bullets(text: str, pattern: str) -> dict[int, str]:
    """Bullets (``pattern`` with the version as its group) up to the next bullet, by version."""
    starts = [(int(m.group(1)), m.start()) for m in re.finditer(pattern, text, re.M)]
    ends = [s for _, s in starts[1:]] + [len(text)]
    return {v: text[s:e] for (v, s), e in zip(starts, ends, strict=True)}


def quoted_weights(text: str) -> dict[str, float]:
    """``w_NAME = VALUE`` quotes (README) of RewardWeights fields."""
    fields = set(RewardWeights.__dataclass_fields__)
    return {
        name: float(value)
        for name, value in re.findall(rf"\bw_(\w+) = ({NUMBER})", text)
        if name in fields
    }


def test_the_weights_the_readme_quotes_are_the_task_modules():
    bullets = version_bullets(section(README, "**Task versions.**"), r"^\* \*\*v(\d)\b")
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
        scripts |= set(re.findall(r"python3? ((?:benchmarks|scripts)/[\w/]+\.py)", text))
    assert {"train", "train.evaluate", "train.sweep", "train.rllib"} <= modules
    for module in sorted(m for m in modules if m.split(".")[0] not in EXTERNAL_MODULES):
        top = module.split(".")[0]
        assert (ROOT / top).exists(), module
        assert importlib.util.find_spec(module) is not None, f"python -m {module}: no such module"
    for script in sorted(scripts):
        assert (ROOT / script).is_file(), script


def test_the_default_env_everywhere_is_default_env_id():
    pytest.importorskip("ray.tune")  # the sweep files' search spaces
    import train.evaluate
    from train.run import RunSpec
    from train.sweep import SWEEPS_DIR, SweepSpec, load_sweep

    version = int(DEFAULT_ENV_ID.rsplit("-v", 1)[1])
    assert version == NEWEST_VERSION == TaskConfig().version
    assert TetherFormationEnv().task.version == NEWEST_VERSION
    claim = re.search(r"v(\d) is the default everywhere", README)
    assert claim and int(claim.group(1)) == version
    assert RunSpec().env_id == DEFAULT_ENV_ID
    assert train.evaluate.parser().get_default("env") == DEFAULT_ENV_ID
    # train.rllib's training default: tests/train/test_rllib_cli.py (it needs Ray to run main)
    assert SweepSpec(name="s").env_id == DEFAULT_ENV_ID
    for path in sorted(SWEEPS_DIR.glob("*.yml")):
        assert load_sweep(str(path)).env_id == DEFAULT_ENV_ID, path.name


def main_job_sentences():
    for name, text in TEXTS.items():
        for sentence in re.split(r"(?<=[.;])\s+|\n(?=\S*#)", text):
            flat = " ".join(sentence.split())
            if re.search(r"main job", flat, re.I) and "former" not in flat:
                yield name, flat


def test_the_main_job_the_docs_describe_is_the_codes():
    from train.config import load_hyperparams
    from train.run import RunSpec

    spec = RunSpec()
    budget = load_hyperparams(spec.algo, spec.env_id)["n_timesteps"]
    short = spec.env_id.split("/")[1]
    budgets = envs = 0
    for name, sentence in main_job_sentences():
        for value in re.findall(r"\b(\d+(?:\.\d+)?)M (?:PPO |env )?steps", sentence):
            budgets += 1
            assert float(value) * 1e6 == budget, (name, sentence)
        for env in re.findall(r"main job[^.]*?\bon `?(?:tether_env/)?(\w+-v\d)", sentence, re.I):
            envs += 1
            assert env == short, (name, sentence)
    assert budgets >= 1 and envs >= 2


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
    for name, text in TEXTS.items():
        assert not re.search(r"S \.\. S\+K-1", text), name
    seeds_section = " ".join(section(README, "## Seeds").split())
    for constant in ("TRAIN_SEED_LIMIT", "EVAL_CALLBACK_SEED", "HELD_OUT_SEED", "TEST_SEED"):
        assert f"{getattr(train.seeds, constant):,}" in seeds_section, constant


def held_out_returns() -> dict[str, float]:
    """Mean held-out returns of the shipped Deploy-v2 agent and two baselines (results.json)."""
    record = json.loads((ROOT / "agents/pretrained/Deploy-v2/ppo/results.json").read_text())
    return {k: record[k]["return_mean"] for k in ("summary", "sine_law", "damper")}


def test_order_of_magnitude_return_claims_hold_for_the_baselines():
    returns = held_out_returns()
    sources = {**TEXTS, "env docstring": ENV_DOC, "tasks/v2.py": v2.__doc__}
    for name, text in sources.items():
        flat = " ".join(text.split())
        for value in re.findall(r"returns?(?: and values)? (?:stay |are |of )?O\((\d+)\)", flat):
            bound = 10 * int(value)
            for policy, mean in returns.items():
                assert abs(mean) < bound, f"{name}: returns O({value}), but {policy}: {mean:.0f}"
    # and the numbers the v2 module quotes instead are the record's
    assert f"sine law {returns['sine_law']:.0f}" in " ".join(v2.__doc__.split())
    assert f"damper +{returns['damper']:.1f}" in " ".join(v2.__doc__.split())


@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v1", "tether_env/Deploy-v2"])
def test_the_mean_success_the_readme_quotes_is_the_seeds_mean(env_id):
    short = env_id.split("/")[1]
    summary = json.loads((ROOT / "docs/figures" / short / "summary.json").read_text())
    mean, seeds = summary["mean"]["success_rate"], len(summary["per_seed"]["success_rate"])
    limitations = " ".join(section(README, "## Known limitations").split())
    quotes = re.findall(rf"({NUMBER}) % over (\d+)(?: training seeds)? on {short}\b", limitations)
    assert quotes, limitations[:200]
    for value, n in quotes:
        assert (float(value), int(n)) == (round(100 * mean, 1), seeds)
    # no rounder figure for the same env beside it
    assert not re.search(rf"~\d+ % on [^.]*{short}", limitations)


def test_resets_are_not_said_to_run_in_python():
    from tether_env.envs import reset

    compiled = [
        n for n in ("load_rows", "scenarios_from_numbers") if hasattr(getattr(reset, n), "py_func")
    ]
    assert compiled  # the reset path is compiled (numba dispatchers)
    for name, text in TEXTS.items():
        flat = " ".join(text.split())
        claim = re.search(
            r"(?:every|episode) resets? (?:runs|run|are run|is run) in Python", flat, re.I
        )
        assert claim is None, (name, flat[claim.start() - 80 : claim.end() + 20])


def test_the_numba_cache_bullet_is_about_the_cache():
    limitations = section(README, "## Known limitations")
    bullets = [" ".join(b.split()) for b in re.split(r"\n\* ", limitations)]
    bullets = [b for b in bullets if "on-disk cache" in b]
    assert len(bullets) == 1
    assert not re.search(r"\bbc_|residual|agent", bullets[0]), bullets[0]


def test_the_package_default_env_id_is_registered():
    assert DEFAULT_ENV_ID in tether_env.ENV_IDS
