"""The v2 reward's requirements: a graded slack signal over whole slack events that failing
earlier cannot game, length shaping that changes no optimum (Phi = 0 at a failure terminal), the
bounded terms and guarantees of v1, and the per-time breathing-rate observation."""

import gymnasium as gym
import numpy as np
import pytest

from agents import ShapingDamperPolicy, SineLawPolicy, SmoothShapingPolicy
from tests.envs.test_reward import ParkOffsetPolicy, _evaluate
from tests.envs.test_reward_v1 import ConstantPolicy, NoisyDamper, _rollout, final_length_penalty
from tether_env.envs import core
from tether_env.envs.config import RewardWeights, TaskConfig
from tether_env.envs.tasks import NEWEST_VERSION, v2
from tether_env.physics.orbit import anomaly_rate

V2_SOFT = ("tether_env/Deploy-v2", "tether_env/Retrieve-v2")
# the tasks of the family (issue 24) keep the same per-step contract (the stiff one's episodes
# are ten times the control steps: in the slow suite)
V2_FAMILY = (
    "tether_env/Reconfigure-v2",
    "tether_env/StationKeep-v2",
    pytest.param("tether_env/ReconfigureStiff-v2", marks=pytest.mark.slow),
)
PER_STEP = ("ripple", "effort", "saturation", "slack", "slack_depth")


def _potential_before(infos):
    """L at the start of each step: minus the length shaping paid before it."""
    paid = np.cumsum([0.0] + [i["reward_final_length"] for i in infos[:-1]])
    return -paid


def test_v2_is_the_newest_version_and_the_class_default():
    assert NEWEST_VERSION == 2
    assert TaskConfig().version == 2 and TaskConfig().reward == RewardWeights.for_version(2)
    assert gym.make("tether_env/Deploy-v2").unwrapped.task == TaskConfig(
        **{k: v for k, v in gym.spec("tether_env/Deploy-v2").kwargs.items()}
    )


@pytest.mark.parametrize("env_id", V2_SOFT)
def test_slack_does_not_end_the_episode_and_every_slack_step_pays(env_id):
    """The sine law slackens early (v1 ends there); v2 runs on, charging each slack interval its
    duration and depth, and no taut interval pays either."""
    infos, _, task = _rollout(env_id, SineLawPolicy, 2_000_000)
    assert infos[-1]["termination_reason"] == "horizon"
    slack_steps = [i for i in infos if i["cost"] > 0]
    assert len(slack_steps) > 10
    for info in infos:
        slack = info["cost"] > 0
        assert (info["reward_slack"] < 0) == slack
        assert (info["reward_slack_depth"] < 0) == slack
        assert info["reward_slack"] == pytest.approx(
            -task.reward.slack * task.control_interval_deg * info["slack_fraction_step"]
        )
    assert not infos[-1]["is_success"]


def test_the_slack_signal_is_graded_in_the_action():
    """Holding back Retrieve's initial reel-in by a constant offset rate 0, 0.1, ..., 0.4: the
    first interval's slack is shallower at each step, and the slack cost falls at each step."""
    first, total = [], []
    for value in (0.0, 0.1, 0.2, 0.3, 0.4):
        infos, _, _ = _rollout(
            "tether_env/Retrieve-v2", ConstantPolicy(value), 2_000_010, options={"nominal": True}
        )
        cost = [i["reward_slack"] + i["reward_slack_depth"] for i in infos[:20]]
        first.append(min(cost))
        total.append(sum(cost))
    assert np.all(np.diff(first) > 0), first
    assert np.all(np.diff(total) > 0), total


@pytest.mark.parametrize("env_id", V2_SOFT + V2_FAMILY)
@pytest.mark.parametrize(
    "policy",
    [NoisyDamper, SmoothShapingPolicy, SineLawPolicy, ConstantPolicy(-1.0), ConstantPolicy(1.0)],
)
def test_every_step_costs_at_most_the_alive_forfeit_before_the_shaping(env_id, policy):
    infos, _, task = _rollout(env_id, policy, 2_000_001)
    per_degree = task.control_interval_deg
    w = task.reward
    survived = infos if infos[-1]["termination_reason"] == "horizon" else infos[:-1]
    assert all(i["reward_alive"] == 0.0 for i in survived)  # surviving steps forfeit nothing
    for info in infos:
        base = sum(info[f"reward_{name}"] for name in PER_STEP)
        assert -w.alive * per_degree - 1e-12 <= base <= 0.0
        assert info["reward_slack_depth"] >= -w.slack_depth * per_degree - 1e-12
        assert info["reward_slack"] >= -w.slack * per_degree - 1e-12


