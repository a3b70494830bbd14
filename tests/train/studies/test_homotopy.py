"""Learnability: along the straight path from the zero action (the sine law) to each baseline,
a = alpha x baseline(obs), the v2 return rises, with no plateau on [0, 0.6]."""

import re
from argparse import ArgumentTypeError

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from train.studies.homotopy import (
    PathPoint,
    main,
    path_returns,
    reward_entry,
    rise_report,
    table,
)

ALPHAS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)


# Every path row of the table runs in the slow suite; the default suite keeps one. The third
# entry is the end of the graded stretch: on Reconfigure-v2 the damper's path has reached 37.3 of
# its 43.5 by alpha = 0.4 (the sine law: -1306.1, 24 episodes, measured 2026-12-20); its later
# steps rise 4.4 and 1.4, below 0.5 % of the total rise: the path saturates, it has no plateau
# at the start, so it is graded on [0, 0.4] (and non-decreasing throughout). StationKeep-v2's
# damper path likewise: -538.3, 26.2, 30.2, 31.3, 31.9, 32.1 (24 episodes, 2026-12-20).
# ReconfigureStiff-v2 (24 episodes of ~8900 steps, 2026-12-20; ~45 s of CPU per path): the smooth
# path -5668.8, -5462.3, -5129.8, -4604.0, -3669.9, -199.6 and the damper's -5668.8, -1161.6,
# -332.5, -147.0, -59.6, 43.9, both graded on [0, 0.6].
PATH_ROWS = [
    ("smooth", "tether_env/Deploy-v2", 0.6),
    pytest.param("damper", "tether_env/Deploy-v2", 0.6, marks=pytest.mark.slow),
    pytest.param("smooth", "tether_env/Retrieve-v2", 0.6, marks=pytest.mark.slow),
    pytest.param("damper", "tether_env/Retrieve-v2", 0.6, marks=pytest.mark.slow),
    pytest.param("smooth", "tether_env/Reconfigure-v2", 0.6, marks=pytest.mark.slow),
    pytest.param("damper", "tether_env/Reconfigure-v2", 0.4, marks=pytest.mark.slow),
    pytest.param("smooth", "tether_env/ReconfigureStiff-v2", 0.6, marks=pytest.mark.slow),
    pytest.param("damper", "tether_env/ReconfigureStiff-v2", 0.6, marks=pytest.mark.slow),
    # station keeping has no shaping (nothing changes): its smooth law is the zero action
    pytest.param("damper", "tether_env/StationKeep-v2", 0.4, marks=pytest.mark.slow),
]


@pytest.mark.parametrize(("path", "env_id", "upto"), PATH_ROWS)
def test_the_v2_return_rises_along_the_path_from_the_zero_action(env_id, path, upto):
    points = path_returns(env_id, path, ALPHAS, episodes=24)
    monotone, graded, total = rise_report(points, min_step_share=0.005, upto=upto)
    assert total > 0.0
    assert monotone, table(env_id, {path: points})
    assert graded, table(env_id, {path: points})


def _points(returns):
    return [PathPoint(a, r, 1.0, 0.0, 0.0) for a, r in zip(ALPHAS, returns, strict=True)]


def test_rise_report_flags_a_dip_and_a_plateau():
    assert rise_report(_points([0, 10, 20, 30, 40, 50]))[:2] == (True, True)
    assert rise_report(_points([0, -10, 20, 30, 40, 50]))[:2] == (False, False)  # v1's dip
    assert rise_report(_points([0, 0, 0, 0.1, 40, 50]))[:2] == (True, False)  # v1's plateau
    assert rise_report(_points([0, 10, 20, 30, 40, 50]))[2] == 50


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="path must be one of"):
        path_returns("tether_env/Deploy-v2", "pid")
    with pytest.raises(ValueError, match="episodes must be >= 1"):
        path_returns("tether_env/Deploy-v2", "smooth", episodes=0)


def test_the_hold_path_runs_from_the_sine_laws_lengths_to_the_damper():
    """``shaping_scale`` s: the smooth law at s = 0 is the sine law (its offset stays 0) and s = 1
    is the default bit for bit; the damper at s = 0 keeps its feedback. The hold path's end
    points are those policies, with the discounted return alongside."""
    env_id = "tether_env/Deploy-v2"
    env = gym.make(env_id).unwrapped
    obs, _ = env.reset(seed=4_000_000)
    sine = SineLawPolicy(env)
    for _ in range(40):
        a0 = SmoothShapingPolicy(env, shaping_scale=0.0).predict(obs)[0]
        np.testing.assert_array_equal(a0, sine.predict(obs)[0])
        np.testing.assert_array_equal(
            ShapingDamperPolicy(env, shaping_scale=1.0).predict(obs)[0],
            ShapingDamperPolicy(env).predict(obs)[0],
        )
        obs = env.step(a0)[0]
    feedback = ShapingDamperPolicy(env, shaping_scale=0.0).predict(obs)[0]
    assert np.any(feedback != 0.0)  # the strain feedback stays on the sine law's lengths
    damper = path_returns(env_id, "damper", (1.0,), episodes=2)
    hold = path_returns(env_id, "hold", (0.0, 1.0), episodes=2, gamma=0.995)
    assert hold[1].return_mean == damper[0].return_mean
    assert hold[1].success_rate == 1.0 > hold[0].success_rate
    assert hold[1].discounted_mean < hold[1].return_mean  # a positive return, discounted
    text = table(env_id, {"hold": hold}, gamma=0.995)
    assert "| hold, γ = 0.995 |" in text and "| hold, γ = 0.995: rises |" in text
    with pytest.raises(ValueError, match="shaping_scale must be finite"):
        ShapingDamperPolicy(env, shaping_scale=float("inf"))


def test_reward_entries_and_the_discount_are_checked(capsys):
    assert reward_entry("shaping_gamma=0.9995") == ("shaping_gamma", 0.9995)
    assert reward_entry("shaping_gamma=None") == ("shaping_gamma", None)
    for bad, words in (
        ("final_length", "expected NAME=VALUE"),
        ("=3", "expected NAME=VALUE"),
        ("collapse=big", "expected a number, got 'big'"),
        ("collapse=inf", "must be a finite number, got 'inf'"),
    ):
        with pytest.raises(ArgumentTypeError, match=re.escape(words)):
            reward_entry(bad)
    with pytest.raises(SystemExit):
        main(["--env", "tether_env/Deploy-v2", "--gamma", "1.5"])
    assert "--gamma: must lie in (0, 1], got 1.5" in capsys.readouterr().err
    # an unknown weight is refused in one line before any episode runs
    with pytest.raises(SystemExit):
        main(["--env", "tether_env/Deploy-v2", "--path", "hold", "--reward", "lenght=3"])
    err = capsys.readouterr().err
    assert "unknown reward weight(s) ['lenght']" in err and "Traceback" not in err
