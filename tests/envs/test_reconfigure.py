"""Reconfigure-v2: the target distribution, the refusals, the observation of the targets and the
v2 reward contract with a target drawn per reset; ReconfigureStiff-v2 is the same task with
DeployStiff-v2's changes, and keeps the contract (its whole-episode checks in the slow suite)."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from tests.envs.test_reward import ParkOffsetPolicy, _evaluate
from tests.envs.test_reward_v1 import _rollout
from tether_env.analysis.triangle_spin import reconfiguration_is_taut
from tether_env.envs import TaskConfig, core, targets
from tether_env.envs.tasks import v2
from tether_env.errors import InfeasibleConfigurationError

ENV_ID = "tether_env/Reconfigure-v2"
STIFF_ID = "tether_env/ReconfigureStiff-v2"
# a stiff episode is ten times the control steps of a soft one
BOTH = [ENV_ID, pytest.param(STIFF_ID, marks=pytest.mark.slow)]


def _task(env_id=ENV_ID):
    return gym.make(env_id).unwrapped.task


def _changed(a, b) -> dict:
    """The fields of two tasks that differ, with both values."""
    return {
        f.name: (getattr(a, f.name), getattr(b, f.name))
        for f in dataclasses.fields(a)
        if getattr(a, f.name) != getattr(b, f.name)
    }


def test_the_stiff_reconfiguration_changes_what_deploy_stiff_changes_and_draws_alike():
    """ReconfigureStiff-v2 differs from Reconfigure-v2 exactly as DeployStiff-v2 does from
    Deploy-v2, and a seed draws the same scenario on both: spin, duration, masses and target
    triangle equal, C x 100 and the spin errors / 10."""
    stiff = _changed(_task(), _task(STIFF_ID))
    assert stiff == _changed(_task("tether_env/Deploy-v2"), _task("tether_env/DeployStiff-v2"))
    assert set(stiff) == {"stiffness_m", "control_interval_deg", "spin_rate_error_scale"}
    soft_env, stiff_env = gym.make(ENV_ID).unwrapped, gym.make(STIFF_ID).unwrapped
    for seed in range(5):
        a = soft_env.reset(seed=seed)[1]["scenario"]
        b = stiff_env.reset(seed=seed)[1]["scenario"]
        same = ("spin_rate", "duration_orbits", "mass_ratios", "final_lengths_m", "tilt_deg")
        assert [getattr(a, k) for k in same] == [getattr(b, k) for k in same]
        assert b.stiffness_m == pytest.approx(100 * a.stiffness_m, rel=1e-12)
        np.testing.assert_allclose(b.spin_rate_error, np.asarray(a.spin_rate_error) / 10, 1e-12)


def final_length_penalty(last_info, scenario, task):
    """L_final of a reconfiguration, from its definition: offsets over the largest change."""
    lf, li = np.asarray(scenario.final_lengths_m), np.asarray(scenario.initial_lengths_m)
    off = np.abs(last_info["final_lengths_m"] - lf)
    rel = off / np.max(np.abs(lf - li))
    outside = np.minimum(1.0, off / (task.success_length_tolerance * lf))
    return task.reward.final_length * rel.mean() + task.reward.tolerance * outside.mean()


def test_the_drawn_targets_follow_the_documented_distribution():
    task = _task()
    env = gym.make(ENV_ID).unwrapped
    drawn = np.array([env.reset(seed=s)[1]["scenario"].final_lengths_m for s in range(40)])
    low, high = task.target_lengths_range_m
    assert np.all((drawn >= low) & (drawn <= high))
    assert len({tuple(t) for t in drawn}) == 40 and drawn.std() > 100.0  # not one triangle
    for t in drawn[:10]:
        assert targets.is_drawable(t, task)
        for mu in targets.worst_case_mass_ratios(task):
            assert reconfiguration_is_taut(mu, 6.0, (500.0,) * 3, t, targets.SPIN_MARGIN)


def test_the_compiled_and_the_python_reset_draw_the_same_target_and_start():
    env = gym.make(ENV_ID).unwrapped
    for seed in (3, 4):
        a, ia = env.reset(seed=seed)
        b, ib = env.reset(seed=seed, options={"nominal": False})  # the Python path
        assert ia["scenario"] == ib["scenario"]
        np.testing.assert_array_equal(a, b)


def test_the_observation_holds_the_targets_and_the_remaining_length_scale():
    env = gym.make(ENV_ID).unwrapped
    obs, info = env.reset(seed=5)
    layout = core.observation_layout(3, 2, env.task.family)
    assert obs.shape == (layout.size,) == (42,)
    lf = np.asarray(info["scenario"].final_lengths_m)
    np.testing.assert_allclose(obs[layout["target_length"]], lf / 500.0 - 1.0, rtol=1e-6)
    delta = np.max(lf - 500.0)  # remaining lengths over the largest change
    np.testing.assert_allclose(obs[layout["remaining_length"]], (lf - 500.0) / delta, rtol=1e-6)
    # the nominal start is the steady spin: the rigid-spin strain is the strain
    obs, _ = env.reset(seed=5, options={"nominal": True})
    assert np.all(np.abs(obs[layout["strain_deviation"]]) < 0.01)


def test_a_target_given_through_the_options_is_refused_by_name():
    env = gym.make(ENV_ID).unwrapped
    cases = [
        ((400.0, 800.0, 800.0), ValueError, r"final_lengths_m must lie in target_lengths_range"),
        ((500.0, 500.0, 990.0), InfeasibleConfigurationError, "not flat"),
        ((502.0, 501.0, 500.0), ValueError, "more than the success tolerance"),
        ((1000.0, 1000.0, 520.0), InfeasibleConfigurationError, "cannot spin taut"),
        ((800.0, 800.0), ValueError, "final_lengths_m must have 3 entries"),
    ]
    for value, error, message in cases:
        with pytest.raises(error, match=message):
            env.reset(seed=0, options={"final_lengths_m": value, "spin_rate": 6.0})
    obs, info = env.reset(seed=0, options={"final_lengths_m": (900.0, 800.0, 700.0)})
    assert info["scenario"].final_lengths_m == (900.0, 800.0, 700.0)


def test_bad_task_arguments_are_refused_by_name():
    with pytest.raises(ValueError, match="manoeuvre must be one of"):
        gym.make(ENV_ID, manoeuvre="spiral")
    with pytest.raises(ValueError, match="target_lengths_range_m must be a"):
        gym.make(ENV_ID, target_lengths_range_m=(800.0, 800.0))
    with pytest.raises(ValueError, match="target_lengths_range_m must be None unless"):
        TaskConfig(target_lengths_range_m=(500.0, 1000.0))
    with pytest.raises(InfeasibleConfigurationError, match="target_lengths_range_m=.*no target"):
        gym.make(ENV_ID, target_lengths_range_m=(1500.0, 1600.0), spin_rate_range=(0.8, 1.0))


@pytest.mark.parametrize("env_id", [ENV_ID, STIFF_ID])
def test_the_v2_guarantees_hold_for_the_reconfiguration_weights(env_id):
    task = _task(env_id)
    w = task.reward
    assert w.alive >= v2.worst_step_cost(w)
    assert w.collapse >= v2.worst_length_penalty(w, task.offset_limit_fraction) + w.alive
    with pytest.raises(ValueError, match="reward.collapse must be >="):
        gym.make(env_id, reward={"collapse": 150.0})


def test_a_parked_offset_costs_at_most_the_worst_length_penalty():
    """The offset limit is a fraction of the largest change, and so is the length scale of every
    tether: a tether that barely changes cannot push L past the bound ``v2.check_weights``
    relies on."""
    infos, _, task = _rollout(ENV_ID, ParkOffsetPolicy, 2_000_002)
    accrued = -np.cumsum([i["reward_final_length"] for i in infos])
    bound = v2.worst_length_penalty(task.reward, task.offset_limit_fraction)
    assert accrued.max() > 0.5 * bound and accrued.max() <= bound + 1e-9


@pytest.mark.parametrize("env_id", BOTH)
def test_the_length_shaping_nets_to_the_final_length_penalty_and_surviving_pays(env_id):
    env = gym.make(env_id)
    _, reset_info = env.reset(seed=2_000_003)
    infos, rewards, task = _rollout(env_id, SmoothShapingPolicy, 2_000_003)
    last = infos[-1]
    assert last["termination_reason"] == "horizon"
    total = sum(i["reward_final_length"] for i in infos)
    penalty = final_length_penalty(last, reset_info["scenario"], task)
    assert total == pytest.approx(-penalty, rel=1e-9, abs=1e-12)
    suffix = np.cumsum(rewards[::-1])[::-1]
    steps_after = np.arange(len(infos) - 1, -1, -1)
    potential = -np.cumsum([0.0] + [i["reward_final_length"] for i in infos[:-1]])
    w = task.reward
    failing = potential - w.collapse - w.alive * task.control_interval_deg * steps_after
    assert np.all(suffix > failing)


@pytest.mark.parametrize("env_id", BOTH)
def test_returns_rank_sine_smooth_damper(env_id):
    sine, smooth, damper = (
        _evaluate(env_id, cls, n=6)
        for cls in (SineLawPolicy, SmoothShapingPolicy, ShapingDamperPolicy)
    )
    assert sine[0] < smooth[0] < damper[0]
    assert damper[1] == 1.0 and sine[1] < 1.0
