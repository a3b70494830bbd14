"""Over-sampled starts (``train.running.envs.TruncatedStarts``): the cut sub-envs end each episode
after ``steps`` steps as a time-limit truncation that SB3 bootstraps, start a fresh episode from
their own generator, and leave the other sub-envs' episodes untouched; through the training env of
``make_train_env`` the learner sees the cut as SB3 expects (normalised terminal and fresh
observations, the residual base acting on the fresh episode, PPO's value bootstrap)."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from agents.residual import ResidualSpec
from tether_env.envs.config import sample_scenario
from tether_env.envs.rows import N_OBS_BASE
from tether_env.envs.sb3 import TetherSB3VecEnv
from train.running.envs import SpawnedSeeds, TruncatedStarts, make_train_env

ENV_ID = "tether_env/Deploy-v2"
N, CUT, STEPS = 4, 2, 5
STARTS = {"share": CUT / N, "steps": STEPS}


def _env(wrap: bool):
    venv = SpawnedSeeds(TetherSB3VecEnv(ENV_ID, num_envs=N))
    venv.seed(11)
    return TruncatedStarts(venv, share=CUT / N, steps=STEPS) if wrap else venv


def _actions(steps: int) -> np.ndarray:
    return np.random.default_rng(3).uniform(-0.3, 0.3, size=(steps, N, 3)).astype(np.float32)


def test_cut_rows_truncate_every_steps_and_others_run_on_unchanged():
    cut, plain = _env(True), _env(False)
    obs_cut, obs_plain = cut.reset(), plain.reset()
    assert np.array_equal(obs_cut, obs_plain)
    for k, a in enumerate(_actions(3 * STEPS)):
        obs_cut, r_cut, d_cut, i_cut = cut.step(a)
        obs_plain, r_plain, d_plain, _ = plain.step(a)
        due = (k + 1) % STEPS == 0
        # rows CUT.. are the plain env's rows, bit for bit
        assert np.array_equal(obs_cut[CUT:], obs_plain[CUT:])
        assert np.array_equal(r_cut[CUT:], r_plain[CUT:])
        assert not d_cut[CUT:].any() and not d_plain.any()
        assert np.array_equal(d_cut[:CUT], np.full(CUT, due))
        if k < STEPS:  # a cut row's first episode is the plain env's until it is cut
            assert np.array_equal(r_cut[:CUT], r_plain[:CUT])
        for i in range(CUT):
            info = i_cut[i]
            if not due:
                assert "terminal_observation" not in info
                continue
            assert info["TimeLimit.truncated"] is True and info["is_success"] is False
            if k == STEPS - 1:  # the cut episode's true last observation is handed over
                assert np.array_equal(info["terminal_observation"], obs_plain[i])
            # and the row already shows the fresh episode's first observation
            assert np.array_equal(obs_cut[i], _first_observation(cut, i))


def _first_observation(cut: TruncatedStarts, i: int) -> np.ndarray:
    """The first observation of row i's current episode, from a fresh env reset to its scenario."""
    scenario = cut.unwrapped.venv._batch.scenarios[i]
    obs, _ = gym.make(ENV_ID).reset(seed=0, options=dataclasses.asdict(scenario))
    return obs


def test_fresh_episode_after_a_cut_is_drawn_from_the_rows_generator():
    """After the cut, row i's new episode is the next scenario of row i's own stream: the same as
    the episode a plain env starts for that row once its first episode ends."""
    cut = _env(True)
    cut.reset()
    adapter = cut.unwrapped
    rng_state = adapter.venv._rngs[0].bit_generator.state
    for a in _actions(STEPS):
        cut.step(a)
    fresh = adapter.venv._batch.scenarios[0]
    replay = np.random.Generator(np.random.PCG64())
    replay.bit_generator.state = rng_state
    assert fresh == sample_scenario(replay, adapter.venv.task, None)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"share": 0.0, "steps": 64}, r"truncated_starts.share must lie in \(0, 1\).*got 0.0"),
        ({"share": 1.0, "steps": 64}, r"truncated_starts.share must lie in \(0, 1\).*got 1.0"),
        ({"share": 0.1, "steps": 64}, r"round\(share x 4\) = 0"),
        ({"share": 0.5, "steps": 0}, r"truncated_starts.steps must be >= 1, got 0"),
    ],
)
def test_bad_settings_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TruncatedStarts(SpawnedSeeds(TetherSB3VecEnv(ENV_ID, num_envs=N)), **kwargs)


def _cut_steps(steps: int):
    """Env steps k (from 0) after which the cut rows are cut."""
    return [k for k in range(steps) if (k + 1) % STEPS == 0]


