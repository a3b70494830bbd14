"""The Parallel env is the single env with its action split and its observation cut: a joint
step equals the single env's step bit for bit; PettingZoo's own API, seed and render tests pass."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test  # noqa: E402

import tether_env  # noqa: E402
from tests.envs.info_checks import assert_info_equal  # noqa: E402
from tether_env.multiagent import AGENTS, env, parallel_env, satellites  # noqa: E402

ID = "tether_env/Deploy-v2"
# a version per id, both action modes (v0: no breathing-phase fields)
EQUIVALENCE_CASES = [
    ("tether_env/Deploy-v2", {}),
    ("tether_env/Retrieve-v1", {}),
    ("tether_env/DeployStiff-v0", {}),
    ("tether_env/Retrieve-v2", {"action_mode": "value_slope"}),
]


def joint_steps(env_id, kwargs, seed, steps, options=None):
    """Step the Parallel env and gym.make's single env side by side with the same actions and
    compare everything; returns the number of steps made."""
    par = parallel_env(env_id, **kwargs)
    single = gym.make(env_id, **kwargs)
    obs, infos = par.reset(seed=seed, options=options)
    ref, ref_info = single.reset(seed=seed, options=options)
    rng = np.random.default_rng(seed)
    n_act = satellites.local_action_dim(par.task)
    for k in range(steps):
        check_observation(par, obs, ref)
        for agent in AGENTS:
            assert_info_equal(infos[agent], ref_info, f"step {k} {agent}")
        if not par.agents:
            return k
        local = rng.uniform(-1.0, 1.0, (3, n_act)).astype(np.float32)
        actions = dict(zip(AGENTS, local, strict=True))
        # the single env's action is the agents' concatenated: values of tethers 1-3 (slopes)
        joint = np.concatenate([local[:, g] for g in range(n_act)])
        obs, rewards, terms, truncs, infos = par.step(actions)
        ref, reward, term, trunc, ref_info = single.step(joint)
        assert rewards == dict.fromkeys(AGENTS, reward)
        assert terms == dict.fromkeys(AGENTS, term) and truncs == dict.fromkeys(AGENTS, trunc)
        assert par.agents == ([] if term or trunc else list(AGENTS))
    return steps


def check_observation(par, obs, ref):
    np.testing.assert_array_equal(par.state(), ref)
    assert par.state().dtype == ref.dtype == np.float32
    index = satellites.local_index(par.task)
    for i, agent in enumerate(AGENTS):
        assert obs[agent].dtype == np.float32
        np.testing.assert_array_equal(obs[agent], ref[index[i]])
        assert par.observation_space(agent).contains(obs[agent])


@pytest.mark.parametrize("env_id, kwargs", EQUIVALENCE_CASES)
def test_a_joint_step_is_the_single_env_step(env_id, kwargs):
    # Retrieve-v1 ends at the first slack substep, within a few random steps
    assert 0 < joint_steps(env_id, kwargs, seed=7, steps=40) <= 40


def test_a_whole_episode_is_the_single_env_episode():
    # random actions end Deploy-v2 early or at the horizon: the last infos are compared too
    steps = joint_steps(ID, {}, seed=11, steps=5000)
    assert 0 < steps < 5000


def test_reset_options_are_the_single_env_s_and_the_pettingzoo_probe_is_dropped():
    joint_steps(ID, {}, seed=3, steps=3, options={"spin_rate": 7.25, "nominal": True})
    par = parallel_env(ID)
    _, infos = par.reset(seed=3, options={"options": 1, "spin_rate": 7.25})
    assert infos["satellite_2"]["scenario"].spin_rate == 7.25
    ref = parallel_env(ID)
    np.testing.assert_array_equal(
        ref.reset(seed=3, options={"options": 1})[0]["satellite_1"],
        ref.reset(seed=3)[0]["satellite_1"],
    )
    with pytest.raises(ValueError, match="unknown reset option.*'spin'"):
        par.reset(seed=3, options={"spin": 7.0})


def test_the_parallel_env_exists_for_every_id():
    for env_id in tether_env.ENV_IDS:
        par = parallel_env(env_id)
        single = gym.make(env_id).unwrapped
        assert par.task == single.task
        assert par.state_space == single.observation_space
        n = satellites.local_layout(par.task).size
        family = 0 if par.task.manoeuvre == "transfer" else 3  # targets or orbit: shared
        assert n == (14 if par.task.version == 0 else 18) + family
        for agent in AGENTS:
            assert par.observation_space(agent).shape == (n,)
            assert par.action_space(agent).shape == (1,)
            assert par.observation_space(agent) is par.observation_space(agent)
        assert par.observation_space("satellite_1") is not par.observation_space("satellite_2")
    with pytest.raises(ValueError, match="unknown env id 'tether_env/Deploy-v9'"):
        parallel_env("tether_env/Deploy-v9")


def test_bad_actions_and_a_step_after_the_end_raise():
    par = parallel_env(ID)
    par.reset(seed=0)
    zero = np.zeros(1, dtype=np.float32)
    with pytest.raises(ValueError, match=r"missing \['satellite_3'\]"):
        par.step({"satellite_1": zero, "satellite_2": zero})
    with pytest.raises(ValueError, match=r"unknown \['satellite_4'\]"):
        par.step({**dict.fromkeys(AGENTS, zero), "satellite_4": zero})
    with pytest.raises(ValueError, match=r"actions\['satellite_2'\] must have shape \(1,\)"):
        par.step({**dict.fromkeys(AGENTS, zero), "satellite_2": np.zeros(3)})
    with pytest.raises(ValueError, match="action must be finite"):
        par.step({**dict.fromkeys(AGENTS, zero), "satellite_1": np.array([np.nan])})
    with pytest.raises(RuntimeError, match=r"call reset\(\) before state"):
        parallel_env(ID).state()
    par.formation.step(np.zeros(3))  # the env is usable after the refused steps
    par.agents = []
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step"):
        par.step({})


def test_pickle_round_trip_continues_the_episode():
    par = parallel_env(ID)
    par.reset(seed=5)
    actions = dict.fromkeys(AGENTS, np.full(1, 0.2, dtype=np.float32))
    par.step(actions)
    copy = pickle.loads(pickle.dumps(par))
    a, b = par.step(actions), copy.step(actions)
    for agent in AGENTS:
        np.testing.assert_array_equal(a[0][agent], b[0][agent])
    assert a[1] == b[1]


def test_pettingzoo_parallel_api_test():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # PettingZoo reports API slips as warnings
        parallel_api_test(parallel_env(ID), num_cycles=1000)


def test_pettingzoo_aec_api_test():
    api_test(env(ID), num_cycles=50)


def test_pettingzoo_parallel_seed_test():
    parallel_seed_test(lambda: parallel_env(ID), num_cycles=100)


def test_pettingzoo_render_test():
    # render_test first builds the env with render_mode="human" only to read its metadata; the
    # env draws no window and refuses that mode, so the probe gets the default; every mode of
    # metadata["render_modes"] (rgb_array) is then rendered and checked by PettingZoo
    def make(render_mode=None):
        return env(ID, render_mode=None if render_mode == "human" else render_mode)

    render_test(make)
    frame = parallel_env(ID, render_mode="rgb_array")
    frame.reset(seed=0)
    assert frame.render().shape[2] == 3
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array'"):
        parallel_env(ID, render_mode="human")
