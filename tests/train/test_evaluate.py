"""``python -m train.evaluate``: table, plots and JSON; Wilson intervals; bad policy names."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from tether_env.evaluation import wilson_interval
from train.evaluate import main


def test_wilson_interval_known_values():
    # textbook values (Wilson 1927; e.g. Newcombe 1998, Table I)
    low, high = wilson_interval(0, 20)
    assert low == 0.0 and math.isclose(high, 0.1611, abs_tol=1e-4)
    low, high = wilson_interval(10, 20)
    assert math.isclose(low, 0.2993, abs_tol=1e-4) and math.isclose(high, 0.7007, abs_tol=1e-4)
    low, high = wilson_interval(200, 200)
    assert high == 1.0 and math.isclose(low, 0.9812, abs_tol=1e-4)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval")
    assert (
        main(
            [
                "--env",
                "tether_env/Deploy-v0",
                "--policy",
                "damper",
                "--episodes",
                "6",
                "--out",
                str(out),
                "-v",
                "0",
            ]
        )
        == 0
    )
    return out


def test_table_has_a_row_per_policy_and_the_sine_law(report):
    table = (report / "results.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ") and "---" not in line]
    assert [r.split("|")[1].strip() for r in rows[1:]] == ["open-loop sine law", "shaping + damper"]
    assert "success [95 % CI]" in rows[0] and "final length error" in rows[0]


def test_json_has_per_episode_metrics_that_match_the_table(report):
    data = json.loads((report / "results.json").read_text())
    damper = data["per_episode"]["shaping + damper"]
    assert len(damper) == 6 and [e["seed"] for e in damper] == list(range(2_000_000, 2_000_006))
    assert all(e["is_success"] for e in damper)  # the damper deploys every held-out scenario
    sine = data["per_episode"]["open-loop sine law"]
    assert not any(e["is_success"] for e in sine)
    assert all(e["slack_fraction"] > 0.1 for e in sine)  # the sine law's breathing slackens
    summary = data["summaries"]["shaping + damper"]
    assert summary["success_rate"] == 1.0
    assert summary["return_mean"] == pytest.approx(np.mean([e["episode_return"] for e in damper]))


@pytest.mark.parametrize("name", ["strain_length.png", "formation_path.png", "success_rate.png"])
def test_plots_are_real_pngs_with_content(report, name):
    path = report / name
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
    assert pixels.shape[0] > 200 and pixels.shape[1] > 200
    assert pixels.std() > 10.0  # not a blank canvas
    assert len(np.unique(pixels)) > 20


def test_unknown_policy_lists_the_valid_ones(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(
            [
                "--env",
                "tether_env/Deploy-v0",
                "--policy",
                "nope",
                "--episodes",
                "1",
                "--out",
                str(tmp_path),
            ]
        )
    err = capsys.readouterr().err
    assert "unknown policy 'nope'" in err
    for valid in ("sine", "smooth", "damper"):
        assert valid in err


def test_an_agent_of_another_task_needs_allow_other_task(tmp_path, capsys):
    from agents.pretrained import pretrained_path

    agent = str(pretrained_path("tether_env/Deploy-v1", "ppo"))
    args = ["--env", "tether_env/Retrieve-v1", "--policy", agent, "--episodes", "1", "-v", "0"]
    with pytest.raises(SystemExit):
        main([*args, "--out", str(tmp_path / "refused")])
    assert "not on tether_env/Retrieve-v1" in capsys.readouterr().err
    assert main([*args, "--out", str(tmp_path / "scored"), "--allow-other-task"]) == 0
    rows = json.loads((tmp_path / "scored" / "results.json").read_text())["per_episode"]
    assert len(rows) == 2 and all(len(r) == 1 for r in rows.values())