def test_train_env_normalises_the_cut_like_every_other_observation():
    """``make_train_env`` puts the cut below VecNormalize: the learner's observations, the fresh
    episode's first one included, are all the normalised raw ones, and a cut's terminal
    observation is the normalised true last observation (a plain env replays it)."""
    run = {"normalize": True, "truncated_starts": STARTS}
    env = make_train_env(ENV_ID, N, seed=11, run=run, gamma=0.99)
    plain = make_train_env(ENV_ID, N, seed=11, run={"normalize": True}, gamma=0.99)
    env.reset(), plain.reset()
    cuts = 0
    for k, a in enumerate(_actions(2 * STEPS)):
        obs, _, dones, infos = env.step(a)
        plain.step(a)
        raw = env.get_original_obs()
        np.testing.assert_array_equal(obs, env.normalize_obs(raw))
        if k == STEPS - 1:  # the first cut: the cut rows' true last observation is the plain one
            for i in range(CUT):
                assert dones[i] and infos[i]["TimeLimit.truncated"]
                true_last = plain.get_original_obs()[i]
                expected = env.normalize_obs(true_last)
                np.testing.assert_array_equal(infos[i]["terminal_observation"], expected)
                assert not np.array_equal(raw[i], true_last)  # the row starts afresh
                cuts += 1
    assert cuts == CUT


def test_train_env_residual_base_acts_on_the_fresh_episode():
    """With a residual base, the first action of the episode that follows a cut is the base
    controller's action on that episode's first observation (the observation's previous-action
    entries hold the action applied), not on the cut episode's last one."""
    spec = {"base": "damper", "scale": 0.2}
    env = make_train_env(
        ENV_ID, N, seed=11, run={"residual": spec, "truncated_starts": STARTS}, gamma=None
    )
    base = ResidualSpec(**spec).make_base(env.get_attr("task")[0])
    obs = env.reset()
    zero = np.zeros((N, 3), dtype=np.float32)
    for k in range(STEPS + 1):
        applied, _ = base.predict(obs)
        obs, _, dones, _ = env.step(zero)
        prev_action = obs[:, N_OBS_BASE : N_OBS_BASE + 3]
        running = ~dones  # a row that just ended shows its fresh episode's zero previous action
        np.testing.assert_allclose(prev_action[running], applied[running], atol=1e-6)
        if k == STEPS - 1:
            assert dones[:CUT].all() and not dones[CUT:].any()


class _Rollout(BaseCallback):
    """Each collection step's rewards (before SB3's bootstrap adds to them) and, for every cut,
    the critic's value of its terminal observation (the policy is fixed during a rollout)."""

    def __init__(self) -> None:
        super().__init__()
        self.rewards, self.values = [], {}

    def _on_step(self) -> bool:
        step = len(self.rewards)
        self.rewards.append(np.array(self.locals["rewards"], dtype=np.float64))
        for i, (done, info) in enumerate(
            zip(self.locals["dones"], self.locals["infos"], strict=True)
        ):
            if done and info.get("TimeLimit.truncated"):
                obs = self.model.policy.obs_to_tensor(info["terminal_observation"])[0]
                self.values[step, i] = float(self.model.policy.predict_values(obs)[0].item())
        return True


def test_ppo_bootstraps_a_cut_from_the_value_of_its_terminal_observation():
    """SB3 adds gamma V(terminal_observation) to the reward of a time-limit truncation: through
    the training env, every cut row's cut step gets it in PPO's rollout buffer, and no other."""
    gamma, n_steps = 0.9, 2 * STEPS
    run = {"normalize": True, "truncated_starts": STARTS}
    env = make_train_env(ENV_ID, N, seed=13, run=run, gamma=gamma)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=n_steps,
        batch_size=n_steps * N,
        n_epochs=1,
        gamma=gamma,
        policy_kwargs={"net_arch": [8]},
        seed=0,
        device="cpu",
    )
    seen = _Rollout()
    model.learn(n_steps * N, callback=seen)  # one rollout, then one update (rewards are kept)
    buffered = model.rollout_buffer.rewards
    assert sorted(seen.values) == [(k, i) for k in _cut_steps(n_steps) for i in range(CUT)]
    for step, rewards in enumerate(seen.rewards):
        for i in range(N):
            bootstrap = gamma * seen.values.get((step, i), 0.0)
            assert buffered[step, i] == pytest.approx(rewards[i] + bootstrap, rel=1e-5, abs=1e-6)
    assert min(abs(v) for v in seen.values.values()) > 1e-4  # the bootstrap is not a no-op
