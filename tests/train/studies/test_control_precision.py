"""``python -m train.control_precision``: the classical laws acting every k control steps or
with white noise on their actions."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy
from tether_env.evaluation import run_episodes
from train.studies.control_precision import HeldNoisyPolicy, law_for, main

ENV = "tether_env/Deploy-v2"


class Counting:
    """A policy whose action is the number of calls so far (in every entry)."""

    def __init__(self) -> None:
        self.calls = 0

    def predict(self, observation, deterministic=True):
        self.calls += 1
        return np.full((observation.shape[0], 3), float(self.calls) / 10), None


def test_a_held_action_is_recomputed_every_kth_step_only():
    inner = Counting()
    held = HeldNoisyPolicy(inner, 3)
    obs = np.zeros((2, 5))
    seen = [held.predict(obs)[0][0, 0] for _ in range(7)]
    assert seen == pytest.approx([0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.3]) and inner.calls == 3


def test_the_noise_has_the_std_asked_for_and_repeats_with_its_seed():
    def draws(seed):
        noisy = HeldNoisyPolicy(Counting(), 1, 0.01, np.random.default_rng(seed))
        return np.concatenate([noisy.predict(np.zeros((500, 5)))[0] for _ in range(4)])

    base = np.repeat([0.1, 0.2, 0.3, 0.4], 500)[:, None]
    deviation = draws(5) - base
    assert np.std(deviation) == pytest.approx(0.01, rel=0.05) and abs(deviation.mean()) < 1e-3
    assert np.array_equal(draws(5), draws(5)) and not np.array_equal(draws(5), draws(6))


def test_no_hold_and_no_noise_is_the_law_itself():
    law = ShapingDamperPolicy(gym.make(ENV).unwrapped)
    held, _ = run_episodes(ENV, law_for(ENV, "damper"), 2, 77, trace=False, chunk_size=2)
    plain, _ = run_episodes(ENV, law, 2, 77, trace=False, chunk_size=2)
    assert [e["episode_return"] for e in held] == [e["episode_return"] for e in plain]


def test_a_longer_hold_computes_the_rates_for_the_longer_interval():
    step = gym.make(ENV).unwrapped.task.control_interval_rad
    assert law_for(ENV, "smooth", 4).policy.dtheta == pytest.approx(4 * step)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"hold": 0}, "hold must be an integer >= 1"),
        ({"hold": 1.5}, "hold must be an integer >= 1"),
        ({"noise": -0.1}, "noise must be a finite std >= 0"),
        ({"noise": float("nan")}, "noise must be a finite std >= 0"),
        ({"noise": 0.1}, "noise > 0 needs rng"),
    ],
)
def test_bad_settings_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        HeldNoisyPolicy(Counting(), **kwargs)


def test_the_cli_writes_a_table_and_a_record(tmp_path, capsys):
    out = tmp_path / "precision"
    argv = ["--env", ENV, "--holds", "1", "2", "--noise", "0", "0.5", "--episodes", "2"]
    assert main([*argv, "--out", str(out)]) == 0
    record = json.loads((out / "results.json").read_text())
    cases = [(r["law"], r["hold"], r["noise"]) for r in record["rows"]]  # (1, 0) once
    assert cases == [
        (law, k, s) for law in ("smooth", "damper") for k, s in ((1, 0), (2, 0), (1, 0.5))
    ]
    for r in record["rows"]:
        assert sum(r["failures"].values()) == round(2 * (1 - r["success_rate"]))
    damper_noisy = record["rows"][-1]
    assert damper_noisy["success_rate"] == 0.0  # half the action range of noise ruins Deploy-v2
    assert "| damper | 2 | 0 |" in capsys.readouterr().out
    for bad in (["--holds", "0"], ["--noise", "-1"], ["--holds", "--noise"]):
        with pytest.raises(SystemExit):
            main(["--env", ENV, *bad])


def test_on_another_tether_the_laws_are_told_its_stiffness_and_bad_values_are_refused(capsys):
    soft = law_for(ENV, "damper", stiffness_m=2.0e6).policy
    assert soft.task.stiffness_m == 2.0e6
    assert law_for(ENV, "damper").policy.task.stiffness_m == 1.0e6  # Deploy-v2's own
    for bad, shown in (("0", "0.0"), ("-1e6", "-1000000.0"), ("nan", "nan")):
        with pytest.raises(SystemExit):
            main(["--env", ENV, "--holds", "1", f"--stiffness={bad}"])
        assert f"--stiffness must be a stiffness C > 0 [m], got {shown}" in capsys.readouterr().err


@pytest.mark.slow  # two episodes at C = 1e8 on a 1 deg step: ~10x the integration substeps
def test_on_another_tether_the_episodes_draw_its_stiffness(tmp_path, capsys):
    """``--stiffness C``: the episodes run on C (with the task's spread) and the table and
    record name it. Deploy-v2's damper fails with C = 1e8 at Deploy-v2's 1 deg control step."""
    out = tmp_path / "stiff"
    argv = ["--env", ENV, "--holds", "1", "--noise", "--episodes", "2", "--stiffness", "1e8"]
    assert main([*argv, "--out", str(out)]) == 0
    record = json.loads((out / "results.json").read_text())
    assert record["stiffness_m"] == 1e8
    assert [r["success_rate"] for r in record["rows"]] == [0.0, 0.0]
    assert f"### {ENV} with C = 1e+08 m:" in capsys.readouterr().out
