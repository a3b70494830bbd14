"""StationKeep-v2: the held lengths, the orbit in the observation, the refusals and the v2 reward
contract when nothing changes."""

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy
from tests.envs.test_reward import ParkOffsetPolicy
from tests.envs.test_reward_v1 import ConstantPolicy, NoisyDamper, _rollout
from tether_env.envs import TaskConfig, core
from tether_env.envs.tasks import v2
from tether_env.physics.reel import LAW_CONSTANT

ENV_ID = "tether_env/StationKeep-v2"


def test_the_zero_action_holds_the_lengths_for_the_documented_orbits():
    env = gym.make(ENV_ID).unwrapped
    obs, info = env.reset(seed=1)
    prm = env._batch.prm[0]
    assert prm[core.PRM_COL.law_kind] == LAW_CONSTANT
    assert prm[core.PRM_COL.theta_end] == pytest.approx(2 * np.pi * 3.25)  # 3 + 1/4 orbits
    layout = core.observation_layout(3, 2, env.task.family)
    assert obs.shape == (layout.size,) == (42,)
    assert obs[layout["eccentricity"]][0] == pytest.approx(info["scenario"].eccentricity)
    np.testing.assert_allclose(obs[layout["anomaly"]], [1.0, 0.0])  # perigee
    done, steps = False, 0
    while not done:
        obs, _, done, _, last = env.step(np.zeros(3))
        steps += 1
        assert np.all(obs[layout["remaining_length"]] == 0.0)
    assert last["termination_reason"] == "horizon" and steps == 1170
    np.testing.assert_array_equal(last["final_lengths_m"], 1000.0)
    theta = env._batch.theta[0]
    np.testing.assert_allclose(obs[layout["anomaly"]], [np.cos(theta), np.sin(theta)], rtol=1e-6)


def test_the_compiled_and_the_python_reset_agree():
    env = gym.make(ENV_ID).unwrapped
    a, ia = env.reset(seed=7)
    b, ib = env.reset(seed=7, options={"nominal": False})
    assert ia["scenario"] == ib["scenario"]
    np.testing.assert_array_equal(a, b)
    assert 0.0 <= ia["scenario"].eccentricity <= 0.3
    assert 0.65 <= ia["scenario"].spin_rate <= 1.2


def test_changed_lengths_are_refused_by_name():
    env = gym.make(ENV_ID).unwrapped
    with pytest.raises(ValueError, match="final_lengths_m must equal initial_lengths_m"):
        env.reset(seed=0, options={"final_lengths_m": (900.0, 1000.0, 1000.0)})
    with pytest.raises(ValueError, match="final_lengths_m must equal initial_lengths_m when"):
        TaskConfig(manoeuvre="station_keep", final_lengths_m=(900.0,) * 3)
    with pytest.raises(ValueError, match="eccentricity must lie in"):
        env.reset(seed=0, options={"eccentricity": 0.95})
    with pytest.raises(ValueError, match="spin_rate must exceed the critical spin"):
        env.reset(seed=0, options={"spin_rate": 0.5})


def test_a_parked_offset_costs_at_most_the_worst_length_penalty():
    """The length scale of a held triangle is its longest side, the offset limit a fraction of
    it: the bound ``v2.check_weights`` relies on holds."""
    infos, _, task = _rollout(ENV_ID, ParkOffsetPolicy, 2_000_002)
    accrued = -np.cumsum([i["reward_final_length"] for i in infos])
    bound = v2.worst_length_penalty(task.reward, task.offset_limit_fraction)
    assert 0.0 <= accrued.max() <= bound + 1e-9


@pytest.mark.parametrize("policy", [NoisyDamper, SineLawPolicy, ConstantPolicy(1.0)])
def test_surviving_to_the_horizon_pays_more_than_failing_at_any_step(policy):
    """(The per-step bound of this task is tests/envs/test_reward_v2.py's, over every v2 id.)"""
    infos, rewards, task = _rollout(ENV_ID, policy, 2_000_001)
    w, per_degree = task.reward, task.control_interval_deg
    if infos[-1]["termination_reason"] == "horizon":
        suffix = np.cumsum(rewards[::-1])[::-1]
        steps_after = np.arange(len(infos) - 1, -1, -1)
        potential = -np.cumsum([0.0] + [i["reward_final_length"] for i in infos[:-1]])
        failing = potential - w.collapse - w.alive * per_degree * steps_after
        assert np.all(suffix > failing)


def test_the_damper_saves_eccentric_scenarios_the_constant_law_loses():
    """Seeds 3 and 13 (e = 0.24, spin 0.70 and 1.13): the constant lengths go slack, the damper,
    its gain scaled by theta'^2, keeps them taut and ends within tolerance."""
    for seed in (3, 13):
        sine, _, _ = _rollout(ENV_ID, SineLawPolicy, seed)
        damper, _, _ = _rollout(ENV_ID, ShapingDamperPolicy, seed)
        assert not sine[-1]["is_success"] and sine[-1]["slack_fraction"] > 0
        assert damper[-1]["is_success"], seed


def test_a_task_of_another_manoeuvre_is_refused_by_a_running_env():
    """Reconfigure's and StationKeep's observations have the same size, not the same meaning."""
    env = gym.make("tether_env/Reconfigure-v2").unwrapped
    message = r"changes the spaces .*'reconfigure'\) to .*'station_keep'"
    with pytest.raises(ValueError, match=message):
        env.task = gym.make(ENV_ID).unwrapped.task
