"""``python -m train.compare``: the baseline table across learners, from fake run directories
whose numbers are known."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.train.reporting.test_aggregate import fake_run
from train.reporting.aggregate import TAXONOMY_CLASSES
from train.reporting.compare import HEADERS, main
from train.reporting.evaluate import LABELS


def learner_run(root, name, successes, algo, seed, wall_s, steps=500_000, counts=None):
    """fake_run's report with a failure taxonomy, a ``run.json`` and an EvalCallback history."""
    damper = [True] * 20
    path = fake_run(root, name, successes, damper)
    report = root / name / "report" / "results.json"
    data = json.loads(report.read_text())
    failures = 20 - int(np.sum(successes))
    counts = counts or {"slack_early": failures, "slack_late": 0, "termination": 0, "length": 0}
    data["summaries"]["ppo (final model)"]["failure_taxonomy"] = {"counts": counts}
    report.write_text(json.dumps(data))
    meta = {"algo": algo, "seed": seed, "from_scratch": True}
    meta |= {"total_timesteps": steps, "train_wall_s": wall_s}
    (root / name / "run.json").write_text(json.dumps(meta))
    evals = np.array([steps // 2, steps])
    np.savez(
        root / name / "evaluations.npz",
        timesteps=evals,
        successes=np.array([[0.0, 0.0], [np.mean(successes)] * 2]),
        wall_s=np.array([wall_s / 2, wall_s]),
    )
    return path


def test_one_row_per_learner_with_its_seeds_budget_wall_and_taxonomy(tmp_path, capsys):
    ppo = [
        learner_run(tmp_path, f"ppo{k}", [True] * (20 - k) + [False] * k, "ppo", k, 480 + k)
        for k in range(5)
    ]
    counts = {"slack_early": 1, "slack_late": 2, "termination": 0, "length": 1}
    sac = [
        learner_run(tmp_path, f"sac{k}", [True] * 16 + [False] * 4, "sac", 10 + k, 900, 400, counts)
        for k in range(3)
    ]
    out = tmp_path / "out"
    assert main(["--out", str(out), "--group", "ppo", *ppo, "--group", "sac", *sac]) == 0
    table = [line for line in (out / "compare.md").read_text().splitlines() if line[:2] == "| "]
    cells = [[c.strip() for c in line.strip("|").split(" | ")] for line in table]
    assert cells[0] == list(HEADERS)
    ppo_row, sac_row = cells[1], cells[2]
    # PPO: 100, 95, 90, 85, 80 %: IQM of 5 runs trims one from each end (mean of 95, 90, 85)
    assert ppo_row[:4] == ["ppo", "5", "500,000", "8.0-8.1"]
    assert ppo_row[4].startswith("90.0 % [") and ppo_row[5:8] == ["90.0 %", "80.0 %", "100.0 %"]
    assert ppo_row[9] == "10 / 0 / 0 / 0"  # 0 + 1 + 2 + 3 + 4 early slack failures
    # SAC: three runs, no IQM by the project's rule; the taxonomy summed over seeds
    assert sac_row[:4] == ["sac", "3", "400", "15.0"]
    assert sac_row[4].startswith("- (below 5 runs)") and sac_row[5:8] == ["80.0 %"] * 3
    assert sac_row[9] == " / ".join(str(3 * counts[c]) for c in TAXONOMY_CLASSES)
    assert ppo_row[8] == sac_row[8] == "0.0"  # fake_run's returns
    # the baselines below, from the first report: fake_run's damper succeeds in every episode
    assert [r[0] for r in cells[3:]] == [LABELS[k] for k in ("sine", "smooth", "damper")]
    assert cells[5][5:8] == ["100.0 %"] * 3 and cells[3][5] == "0.0 %" and cells[5][1] == "-"
    record = json.loads((out / "compare.json").read_text())
    assert [g["label"] for g in record] == ["ppo", "sac"] and record[1]["seeds"] == [10, 11, 12]
    assert record[1]["curve"]["env_steps"] == [200, 400]
    assert record[1]["curve"]["wall_s"] == [450.0, 900.0]
    assert (out / "learning_curves.png").stat().st_size > 0
    assert "ppo (final model)" not in capsys.readouterr().err


def test_groups_scored_on_other_episodes_are_refused_before_writing(tmp_path, capsys):
    a = learner_run(tmp_path, "a", [True] * 20, "ppo", 1, 60.0)
    b = learner_run(tmp_path, "b", [True] * 20, "sac", 2, 60.0)
    report = tmp_path / "b" / "report" / "results.json"
    data = json.loads(report.read_text())
    for episodes in data["per_episode"].values():
        for e in episodes:
            e["seed"] += 1000
    report.write_text(json.dumps(data))
    out = tmp_path / "out"
    with pytest.raises(SystemExit):
        main(["--out", str(out), "--group", "ppo", a, "--group", "sac", b])
    assert "held-out episodes differ" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize("argv", [["--group", "ppo"], ["--group", "x", "R", "--group", "x", "R"]])
def test_a_label_without_runs_or_twice_is_refused(tmp_path, capsys, argv):
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path / "out"), *argv])
    assert "--group" in capsys.readouterr().err
