"""Over-sampled starts (``train.envs.TruncatedStarts``): the cut sub-envs end each episode after
``steps`` steps as a time-limit truncation that SB3 bootstraps, start a fresh episode from their
own generator, and leave the other sub-envs' episodes untouched."""

from __future__ import annotations

import numpy as np
import pytest

from tether_env.envs.config import sample_scenario
from tether_env.envs.sb3 import TetherSB3VecEnv
from train.envs import SpawnedSeeds, TruncatedStarts

ENV_ID = "tether_env/Deploy-v2"
N, CUT, STEPS = 4, 2, 5


def _env(wrap: bool):
    venv = SpawnedSeeds(TetherSB3VecEnv(ENV_ID, num_envs=N))
    venv.seed(11)
    return TruncatedStarts(venv, share=CUT / N, steps=STEPS) if wrap else venv


def _actions(steps: int) -> np.ndarray:
    return np.random.default_rng(3).uniform(-0.3, 0.3, size=(steps, N, 3)).astype(np.float32)


def test_cut_rows_truncate_every_steps_and_others_run_on_unchanged():
    cut, plain = _env(True), _env(False)
    obs_cut, obs_plain = cut.reset(), plain.reset()
    assert np.array_equal(obs_cut, obs_plain)
    for k, a in enumerate(_actions(3 * STEPS)):
        obs_cut, r_cut, d_cut, i_cut = cut.step(a)
        obs_plain, r_plain, d_plain, _ = plain.step(a)
        due = (k + 1) % STEPS == 0
        # rows CUT.. are the plain env's rows, bit for bit
        assert np.array_equal(obs_cut[CUT:], obs_plain[CUT:])
        assert np.array_equal(r_cut[CUT:], r_plain[CUT:])
        assert not d_cut[CUT:].any() and not d_plain.any()
        assert np.array_equal(d_cut[:CUT], np.full(CUT, due))
        if k < STEPS:  # a cut row's first episode is the plain env's until it is cut
            assert np.array_equal(r_cut[:CUT], r_plain[:CUT])
        for i in range(CUT):
            info = i_cut[i]
            if not due:
                assert "terminal_observation" not in info
                continue
            assert info["TimeLimit.truncated"] is True and info["is_success"] is False
            if k == STEPS - 1:  # the cut episode's true last observation is handed over
                assert np.array_equal(info["terminal_observation"], obs_plain[i])
            # and the row already shows the fresh episode's first observation
            assert not np.array_equal(obs_cut[i], info["terminal_observation"])


def test_fresh_episode_after_a_cut_is_drawn_from_the_rows_generator():
    """After the cut, row i's new episode is the next scenario of row i's own stream: the same as
    the episode a plain env starts for that row once its first episode ends."""
    cut = _env(True)
    cut.reset()
    adapter = cut.unwrapped
    rng_state = adapter.venv._rngs[0].bit_generator.state
    for a in _actions(STEPS):
        cut.step(a)
    fresh = adapter.venv._batch.scenarios[0]
    replay = np.random.Generator(np.random.PCG64())
    replay.bit_generator.state = rng_state
    assert fresh == sample_scenario(replay, adapter.venv.task, None)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"share": 0.0, "steps": 64}, r"truncated_starts.share must lie in \(0, 1\).*got 0.0"),
        ({"share": 1.0, "steps": 64}, r"truncated_starts.share must lie in \(0, 1\).*got 1.0"),
        ({"share": 0.1, "steps": 64}, r"round\(share x 4\) = 0"),
        ({"share": 0.5, "steps": 0}, r"truncated_starts.steps must be >= 1, got 0"),
    ],
)
def test_bad_settings_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TruncatedStarts(SpawnedSeeds(TetherSB3VecEnv(ENV_ID, num_envs=N)), **kwargs)
