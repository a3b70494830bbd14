"""The evaluation protocol and ``python -m train.evaluate``: the failure taxonomy on constructed
and real episodes, the mean first actions, fixed-size policy batches, the report's tables, JSON
and plots, bad policy names."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

from agents import SineLawPolicy, SmoothShapingPolicy
from tether_env.evaluation import (
    EARLY_SLACK_STEPS,
    EVAL_CHUNK,
    HELD_OUT_SEED,
    episode_outcome,
    failure_class,
    failure_taxonomy,
    run_episodes,
    summarize,
)
from train.reporting.evaluate import LABELS, main

TARGET = (1000.0, 1000.0, 1000.0)
TOL = 0.01  # TaskConfig.success_length_tolerance: 10 m at 1000 m
SHORT = {"duration_orbits_range": (0.2, 0.25), "settle_orbits": 0.1}  # fast episodes


def record(success=False, slack_step=-1, reason="horizon", final=TARGET, seed=0) -> dict:
    end = {"is_success": success, "termination_reason": reason, "seed": seed}
    return {**end, **episode_outcome(end, slack_step, final, TARGET, TOL)}


def test_each_failure_has_one_class_with_known_answers():
    assert failure_class(record(success=True)) is None
    assert record(slack_step=0)["failure"] == "slack_early"
    assert record(slack_step=EARLY_SLACK_STEPS - 1)["failure"] == "slack_early"
    assert record(slack_step=EARLY_SLACK_STEPS)["failure"] == "slack_late"
    # slack first: a collapse after a slack is a slack failure; without slack, the reason
    assert record(slack_step=300, reason="collapse")["failure"] == "slack_late"
    assert record(reason="out_of_plane")["failure"] == "termination"
    long2 = record(final=(1000.0, 1012.5, 995.0))  # tether 2 +12.5 m > 10 m; tether 3 inside
    assert long2["failure"] == "length"
    assert long2["length_error_m"] == [0.0, 12.5, -5.0]
    assert long2["length_out_of_tolerance"] == [False, True, False]
    assert record(final=(989.0, 1000.0, 1000.0))["length_out_of_tolerance"] == [True, False, False]
    with pytest.raises(ValueError, match="episode 7 failed with no slack"):
        record(seed=7)  # a failure that none of the success conditions explains


def test_taxonomy_counts_shares_reasons_and_signed_errors():
    episodes = [
        record(success=True),
        record(slack_step=0),
        record(slack_step=3),
        record(slack_step=400),
        record(reason="collapse"),
        record(reason="out_of_plane"),
        record(reason="out_of_plane"),
        record(final=(1000.0, 1012.5, 1000.0)),
        record(final=(1000.0, 985.0, 1000.0)),
        record(final=(1020.0, 1000.0, 1000.0)),
    ]
    t = failure_taxonomy(episodes)
    assert t["failures"] == 9 and t["episodes"] == 10
    assert t["counts"] == {"slack_early": 2, "slack_late": 1, "termination": 3, "length": 3}
    assert t["shares"]["termination"] == pytest.approx(0.3)
    assert t["termination_reasons"] == {"collapse": 1, "out_of_plane": 2}
    assert t["length_errors_m"] == {"tether 1": [20.0], "tether 2": [12.5, -15.0]}


def test_summary_interval_is_the_wilson_interval_of_the_counts():
    # 10 successes of 20: Wilson (1927) 95 % interval [0.2993, 0.7007] (Newcombe 1998, Table I)
    episodes = [
        {**record(success=i < 10, slack_step=-1 if i < 10 else 5), "episode_return": 0.0}
        for i in range(20)
    ]
    for e in episodes:
        e.update(slack_fraction=0.0, ripple=0.0, max_strain=0.0, final_length_error_m=0.0)
        e["first_actions"] = [[0.0, 0.0, 0.0]] * 3
    s = summarize(episodes)
    assert s["success_rate"] == 0.5
    assert s["success_ci95"] == pytest.approx([0.2993, 0.7007], abs=1e-4)
    assert s["failure_taxonomy"]["counts"]["slack_early"] == 10


def test_first_slack_step_is_the_step_v1_ends_at():
    """v1 ends an episode at its first slack substep: an independent record of that step."""
    env_id = "tether_env/Deploy-v1"
    sine = SineLawPolicy(gym.make(env_id))
    episodes, _ = run_episodes(env_id, sine, 4, HELD_OUT_SEED, trace=False)
    for e in episodes:
        assert e["termination_reason"] == "slack" and e["failure"].startswith("slack")
        assert e["first_slack_step"] == e["episode_steps"] - 1


def test_mean_first_actions_are_the_policy_on_the_start_states():
    env_id = "tether_env/Deploy-v2"
    env = gym.make(env_id, **SHORT)
    smooth = SmoothShapingPolicy(env)
    episodes, _ = run_episodes(env_id, smooth, 3, HELD_OUT_SEED, trace=False, **SHORT)
    first = [smooth.predict(env.reset(seed=HELD_OUT_SEED + i)[0])[0] for i in range(3)]
    mean = summarize(episodes)["mean_first_actions"]
    np.testing.assert_allclose(mean[0], np.mean(first, axis=0), rtol=1e-6)
    assert np.all(np.array(mean)[:, :3] < -0.5)  # the smooth law holds back the sine law's jump


def test_the_discounted_return_is_the_sum_of_discounted_rewards():
    """``gamma`` adds sum_k gamma^k r_k from the episode's start, against a hand loop over the
    same episode; gamma = 1 is the return; the undiscounted fields do not change."""
    env_id, gamma = "tether_env/Deploy-v2", 0.99
    env = gym.make(env_id, **SHORT)
    smooth = SmoothShapingPolicy(env)
    (plain,), _ = run_episodes(env_id, smooth, 1, HELD_OUT_SEED, trace=False, **SHORT)
    (ep,), _ = run_episodes(env_id, smooth, 1, HELD_OUT_SEED, False, gamma=gamma, **SHORT)
    (one,), _ = run_episodes(env_id, smooth, 1, HELD_OUT_SEED, False, gamma=1.0, **SHORT)
    obs, _ = env.reset(seed=HELD_OUT_SEED)
    total, k, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(smooth.predict(obs)[0])
        total += gamma**k * float(reward)
        k, done = k + 1, terminated or truncated
    assert k == ep["episode_steps"] > 100
    assert ep["discounted_return"] == pytest.approx(total, rel=1e-9)
    assert ep["discounted_return"] != pytest.approx(ep["episode_return"], rel=1e-3)
    assert one["discounted_return"] == pytest.approx(one["episode_return"], rel=1e-12)
    assert "discounted_return" not in plain
    assert {k: v for k, v in ep.items() if k != "discounted_return"} == plain
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(ValueError, match="gamma must lie in"):
            run_episodes(env_id, smooth, 1, HELD_OUT_SEED, False, gamma=bad, **SHORT)


class BatchSensitive:
    """The damper-free stand-in for a network whose rounding depends on the batch size: its
    action is a reel-rate offset that grows with the number of rows it is given."""

    def __init__(self) -> None:
        self.batches: list[int] = []

    def predict(self, obs, deterministic=True):
        self.batches.append(obs.shape[0])
        return np.full((obs.shape[0], 3), -0.02 * obs.shape[0], np.float32), None


def outcomes(episodes: list[dict]) -> list[tuple]:
    return [
        (e["seed"], e["is_success"], e["episode_return"], e["first_slack_step"]) for e in episodes
    ]


def test_episode_outcomes_do_not_depend_on_the_episode_count():
    env_id = "tether_env/Deploy-v2"
    policy = BatchSensitive()
    few, _ = run_episodes(env_id, policy, 3, HELD_OUT_SEED, False, chunk_size=4, **SHORT)
    many, _ = run_episodes(env_id, policy, 9, HELD_OUT_SEED, False, chunk_size=4, **SHORT)
    assert set(policy.batches) == {4}  # every batch, padded last chunks included, has 4 rows
    assert [e["seed"] for e in many] == list(range(HELD_OUT_SEED, HELD_OUT_SEED + 9))
    assert outcomes(few) == outcomes(many[:3])


def test_a_learned_policy_scores_episode_i_the_same_at_any_episode_count():
    from stable_baselines3 import PPO

    env_id = "tether_env/Deploy-v2"
    model = PPO("MlpPolicy", gym.make(env_id, **SHORT), seed=0, device="cpu")  # untrained
    seen: list[int] = []
    predict = model.predict

    def counting(obs, *args, **kwargs):
        seen.append(obs.shape[0])
        return predict(obs, *args, **kwargs)

    model.predict = counting
    # EVAL_CHUNK + 2 episodes straddle two chunks: a full one and a short one padded to size
    few, _ = run_episodes(env_id, model, 2, HELD_OUT_SEED, trace=False, **SHORT)
    more, _ = run_episodes(env_id, model, EVAL_CHUNK + 2, HELD_OUT_SEED, trace=False, **SHORT)
    tail, _ = run_episodes(env_id, model, 2, HELD_OUT_SEED + EVAL_CHUNK, trace=False, **SHORT)
    assert set(seen) == {EVAL_CHUNK}
    assert [e["seed"] for e in more] == list(range(HELD_OUT_SEED, HELD_OUT_SEED + EVAL_CHUNK + 2))
    assert outcomes(few) == outcomes(more[:2])  # the first two of a full chunk, or alone
    assert outcomes(tail) == outcomes(more[EVAL_CHUNK:])  # the short second chunk, or alone
    assert [e["first_actions"] for e in few] == [e["first_actions"] for e in more[:2]]


def test_chunk_size_is_checked():
    with pytest.raises(ValueError, match="chunk_size must be >= 1, got 0"):
        run_episodes("tether_env/Deploy-v2", BatchSensitive(), 2, HELD_OUT_SEED, chunk_size=0)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval")
    args = ["--env", "tether_env/Deploy-v0", "--policy", "damper", "--episodes", "6"]
    assert main([*args, "--paired", "damper", "sine", "--out", str(out), "-v", "0"]) == 0
    return out


def test_paired_counts_the_episodes_only_one_policy_wins(report):
    rows = json.loads((report / "results.json").read_text())["per_episode"]
    damper, sine = (
        np.array([e["is_success"] for e in rows[LABELS[name]]], bool) for name in ("damper", "sine")
    )
    paired = json.loads((report / "paired.json").read_text())
    c = paired["paired"]
    assert (c["a"], c["b"]) == (LABELS["damper"], LABELS["sine"]) and c["n"] == 6
    assert (c["only_a"], c["only_b"]) == (int(np.sum(damper & ~sine)), int(np.sum(~damper & sine)))
    assert c["success_a"] == damper.mean() and c["success_b"] == sine.mean()
    assert paired["seed_range"] == [HELD_OUT_SEED, HELD_OUT_SEED + 5]
    assert "--paired damper sine" in paired["command"]
    assert f"--out {report.name} " in paired["command"] and str(report) not in paired["command"]


def test_paired_names_must_be_scored_policies(tmp_path, capsys):
    args = ["--env", "tether_env/Deploy-v0", "--policy", "damper", "--episodes", "1"]
    with pytest.raises(SystemExit):
        main([*args, "--paired", "damper", "smooth", "--out", str(tmp_path / "x")])
    assert "--paired damper smooth: give two different --policy values" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def table_rows(text: str, header: str) -> list[list[str]]:
    """The body rows (cells) of the Markdown table whose header row starts with ``header``."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("| "):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_tables_have_a_row_per_policy_and_the_sine_law(report):
    table = (report / "results.md").read_text()
    rows = table_rows(table, "| policy | success [95 % CI]")
    assert [r[0] for r in rows] == ["open-loop sine law", "shaping + damper"]
    assert "final length error" in table