@pytest.mark.parametrize("env_id", V2_SOFT)
def test_the_length_shaping_nets_to_the_final_length_penalty_at_the_horizon(env_id):
    infos, _, task = _rollout(env_id, ShapingDamperPolicy, 2_000_003)
    last = infos[-1]
    assert last["termination_reason"] == "horizon"
    total = sum(i["reward_final_length"] for i in infos)
    assert total == pytest.approx(-final_length_penalty(last, task), rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("reason", ["out_of_plane", "nonfinite"])
def test_the_length_shaping_nets_to_zero_on_a_failed_episode(reason):
    """Phi = 0 at a failure terminal: whatever the offset charged is given back, and the failure
    costs exactly w_collapse (Ng, Harada & Russell's potential-based shaping)."""
    env = gym.make("tether_env/Deploy-v2").unwrapped
    env.reset(seed=2_000_011)
    policy = ParkOffsetPolicy(env)  # accrues a large length potential
    obs = env._obs()
    infos = []
    for k in range(400):
        if reason == "nonfinite" and k == 200:
            env._batch.vel[0, 0, 0] = np.inf
        if reason == "out_of_plane" and k == 200:  # a push out of the plane (satellite 1, z)
            env._batch.vel[0, 0, 2] += 3000.0  # [m Omega]: ~6 rad/rad at 500 m
        obs, _, terminated, _, info = env.step(policy.predict(obs)[0])
        infos.append(info)
        if terminated:
            break
    assert infos[-1]["termination_reason"] == reason
    accrued = -sum(i["reward_final_length"] for i in infos[:-1])
    assert accrued > 50.0  # the parked offset had charged a real penalty
    assert sum(i["reward_final_length"] for i in infos) == pytest.approx(0.0, abs=1e-9)
    assert infos[-1]["reward_collapse"] == -env.task.reward.collapse
    steps_left = infos[-1]["reward_alive"] / -env.task.reward.alive
    horizon = env._batch.prm[0, core.PRM_COL.theta_end]
    expected = (horizon - env._batch.theta[0]) / env.task.control_interval_rad
    assert steps_left == pytest.approx(expected) and steps_left > 100


@pytest.mark.parametrize("env_id", V2_SOFT)
def test_surviving_from_any_step_scores_above_failing_there(env_id):
    """From step k on, a surviving episode earns more than failing at step k would (the step's
    own terms at most 0, the accrued potential given back, the failure penalty and the forfeit of
    the steps left): so neither a slack penalty nor a length error is ever avoided by failing
    earlier."""
    for policy in (ShapingDamperPolicy, SmoothShapingPolicy, SineLawPolicy, NoisyDamper):
        infos, rewards, task = _rollout(env_id, policy, 2_000_005)
        assert infos[-1]["termination_reason"] == "horizon"
        w = task.reward
        suffix = np.cumsum(rewards[::-1])[::-1]
        steps_after = np.arange(len(infos) - 1, -1, -1)
        forfeit = w.alive * task.control_interval_deg * steps_after
        failing = _potential_before(infos) - w.collapse - forfeit
        assert np.all(suffix > failing)


def test_the_guarantees_are_checked_at_construction():
    with pytest.raises(ValueError, match="reward.alive must be >="):
        TaskConfig(version=2, reward={"slack_depth": 50.0})
    with pytest.raises(ValueError, match="reward.collapse must be >="):
        TaskConfig(version=2, reward={"collapse": 150.0})
    with pytest.raises(ValueError, match="reward.slack_depth_scale"):
        TaskConfig(version=2, reward={"slack_depth_scale": 0.0})
    w = RewardWeights.for_version(2)
    assert w.alive >= v2.worst_step_cost(w)
    assert w.collapse >= v2.worst_length_penalty(w, TaskConfig().offset_limit_fraction) + w.alive


@pytest.mark.parametrize("env_id", V2_SOFT)
def test_returns_rank_sine_smooth_damper_and_saturation_scores_below_smooth(env_id):
    sine, smooth, damper = (
        _evaluate(env_id, cls)[0]
        for cls in (SineLawPolicy, SmoothShapingPolicy, ShapingDamperPolicy)
    )
    assert sine < smooth < damper
    for value in (-1.0, 1.0):
        assert _evaluate(env_id, ConstantPolicy(value))[0] < smooth
    assert _evaluate(env_id, ParkOffsetPolicy)[0] < smooth


def test_the_breathing_rate_is_per_time_in_v2():
    """Same scenario and state in v1 and v2: the deviations agree, the v2 rate is the v1 rate
    (a d/d theta rate) times theta' (1 + e)^2 / (1 - e^2)^1.5 at perigee."""
    options = {"eccentricity": 0.02, "nominal": True, "spin_rate": 7.0}
    o1, _ = gym.make("tether_env/Deploy-v1").reset(seed=3, options=options)
    o2, _ = gym.make("tether_env/Deploy-v2").reset(seed=3, options=options)
    layout = core.observation_layout(3, 2)
    dev, rate = layout["strain_deviation"], layout["strain_deviation_rate"]
    np.testing.assert_array_equal(o1[: dev.stop], o2[: dev.stop])
    theta_dot = anomaly_rate(0.0, 0.02)
    assert theta_dot == pytest.approx(1.02**2 / (1 - 0.02**2) ** 1.5)
    np.testing.assert_allclose(o2[rate], o1[rate] * theta_dot, rtol=1e-6, atol=1e-6)
