"""``python -m train.aggregate``: the exact McNemar test of ``--paired`` on known tables."""

from __future__ import annotations

import json

import numpy as np
import pytest

from train.reporting.aggregate import exact_mcnemar, main, paired_comparison
from train.reporting.evaluate import LABELS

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


def test_iqm_and_bootstrap_cis_only_from_five_runs():
    from train.reporting.aggregate import MIN_RUNS_FOR_IQM, success_statistics

    five = success_statistics(np.array([0.0, 0.1, 0.2, 0.3, 1.0]))
    assert MIN_RUNS_FOR_IQM == 5 and five["method"] == "rliable"
    assert five["iqm"] == pytest.approx(0.2)  # the middle three of five (25 % trimmed each side)
    assert five["mean"] == pytest.approx(0.32)
    assert five["iqm_ci95"][0] <= 0.2 <= five["iqm_ci95"][1]
    four = success_statistics(np.array([0.9, 0.8, 0.95, 0.7]))
    assert four["method"] == "range" and "iqm" not in four
    assert (four["mean"], four["min"], four["max"]) == pytest.approx((0.8375, 0.7, 0.95))
    assert "4 runs < 5" in four["why"]


def test_four_runs_report_the_range_by_rule_although_their_iqm_is_not_the_mean():
    from rliable import metrics

    from train.reporting.aggregate import success_statistics

    four = np.array([0.1, 0.5, 0.6, 0.9])
    # rliable's IQM (scipy's 25 % trim_mean) drops one run from each end of four runs
    assert metrics.aggregate_iqm(four) == pytest.approx(0.55) != four.mean()
    stats = success_statistics(four)
    assert stats["method"] == "range" and stats["mean"] == pytest.approx(0.525)
    assert "reported from 5 runs up" in stats["why"]


def test_the_summary_stores_run_directories_relative_to_the_repository(tmp_path):
    from train.reporting.aggregate import REPO_ROOT, portable_paths

    inside = REPO_ROOT / "runs" / "seeds" / "s7"
    assert portable_paths([inside]) == ["runs/seeds/s7"]
    outside = [tmp_path / "pilot" / "a", tmp_path / "pilot" / "b"]
    assert portable_paths(outside) == ["a", "b"]
    assert portable_paths([tmp_path / "x" / "a", tmp_path / "y" / "b"]) == ["x/a", "y/b"]
    agent, damper = table(5, 1, 9, 5)
    runs = [fake_run(tmp_path, f"s{k}", agent, damper) for k in range(2)]
    main([*runs, "--out", str(tmp_path / "out"), "--paired", "final", "damper"])
    text = (tmp_path / "out" / "summary.json").read_text()
    summary = json.loads(text)
    assert summary["runs"] == ["s0", "s1"] == [t["run"] for t in summary["paired"]]
    assert str(tmp_path) not in text


def test_a_stored_command_line_holds_no_machine_paths(tmp_path):
    """``portable_command``: the absolute paths of a command line as ``portable_paths`` stores
    them, everything else as given; ``append_command`` (a run's ``command.txt``) and
    ``portable_command_line`` (``train.ship``'s copy of it) store it so."""
    from train.reporting.aggregate import REPO_ROOT, portable_command, portable_command_line
    from train.running.rundir import append_command

    config, out = tmp_path / "p" / "config.yml", tmp_path / "p" / "s7"
    argv = ["--env", "tether_env/Deploy-v2", "--config", str(config), f"--out={out}", "--seed", "7"]
    stored = ["--env", "tether_env/Deploy-v2", "--config", "config.yml", "--out=s7", "--seed", "7"]
    assert portable_command(argv) == stored
    inside = str(REPO_ROOT / "runs" / "x")
    relative = ["--out", "runs/y"]  # relative paths stay as given
    assert portable_command(["--out", inside, *relative]) == ["--out", "runs/x", *relative]
    assert portable_command(["--seed", "3"]) == ["--seed", "3"]
    line = f"python -m train --config {config} --out {out}"
    assert portable_command_line(line) == "python -m train --config config.yml --out s7"
    assert portable_command_line(f"# equivalent: {line}") == f"# equivalent: {line}"
    append_command(tmp_path / "run", argv)
    text = (tmp_path / "run" / "command.txt").read_text()
    assert text == "python -m train " + " ".join(stored) + "\n" and str(tmp_path) not in text


