"""The compiled batched reset (tether_env.envs.reset) against the Python path row by row."""

from __future__ import annotations

from dataclasses import fields

import gymnasium as gym
import numpy as np
import pytest

import tether_env  # noqa: F401
from tether_env.envs import reset
from tether_env.envs.batch import EpisodeBatch, row_constants
from tether_env.envs.config import TaskConfig, sample_scenario

IDS = ("tether_env/Deploy-v2", "tether_env/Retrieve-v2", "tether_env/DeployStiff-v0")


def _task(env_id: str, **kwargs) -> TaskConfig:
    return gym.make(env_id, **kwargs).unwrapped.task


def _assert_batches_equal(a: EpisodeBatch, b: EpisodeBatch) -> None:
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "scenarios":
            assert x == y
        else:
            np.testing.assert_array_equal(x, y, err_msg=f.name)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("action_mode", ["hold", "value_slope"])
def test_batched_reset_is_sample_scenario_then_reset_row_bit_for_bit(env_id, action_mode):
    task = _task(env_id, action_mode=action_mode)
    n = 8
    python, compiled = EpisodeBatch.allocate(n, task), EpisodeBatch.allocate(n, task)
    rngs_a = [np.random.default_rng(100 + i) for i in range(n)]
    rngs_b = [np.random.default_rng(100 + i) for i in range(n)]
    for rows in (np.arange(n), np.array([1, 5, 6]), np.array([], dtype=np.int64), np.array([7])):
        for i in rows:
            python.reset_row(int(i), sample_scenario(rngs_a[i], task, None), task)
        compiled.reset_rows(rows, rngs_b, task)
        _assert_batches_equal(python, compiled)
    # the generators are left where sample_scenario leaves them
    assert [r.random() for r in rngs_a] == [r.random() for r in rngs_b]


def test_row_constants_are_the_compiled_rows():
    task = _task("tether_env/Deploy-v2")
    batch = EpisodeBatch.allocate(3, task)
    batch.reset_rows(np.arange(3), [np.random.default_rng(i) for i in range(3)], task)
    for i in range(3):
        np.testing.assert_array_equal(row_constants(batch.scenarios[i], task), batch.prm[i])


def test_scenario_rows_round_trip():
    task = _task("tether_env/Retrieve-v2")
    scenario = sample_scenario(np.random.default_rng(3), task, None)
    assert reset.scenario_of(reset.scenario_row(scenario).tolist(), task) == scenario


def test_a_draw_failing_validation_raises_as_sample_scenario_does():
    """A tilt draw beyond the out-of-plane limit goes to the Python path, which raises."""
    task = _task("tether_env/Deploy-v2", tilt_std_deg=1e3)
    seed = 0  # |tilt| < 30 deg has probability 2 % at this spread; seed 0 draws beyond it
    with pytest.raises(ValueError, match="tilt_deg"):
        sample_scenario(np.random.default_rng(seed), task, None)
    batch = EpisodeBatch.allocate(1, task)
    with pytest.raises(ValueError, match="tilt_deg"):
        batch.reset_rows(np.array([0]), [np.random.default_rng(seed)], task)
