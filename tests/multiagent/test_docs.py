"""docs/multiagent.md says what the code does: its observation table is the code's, its
held-out tables are rendered from the committed results, whose comparisons recompute from their
own per-seed outcomes, and its example runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tether_env.envs import TaskConfig
from tether_env.multiagent import satellites

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "multiagent.md").read_text()
# the README's multi-agent section holds the example
README_SECTION = (ROOT / "README.md").read_text().split("## Multi-agent (PettingZoo)")[1]
RESULTS = json.loads((ROOT / "docs" / "multiagent_baselines.json").read_text())


def between(start: str, end: str) -> str:
    return DOC[DOC.index(start) + len(start) : DOC.index(end)].strip()


def test_the_observation_table_is_the_code_s():
    lines = [ln for ln in DOC.splitlines() if ln.startswith("| ")]
    header = lines.index(
        "| field | single-env columns | satellite i observes | its columns | why |"
    )
    documented = []
    for line in lines[header + 1 :]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) != 5:
            break
        documented.append(tuple(cells[:4]))
    assert documented == satellites.observation_table(TaskConfig.for_version(2))


def test_the_held_out_tables_are_the_committed_results():
    decentralised = pytest.importorskip("train.studies.decentralised")
    rendered = "\n\n".join(decentralised.report(r) for r in RESULTS)
    assert between("<!-- results: docs/multiagent_baselines.json -->", "<!-- end results -->") == (
        rendered
    )
    for result in RESULTS:
        central = result["policies"][decentralised.CENTRAL_DAMPER]
        assert len(central["success"]) == result["episodes"] == 200
        for label, loss in result["against_central_damper"].items():
            assert loss == decentralised.damper_loss(central, result["policies"][label])
            success = result["policies"][label]["success"]
            assert (
                sum(success) / len(success) == result["policies"][label]["summary"]["success_rate"]
            )


def test_the_throughput_block_is_the_committed_benchmark_output():
    block = between(
        "<!-- throughput: docs/multiagent_throughput.txt -->", "<!-- end throughput -->"
    )
    output = (ROOT / "docs" / "multiagent_throughput.txt").read_text().strip()
    assert block == f"```\n{output}\n```"
    assert re.search(r"ratio agent rows \(SharedParameterVectorEnv\) / native vector env", output)


def test_the_example_steps_the_parallel_env_with_the_local_dampers(capsys):
    pytest.importorskip("pettingzoo")
    code = re.search(r"```python\n(.*?)```", README_SECTION, re.S).group(1)
    env_part = code[: code.index("from stable_baselines3")]
    exec(compile(env_part, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip() == "True"


@pytest.mark.slow
def test_the_whole_example_runs_and_trains(capsys):
    pytest.importorskip("pettingzoo")
    pytest.importorskip("stable_baselines3")
    code = re.search(r"```python\n(.*?)```", README_SECTION, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip() == "True"