def test_three_runs_print_mean_min_and_max(tmp_path, capsys):
    runs = [fake_run(tmp_path, f"s{k}", *table(5, 1 + k, 9 - k, 5)) for k in range(3)]
    assert main([*runs, "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "min 30.0 %, max 40.0 % (no IQM: 3 runs < 5" in out and "IQM" not in out.split("no")[0]


def test_learning_curves_against_steps_and_wall_clock(tmp_path):
    from PIL import Image

    from train.reporting.aggregate import curve_estimates, plot_curves

    success = np.array([[0.0, 0.5, 1.0], [0.0, 0.25, 0.5], [0.5, 0.5, 0.5]])
    point, interval, name = curve_estimates(success)
    assert name == "mean" and point.tolist() == pytest.approx([1 / 6, 5 / 12, 2 / 3])
    assert interval.tolist() == [[0.0, 0.25, 0.5], [0.5, 0.5, 1.0]]
    _, ci, name = curve_estimates(np.tile(success, (2, 1)))
    assert name == "IQM" and np.all(ci[0] <= ci[1])
    # from 5 runs: each evaluation's point is rliable's IQM of that column, its CI around it
    from rliable import metrics

    many = np.random.default_rng(3).uniform(0, 100, (7, 4))
    point, ci, _ = curve_estimates(many)
    assert point == pytest.approx([metrics.aggregate_iqm(many[:, k]) for k in range(4)], rel=1e-12)
    assert np.all((ci[0] <= point) & (point <= ci[1]))

    base = {"damper": {"success_rate": 1.0}, "smooth": {"success_rate": 0.3}}
    steps = np.array([100, 200, 300])
    runs = [
        {"run": f"s{k}", "env_id": "E", "baselines": base, "curve": (steps, s, 60.0 * steps)}
        for k, s in enumerate(success)
    ]
    plot_curves(runs, tmp_path / "two.png")
    plot_curves([{**r, "curve": r["curve"][:2] + (None,)} for r in runs], tmp_path / "one.png")
    two, one = (Image.open(tmp_path / f"{n}.png").size[0] for n in ("two", "one"))
    assert two > 1.5 * one  # a second panel, against wall-clock, only where every run holds it


@pytest.mark.parametrize("runs", [1, 2, 3, 4, 5, 7, 8, 10, 13])
def test_the_column_iqm_is_rliables_iqm_of_each_column(runs):
    from rliable import metrics

    from train.reporting.aggregate import iqm_columns

    scores = np.random.default_rng(runs).uniform(0, 1, (runs, 3))
    scores[0, 0] = scores[-1, 0]  # ties
    expected = [metrics.aggregate_iqm(scores[:, k]) for k in range(3)]
    assert iqm_columns(scores) == pytest.approx(expected, rel=1e-12)


def test_the_bootstrap_cis_repeat_and_leave_numpys_global_state_alone():
    # rliable resamples from np.random's global state whatever random_state it is given; the
    # report seeds that state for its bootstraps only, so a rerun writes the same CIs
    from train.reporting.aggregate import curve_estimates, interval_estimates

    scores = np.random.default_rng(4).uniform(0, 1, (6, 3))
    np.random.seed(11)  # noqa: NPY002 (the caller's legacy global state)
    expected_next = np.random.rand()  # noqa: NPY002
    np.random.seed(11)  # noqa: NPY002
    first = curve_estimates(scores)[1], interval_estimates(scores[:, 0])
    assert np.random.rand() == expected_next  # noqa: NPY002
    again = curve_estimates(scores)[1], interval_estimates(scores[:, 0])
    assert np.array_equal(first[0], again[0]) and first[1] == again[1]