def test_the_taxonomy_table_matches_the_episodes(report):
    data = json.loads((report / "results.json").read_text())
    table = (report / "results.md").read_text()
    rows = {r[0]: r for r in table_rows(table, "| policy | failures")}
    for label, episodes in data["per_episode"].items():
        failed = [e for e in episodes if not e["is_success"]]
        taxonomy = data["summaries"][label]["failure_taxonomy"]
        assert taxonomy["failures"] == len(failed) == sum(taxonomy["counts"].values())
        assert rows[label][1] == f"{len(failed)} ({100 * len(failed) / 6:.1f} %)"
        for e in episodes:  # the per-step slack record agrees with the episode's tally
            assert (e["first_slack_step"] is None) == (e["slack_fraction"] == 0.0)
    sine = data["per_episode"]["open-loop sine law"]
    assert all(e["failure"] in ("slack_early", "slack_late") for e in sine)
    assert data["summaries"]["open-loop sine law"]["mean_first_actions"] == [[0.0] * 3] * 3
    assert table_rows(table, "| policy | step 0")[0][1:] == ["(+0.000, +0.000, +0.000)"] * 3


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
    assert not math.isnan(summary["success_ci95"][0])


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


def test_the_suite_prints_one_table_for_every_current_task(tmp_path, monkeypatch, capsys):
    """``--suite``: every registered task of the newest version (here cut to two ids), every
    baseline, one table; --env or --policy beside it are refused by name."""
    import train.reporting.baseline_table as suite
    from train.reporting.evaluate import main

    ids = suite.suite_ids()
    assert ids[0] == "tether_env/Deploy-v2" and "tether_env/StationKeep-v2" in ids
    assert "tether_env/ReconfigureStiff-v2" in ids
    assert all(i.endswith("-v2") for i in ids) and len(ids) == 7
    monkeypatch.setattr(suite, "suite_ids", lambda: ["tether_env/StationKeep-v2"])
    assert main(["--suite", "--episodes", "1", "--out", str(tmp_path)]) == 0
    table = capsys.readouterr().out
    for policy in ("open-loop sine law", "smooth open loop (1 - cos)", "shaping + damper"):
        assert f"| StationKeep-v2 | {policy} |" in table
    assert (tmp_path / "baseline_table.md").is_file()
    for extra in (["--env", "tether_env/Deploy-v2"], ["--policy", "sine"]):
        with pytest.raises(SystemExit):
            main(["--suite", *extra])
        assert f"drop {extra[0]}" in capsys.readouterr().err


