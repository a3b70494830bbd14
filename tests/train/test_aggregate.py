"""``python -m train.aggregate``: the exact McNemar test of ``--paired`` on known tables."""

from __future__ import annotations

import json

import numpy as np
import pytest

from train.aggregate import exact_mcnemar, main, paired_comparison
from train.evaluate import LABELS

SEEDS = list(range(2_000_000, 2_000_020))


def table(both: int, only_a: int, only_b: int, neither: int) -> tuple[np.ndarray, np.ndarray]:
    """Paired success columns with the given 2 x 2 counts."""
    a = [True] * both + [True] * only_a + [False] * only_b + [False] * neither
    b = [True] * both + [False] * only_a + [True] * only_b + [False] * neither
    return np.array(a), np.array(b)


def test_exact_mcnemar_known_table():
    # 1 vs 9 discordant pairs: two-sided binomial p = 2 (C(10,0) + C(10,1)) / 2^10 = 22 / 1024
    result = exact_mcnemar(*table(both=5, only_a=1, only_b=9, neither=5))
    assert (result["only_a"], result["only_b"], result["n"]) == (1, 9, 20)
    assert result["p_value"] == pytest.approx(22 / 1024, rel=1e-12)
    # symmetric in the two policies
    assert exact_mcnemar(*table(5, 9, 1, 5))["p_value"] == pytest.approx(22 / 1024, rel=1e-12)


def test_identical_columns_give_p_one():
    a, _ = table(12, 0, 0, 8)
    assert exact_mcnemar(a, a.copy())["p_value"] == 1.0


def episodes(successes) -> list[dict]:
    return [
        {"seed": s, "is_success": bool(ok), "episode_return": 0.0}
        for s, ok in zip(SEEDS, successes, strict=True)
    ]


def fake_run(root, name: str, agent, damper) -> str:
    """A run directory holding only the held-out report ``python -m train`` writes."""
    labels = {**{LABELS[k]: [False] * 20 for k in ("sine", "smooth")}}
    labels[LABELS["damper"]] = damper
    labels["ppo (final model)"] = agent
    summaries = {
        label: {
            "episodes": 20,
            "success_rate": float(np.mean(ok)),
            "return_mean": 0.0,
            "slack_fraction_mean": 0.0,
            "ripple_median": 0.0,
        }
        for label, ok in labels.items()
    }
    report = root / name / "report"
    report.mkdir(parents=True)
    per_episode = {label: episodes(ok) for label, ok in labels.items()}
    (report / "results.json").write_text(
        json.dumps(
            {"env_id": "tether_env/Deploy-v1", "summaries": summaries, "per_episode": per_episode}
        )
    )
    return str(root / name)


def test_paired_flag_compares_agent_and_damper_per_run(tmp_path, capsys):
    agent, damper = table(5, 1, 9, 5)
    runs = [fake_run(tmp_path, "s0", agent, damper), fake_run(tmp_path, "s1", damper, damper)]
    out = tmp_path / "out"
    assert main([*runs, "--out", str(out), "--paired", "final", "damper"]) == 0
    paired = json.loads((out / "summary.json").read_text())["paired"]
    assert [t["a"] for t in paired] == ["ppo (final model)"] * 2
    assert paired[0]["p_value"] == pytest.approx(22 / 1024) and paired[1]["p_value"] == 1.0
    assert (paired[0]["success_a"], paired[0]["success_b"]) == (0.3, 0.7)
    assert "exact McNemar p = 0.0215" in capsys.readouterr().out


def test_paired_names_must_be_report_rows(tmp_path, capsys):
    run = fake_run(tmp_path, "s0", *table(5, 1, 9, 5))
    with pytest.raises(SystemExit):
        main([run, "--out", str(tmp_path / "out"), "--paired", "final", "nope"])
    assert "no report row 'nope'" in capsys.readouterr().err


def test_paired_rows_must_share_their_seeds():
    rows = {"a": episodes([True] * 20), "b": episodes([True] * 20)[::-1]}
    with pytest.raises(ValueError, match="different seeds"):
        paired_comparison(rows, "a", "b")
