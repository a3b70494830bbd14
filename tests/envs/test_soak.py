"""Long random-action soak: no NaN, no exception, episodes as long as their scenario allows, no
memory growth (in the resident set size, which counts every allocation: Python's, numba's and
the compiled code's, not only those made through Python's allocator as tracemalloc does)."""

import mmap
import os

import gymnasium as gym
import numpy as np
import pytest

from benchmarks.soak import RSS_GROWTH_LIMIT, resident_bytes
from tests.envs.conftest import ALL_IDS
from tether_env.envs import tasks
from tether_env.envs.config import episode_steps

# Versions that run on through slack (v0, v2) reach the horizon or collapse after hundreds of
# steps (a step soak; the stiff ids' episodes are ~3000-10000 steps long); in v1 random actions
# end an episode at the first slack substep within 1-3 steps (measured: mean 1.0-2.7, at most 18),
# so its steps are mostly resets (a reset soak, ~1 ms each).
SOAK_STEPS = {False: 30_000, True: 5_000}  # by ENDS_AT_SLACK
# the mean episode length random actions give in a version that ends at slack: at most this many
RANDOM_SLACK_EPISODE_STEPS = 10
# The memory probe and limit are the soak script's (benchmarks/soak.py). Measured growth after
# the first tenth of this soak: 0-4 kB. 1 MB is ~40 bytes per step of a step soak or ~200 bytes
# per reset of a reset soak: a leaked array, Scenario or info per step or episode shows (once it
# has used up the free heap that earlier tests left in the process).


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="the peak is no probe")
def test_resident_size_resolves_the_growth_limit():
    """The soak's probe sees memory that no Python allocator hands out: 2x RSS_GROWTH_LIMIT of
    fresh anonymous pages, once written, show in full (freed heap memory that a later allocation
    reuses would not, so the probe is made of new pages)."""
    size, page = 2 * RSS_GROWTH_LIMIT, mmap.PAGESIZE
    before = resident_bytes()
    with mmap.mmap(-1, size) as pages:
        for offset in range(0, size, page):
            pages[offset] = 1
        grown = resident_bytes() - before
    assert grown >= size - 2 * page, grown


# The default suite soaks the current task (a step soak) and a v1 id (a reset soak), the two
# cheapest (~1.5 s each on a loaded core); every id soaks in the slow suite.
FAST_SOAK_IDS = ("tether_env/Deploy-v2", "tether_env/Deploy-v1")
SOAK_IDS = [
    env_id if env_id in FAST_SOAK_IDS else pytest.param(env_id, marks=pytest.mark.slow)
    for env_id in ALL_IDS
]


@pytest.mark.parametrize("env_id", SOAK_IDS)
def test_random_action_soak(env_id):
    env = gym.make(env_id)
    task = env.unwrapped.task
    ends_at_slack = tasks.task_module(task.version).ENDS_AT_SLACK
    steps = SOAK_STEPS[ends_at_slack]
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, task.action_dim))
    env.reset(seed=0)
    lengths, reasons, length, baseline = [], [], 0, None
    for k in range(steps):
        obs, reward, term, trunc, info = env.step(actions[k])
        length += 1
        if not (np.all(np.isfinite(obs)) and np.isfinite(reward)):
            raise AssertionError(f"non-finite output at step {k}")
        if term or trunc:
            limit = episode_steps(env.unwrapped.scenario, task)
            assert info["episode_steps"] == length <= limit, (info["episode_steps"], length, limit)
            if info["termination_reason"] == "horizon":  # the horizon is the scenario's
                assert length >= limit - 2, (length, limit)
            lengths.append(length)
            reasons.append(info["termination_reason"])
            length = 0
            env.reset()
        if k == steps // 10:
            baseline = resident_bytes()
    growth = resident_bytes() - baseline
    assert lengths, "no episode ended"
    if ends_at_slack:
        assert np.mean(lengths) <= RANDOM_SLACK_EPISODE_STEPS, np.mean(lengths)
        assert "horizon" not in reasons and "slack" in reasons
    assert growth < RSS_GROWTH_LIMIT, growth