def test_two_shipped_agents_of_one_algo_get_a_row_each():
    # Deploy-v2 ships ppo and decentralised_ppo, both PPO: the rows carry the shipped names
    # (labelled by algo, the second overwrote the first and the suite table lost a row)
    from train.reporting.evaluate import policies_to_score

    labels = list(policies_to_score("tether_env/Deploy-v2", ["ppo", "decentralised_ppo"]))
    assert labels[1:] == [
        "ppo (from scratch, shipped)",
        "decentralised_ppo (from scratch, shipped)",
    ]


def test_a_policy_given_twice_is_refused_before_any_episode(tmp_path):
    from train.reporting.evaluate import evaluate

    with pytest.raises(ValueError, match="would share the row label"):
        evaluate("tether_env/Deploy-v2", ["damper", "damper"], 2, 0, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_on_another_tether_the_baselines_are_told_it_and_bad_values_are_refused(tmp_path, capsys):
    """``--stiffness C`` (cheap half): the baselines are built for C; a C <= 0 and --suite with
    it are refused by name before any episode runs."""
    from train.reporting.evaluate import policies_to_score

    scored = policies_to_score("tether_env/Deploy-v2", ["damper"], env_kwargs={"stiffness_m": 3e6})
    assert scored[LABELS["damper"]].task.stiffness_m == 3e6
    assert (
        policies_to_score("tether_env/Deploy-v2", ["damper"])[LABELS["damper"]].task.stiffness_m
        == 1e6
    )
    for bad in (["--stiffness", "0"], ["--suite", "--stiffness", "1e6"]):
        with pytest.raises(SystemExit):
            main([*bad, "--out", str(tmp_path / "refused")])
    err = capsys.readouterr().err
    assert "--stiffness: must be a number > 0, got '0'" in err
    assert "drop --stiffness" in err


@pytest.mark.slow  # two episodes at C = 1e8 on a 1 deg step: ~10x the integration substeps
def test_on_another_tether_the_episodes_draw_it_and_the_damper_is_told_it(tmp_path):
    """``--stiffness C``: the episodes run on C with the task's spread, the damper's feedback uses
    C, the report and record name it. Deploy-v2 at C = 1e8 (its 1 deg step) slackens the damper;
    the same seeds on Deploy-v2's own tether do not."""
    args = ["--env", "tether_env/Deploy-v2", "--policy", "damper", "--episodes", "2", "-v", "0"]
    assert main([*args, "--out", str(tmp_path / "stiff"), "--stiffness", "1e8"]) == 0
    assert main([*args, "--out", str(tmp_path / "own")]) == 0
    stiff = json.loads((tmp_path / "stiff" / "results.json").read_text())
    own = json.loads((tmp_path / "own" / "results.json").read_text())
    assert stiff["env_kwargs"] == {"stiffness_m": 1e8} and "env_kwargs" not in own
    damper = LABELS["damper"]
    assert stiff["summaries"][damper]["success_rate"] == 0.0
    assert own["summaries"][damper]["success_rate"] == 1.0
    assert (
        "### tether_env/Deploy-v2 with C = 1e+08 m: 2 held-out episodes"
        in (tmp_path / "stiff" / "results.md").read_text()
    )
