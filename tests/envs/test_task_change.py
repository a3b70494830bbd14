"""Assigning a new task to an env (a scenario curriculum does, between resets) applies all of it:
scenario draws, row constants, reward weights and the ripple history's length, in the compiled
reset and in the Python path of reset options alike; a task that changes the spaces is refused.
Oracle: an env made with that task from the start."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

from tether_env.envs import TetherFormationEnv
from tether_env.envs.tasks import RewardWeights
from tether_env.envs.vector_env import TetherFormationVectorEnv

RETRIEVE = dict(gym.spec("tether_env/Retrieve-v2").kwargs)
LONG_TAU = {"duration_orbits_range": (6.0, 8.0)}


def _episode_end_info(env, seed: int, options=None) -> dict:
    env.reset(seed=seed, options=options)
    zero = np.zeros(env.action_space.shape)
    while True:
        _, _, terminated, _, info = env.step(zero)
        if terminated:
            return info


def _vector_end_infos(venv, seed: int) -> list[dict]:
    """The end-of-episode info of each row's first episode (zero action, next_step mode), with
    the per-step ripple terms of the step infos (``reward_ripple``) of that episode."""
    venv.reset(seed=seed)
    out: list = [None] * venv.num_envs
    terms: list[list] = [[] for _ in range(venv.num_envs)]
    zero = np.zeros(venv.action_space.shape)
    while any(x is None for x in out):
        _, _, terminated, _, infos = venv.step(zero)
        for i in range(venv.num_envs):
            if out[i] is None:
                terms[i].append(infos["reward_ripple"][i])
        for i in np.flatnonzero(terminated):
            if out[i] is None:
                out[i] = {k: infos[k][i] for k in ("ripple", "episode_steps", "is_success")}
                out[i]["ripple_terms"] = np.array(terms[i])
    return out


def test_vector_env_median_ripple_under_a_long_tau_curriculum():
    """Defect 1: under a tau curriculum of (6, 8) orbits the compiled reset kept the history at
    the task's 1082 steps, so the median ripple came from a truncated slice of an episode of
    ~3000 steps. The vector env given the long task after construction must report each row's
    median ripple as a single env made with that task from the start."""
    venv = TetherFormationVectorEnv(2, **RETRIEVE)
    venv.task = replace(venv.task, **LONG_TAU)  # as TaskCurriculum's set_attr("task", ...)
    got = _vector_end_infos(venv, seed=5)
    for i, row in enumerate(got):
        ref = _episode_end_info(TetherFormationEnv(**RETRIEVE, **LONG_TAU), seed=5 + i)
        assert row["episode_steps"] == ref["episode_steps"] > 2 * 1082
        assert row["ripple"] == ref["ripple"], (i, row, ref)
        # and the median of the per-step ripples: the v2 term is -w min(rho, cap) / cap with w =
        # cap = 1 on the soft task, so -reward_ripple is rho itself while rho < cap
        rho = -row["ripple_terms"]
        assert rho.size == row["episode_steps"] and rho.max() < 1.0
        assert row["ripple"] == np.median(rho)


@pytest.mark.parametrize("options", [None, {"nominal": True}])
def test_single_env_task_swap_equals_an_env_made_with_the_task(options):
    """Compiled reset (no options) and Python path (options): the swapped env plays the episode
    of an env made with the new task, rewards included (its weights, not the old ones)."""
    new = {**LONG_TAU, "reward": {"ripple": 0.5, "effort": 0.1}}
    env = TetherFormationEnv(**RETRIEVE)
    env.task = TetherFormationEnv(**RETRIEVE, **new).task
    ref = TetherFormationEnv(**RETRIEVE, **new)
    rng = np.random.default_rng(0)
    for e in (env, ref):
        e.reset(seed=11, options=options)
    for _ in range(3500):
        action = rng.uniform(-1, 1, 3)
        a, b = env.step(action), ref.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4] and sorted(a[4]) == sorted(b[4])
        for key in a[4]:
            np.testing.assert_array_equal(a[4][key], b[4][key], err_msg=key)
        if a[2]:
            break
    assert a[2] and a[4]["episode_steps"] > 2 * 1082  # the long episode ran to its end


def test_vector_env_task_swap_applies_the_new_weights():
    new = {"reward": {"ripple": 0.5, "first_slack": 10.0}}
    venv = TetherFormationVectorEnv(2, **RETRIEVE)
    venv.task = TetherFormationVectorEnv(1, **RETRIEVE, **new).task
    ref = TetherFormationVectorEnv(2, **RETRIEVE, **new)
    venv.reset(seed=3), ref.reset(seed=3)
    zero = np.zeros(venv.action_space.shape)
    for _ in range(200):
        a, b = venv.step(zero), ref.step(zero)
        np.testing.assert_array_equal(a[1], b[1])
        np.testing.assert_array_equal(a[4]["reward_ripple"], b[4]["reward_ripple"])


def test_a_task_that_changes_the_spaces_is_refused():
    env = TetherFormationEnv(**RETRIEVE)
    with pytest.raises(ValueError, match=r"task: the new task changes the spaces .*\(39, 3\) to "
                       r"\(42, 6\).*action_mode 'hold' -> 'value_slope'"):  # fmt: skip
        env.task = replace(env.task, action_mode="value_slope")
    with pytest.raises(ValueError, match=r"changes the spaces .*version 2 -> 0"):
        env.task = replace(env.task, version=0, reward=RewardWeights.for_version(0))
    with pytest.raises(TypeError, match="task must be a TaskConfig, got dict"):
        env.task = {"duration_orbits_range": (6.0, 8.0)}
    assert env.task.action_mode == "hold" and env.task.version == 2  # unchanged
    venv = TetherFormationVectorEnv(2, **RETRIEVE)
    with pytest.raises(ValueError, match="changes the spaces"):
        venv.task = replace(venv.task, action_mode="value_slope")  # refused at the assignment
    assert venv.task.action_mode == "hold"
    obs, _ = venv.reset(seed=0)  # and the env goes on with its own task
    assert obs.shape == (2, 39)
