"""What each satellite observes and sets: every field classified, the columns by tether
topology, and the maps between single-env and per-satellite arrays inverse to each other."""

from __future__ import annotations

import numpy as np
import pytest

import tether_env
from tether_env.envs import TaskConfig, core
from tether_env.envs.interface import make_task
from tether_env.multiagent import satellites
from tether_env.physics.layout import Layout
from tether_env.physics.topology import TETHER_ENDS

TASKS = [
    TaskConfig.for_version(version, action_mode=mode)
    for version in (0, 1, 2)
    for mode in ("hold", "value_slope")
]


def test_each_satellite_reels_the_tether_that_leaves_it_and_sees_the_one_that_arrives():
    assert satellites.REELED_TETHER == (0, 1, 2)  # tether 1: sats 1-2, 2: 2-3, 3: 3-1
    assert satellites.ARRIVING_TETHER == (2, 0, 1)
    for i in range(3):
        assert TETHER_ENDS[satellites.REELED_TETHER[i]][0] == i
        assert TETHER_ENDS[satellites.ARRIVING_TETHER[i]][1] == i


@pytest.mark.parametrize("task", TASKS, ids=lambda t: f"v{t.version}-{t.action_mode}")
def test_the_local_columns_follow_each_field_s_scope(task):
    single = satellites.single_layout(task)
    local = satellites.local_layout(task)
    index = satellites.local_index(task)
    assert single.size == core.obs_size(task.action_dim, task.version)
    assert index.shape == (3, local.size) and not index.flags.writeable
    for i in range(3):
        own, arriving = satellites.REELED_TETHER[i], satellites.ARRIVING_TETHER[i]
        for name in single:
            scope = satellites.FIELD_SCOPE[name]
            start = single[name].start
            if scope == "central":
                assert name not in local
                assert not set(range(start, single[name].stop)) & set(index[i])
                continue
            got = index[i][local[name]].tolist()
            if scope == "shared":
                assert got == list(range(start, single[name].stop))
            elif scope == "tethers":
                assert got == [start + own, start + arriving]
            else:  # the reel's: per group of three (prev_action's values, then slopes)
                groups = range(start, single[name].stop, 3)
                assert got == [g + own for g in groups]


def test_every_registered_id_has_every_field_classified():
    for env_id in tether_env.ENV_IDS:
        import gymnasium as gym

        task = make_task(dict(gym.spec(env_id).kwargs))
        assert satellites.local_layout(task).size > 0
    with pytest.raises(NotImplementedError, match=r"field\(s\) \['wind'\] of Probe"):
        satellites._check_classified(Layout("Probe", [("strain", 3), ("wind", 1)]))


@pytest.mark.parametrize("task", TASKS, ids=lambda t: f"v{t.version}-{t.action_mode}")
def test_the_maps_are_inverse_to_each_other(task):
    rng = np.random.default_rng(0)
    n_obs = satellites.single_layout(task).size
    obs = rng.normal(size=(5, n_obs)).astype(np.float32)
    local = satellites.local_observations(obs, task)
    assert local.shape == (5, 3, satellites.local_layout(task).size) and local.dtype == np.float32
    for i in range(3):
        full = satellites.embed_local(local[:, i], i, task)
        seen = np.zeros(n_obs, dtype=bool)
        seen[satellites.local_index(task)[i]] = True
        np.testing.assert_array_equal(full[:, seen], obs[:, seen])
        assert np.isnan(full[:, ~seen]).all()
    action = rng.uniform(-1, 1, (5, task.action_dim))
    per = satellites.local_actions(action, task)
    assert per.shape == (5, 3, task.action_dim // 3)
    np.testing.assert_array_equal(satellites.joint_action(per, task), action)
    np.testing.assert_array_equal(per[:, 1, 0], action[:, 1])  # satellite 2 reels tether 2
    rows = satellites.agent_rows(obs, task)
    assert rows.shape == (15, satellites.agent_row_size(task))
    np.testing.assert_array_equal(rows[4, : local.shape[-1]], local[1, 1])  # formation 1, sat 2
    np.testing.assert_array_equal(rows[4, local.shape[-1] :], [0, 1, 0])  # its agent id
    row_actions = per.reshape(15, -1)
    np.testing.assert_array_equal(satellites.joint_actions_of_rows(row_actions, task), action)
    with pytest.raises(ValueError, match=r"one row per agent, got \(4, "):
        satellites.joint_actions_of_rows(row_actions[:4], task)
