"""Soak of the native vector env (benchmarks/soak.py): random actions and random reset options
on every v2 id; nothing non-finite, no reset raising, resident memory flat. The default suite
runs a short soak of the default id and checks the soak's parts; the slow suite runs 10^6 env
steps of every v2 id."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.soak import (
    RSS_GROWTH_LIMIT,
    V2_IDS,
    non_finite_infos,
    random_options,
    soak,
)
from tether_env import DEFAULT_ENV_ID
from tether_env._registration import ENV_KWARGS
from tether_env.envs.config import OPTION_KEYS, sample_scenario
from tether_env.envs.interface import make_task

SLOW_SOAK_STEPS = 1_000_000


@pytest.mark.parametrize("env_id", V2_IDS)
def test_every_random_option_set_is_a_valid_reset(env_id):
    """The soak's options are valid ones: a reset that raises on them is a finding, not noise
    (checked without stepping: the scenario each option set gives is accepted)."""
    task = make_task(ENV_KWARGS[env_id])
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(300):
        options = random_options(rng, task)
        seen |= set(options)
        sample_scenario(rng, task, options)
    assert seen == set(OPTION_KEYS)


def test_non_finite_infos_are_found_where_their_mask_is_set():
    infos = {"a": np.array([1.0, np.nan]), "_a": np.array([True, False]), "b": np.array([np.inf])}
    assert non_finite_infos(infos) == ["b"]
    infos["_a"][1] = True
    assert non_finite_infos(infos) == ["a", "b"]


def test_a_short_soak_of_the_default_id():
    result = soak(DEFAULT_ENV_ID, steps=8_192, num_envs=16)
    assert result.ok, result.line()
    assert result.steps == 8_192 and not result.failures


@pytest.mark.slow
@pytest.mark.parametrize("env_id", V2_IDS)
def test_a_million_steps_of_every_v2_id(env_id):
    result = soak(env_id, steps=SLOW_SOAK_STEPS, num_envs=64)
    print(result.line())
    assert not result.failures, result.line()
    assert result.episodes > 0 and result.resets_with_options > 0, result.line()
    assert result.rss_growth_bytes < RSS_GROWTH_LIMIT, result.line()
