"""The per-satellite laws read only their satellite's entries (checked on every call, and by
perturbing every other entry), run the same in the Parallel env and on single-env
observations, the sine law per satellite is the sine law, and the scheduled damper's lengths and
spin are the episode's own (a reconfiguration's drawn targets, not the task's placeholder)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy
from agents.decentralised import (
    DecentralisedPolicy,
    LocalDamperPolicy,
    SatelliteLaw,
    StrainOnlyDamperPolicy,
    local_dampers,
    local_sine_laws,
)
from tether_env.analysis import spin_rate_after_length_change
from tether_env.envs import TaskConfig
from tether_env.evaluation import TEST_SEED, run_episodes
from tether_env.multiagent import AGENTS, satellites

ID = "tether_env/Deploy-v2"


@pytest.fixture(scope="module")
def observations():
    """Observations of the first 60 steps of 4 episodes under the local dampers."""
    venv = gym.make_vec(ID, num_envs=4, vectorization_mode="vector_entry_point")
    policy = DecentralisedPolicy(local_dampers(venv.unwrapped), venv.unwrapped)
    obs, _ = venv.reset(seed=TEST_SEED)
    seen = [obs]
    for _ in range(60):
        obs = venv.step(policy.predict(obs)[0])[0]
        seen.append(obs)
    return venv.unwrapped.task, np.concatenate(seen)


def test_a_law_that_reads_another_satellite_s_entries_is_refused(observations):
    task, obs = observations
    central = SatelliteLaw(ShapingDamperPolicy(task), 1, task)  # reads satellite 1's attitude
    local = satellites.local_observations(obs, task)[:, 1]
    with pytest.raises(ValueError, match="reads observation entries that satellite_2 does not"):
        central.predict(local)
    with pytest.raises(ValueError, match="task version >= 1, got version 0"):
        LocalDamperPolicy(TaskConfig.for_version(0))


def test_the_local_damper_ignores_every_entry_its_satellite_does_not_observe(observations):
    task, obs = observations
    policy = DecentralisedPolicy(local_dampers(task), task)
    action = policy.predict(obs)[0]
    assert np.isfinite(action).all() and np.abs(action).max() > 0.05
    rng = np.random.default_rng(0)
    for i in range(3):
        noisy = rng.normal(size=obs.shape).astype(np.float32)
        noisy[:, satellites.local_index(task)[i]] = obs[:, satellites.local_index(task)[i]]
        np.testing.assert_array_equal(policy.predict(noisy)[0][:, i], action[:, i])


def test_the_laws_act_alike_in_the_parallel_env_and_on_single_env_observations(observations):
    pytest.importorskip("pettingzoo")
    from tether_env.multiagent import parallel_env

    task, _ = observations
    par = parallel_env(ID)
    laws = local_dampers(par)
    policy = DecentralisedPolicy(laws, par)
    obs, _ = par.reset(seed=TEST_SEED)
    for _ in range(20):
        actions = {a: laws[a].predict(obs[a])[0] for a in par.agents}
        joint = satellites.joint_action(np.stack([actions[a] for a in AGENTS]), task)
        np.testing.assert_array_equal(policy.predict(par.state())[0], joint.astype(np.float32))
        obs = par.step(actions)[0]


def test_the_sine_law_per_satellite_is_the_sine_law(observations):
    task, obs = observations
    local = DecentralisedPolicy(local_sine_laws(task), task).predict(obs)[0]
    np.testing.assert_array_equal(local, SineLawPolicy(task).predict(obs)[0])
    with pytest.raises(ValueError, match="laws must name the agents"):
        DecentralisedPolicy({"satellite_1": None}, task)


def test_the_local_damper_beats_the_local_sine_law_on_test_seeds():
    task = gym.make(ID).unwrapped.task
    outcome = {}
    for name, laws in (("sine", local_sine_laws(task)), ("damper", local_dampers(task))):
        episodes, _ = run_episodes(ID, DecentralisedPolicy(laws, task), 4, TEST_SEED, trace=False)
        outcome[name] = [e["is_success"] for e in episodes], [e["ripple"] for e in episodes]
    assert sum(outcome["damper"][0]) > sum(outcome["sine"][0])
    assert max(outcome["damper"][1]) < min(outcome["sine"][1])


@pytest.mark.parametrize(
    ("env_id", "options"),
    [
        ("tether_env/Deploy-v2", None),
        ("tether_env/Reconfigure-v2", {"final_lengths_m": (900.0, 800.0, 700.0)}),
        ("tether_env/Reconfigure-v2", None),  # a drawn target
    ],
)
def test_the_scheduled_eps_bar_is_at_the_episode_s_own_lengths_and_spin(env_id, options):
    """On the sine law (zero action: the lengths are the schedule's), every tether's eps_bar is
    taken at the env's own unstretched length and at Eq 63's spin for the lengths reached
    (nominal masses), on a transfer and on a reconfiguration to its episode's targets."""
    env = gym.make(env_id).unwrapped
    obs, info = env.reset(seed=TEST_SEED, options=options)
    scenario = info["scenario"]
    if options:
        assert scenario.final_lengths_m == options["final_lengths_m"]
    laws = (LocalDamperPolicy(env.task), StrainOnlyDamperPolicy(env.task))
    steps, terminated = 0, False
    while not terminated:
        lengths_now = env.formation_state()[1].unstretched_lengths_m
        spin = 1.0 + spin_rate_after_length_change(
            (1 / 3,) * 3, scenario.spin_rate, scenario.initial_lengths_m, lengths_now
        )
        for law in laws:
            batch = np.asarray(obs, dtype=np.float64)[None]
            _, lengths = law.scheduled_eps_bar(batch)
            np.testing.assert_allclose(lengths[0], lengths_now, rtol=2e-6, err_msg=str(steps))
            np.testing.assert_allclose(law.scheduled_spin(batch)[0], spin, rtol=2e-6)
        obs, _, terminated, _, _ = env.step(np.zeros(3, dtype=np.float32))
        steps += 1
    assert steps > 700  # the whole episode, the law and the settling
