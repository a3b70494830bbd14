"""The custom exploration policies (``agents.policies``): their noise is the documented one (the
log-std against the schedule phase, the common-mode covariance against the closed-form
multivariate normal density and against samples), and they train, save and load as SB3
policies."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from scipy.stats import multivariate_normal
from stable_baselines3 import PPO

from agents.policies import CommonStartPolicy, StartStdPolicy
from tether_env.envs.rows import OBS_COL
from tether_env.envs.sb3 import TetherSB3VecEnv

ENV_ID = "tether_env/Deploy-v2"
KWARGS = dict(net_arch=[8, 8], log_std_init=-3.0, start_log_std_init=-1.0, phase_scale=0.02)


def _model(policy, seed=0):
    env = TetherSB3VecEnv(ENV_ID, num_envs=2, seed=seed)
    return PPO(
        policy,
        env,
        n_steps=16,
        batch_size=32,
        n_epochs=1,
        policy_kwargs=KWARGS,
        seed=seed,
        device="cpu",
    )


def _obs(model, phases):
    obs = np.zeros((len(phases), model.observation_space.shape[0]), dtype=np.float32)
    obs[:, OBS_COL.phase] = phases
    return th.as_tensor(obs)


def test_start_std_policy_widens_its_noise_at_the_start_only():
    model = _model(StartStdPolicy)
    log_std = model.policy.state_log_std(_obs(model, [0.0, 0.02, 1.0])).detach().numpy()
    assert np.allclose(log_std[0], -1.0) and np.allclose(log_std[2], -3.0, atol=1e-12)
    assert np.allclose(log_std[1], -3.0 + 2.0 * np.exp(-1.0))


@pytest.mark.parametrize("phase", [0.0, 0.01, 0.5])
def test_common_start_density_is_the_rank_one_gaussian(phase):
    model = _model(CommonStartPolicy)
    obs = _obs(model, [phase])
    dist = model.policy.get_distribution(obs)
    mean = dist.mode().detach().numpy()[0]
    sigma, c = np.exp(-3.0), np.exp(-1.0 - phase / 0.02)
    cov = sigma**2 * np.eye(3) + c**2 * np.ones((3, 3))
    actions = np.random.default_rng(1).normal(mean, 0.3, size=(5, 3)).astype(np.float32)
    expected = multivariate_normal(mean, cov).logpdf(actions)
    got = dist.log_prob(th.as_tensor(actions)).detach().numpy()
    assert np.allclose(got, expected, rtol=1e-5, atol=1e-4)
    assert np.isclose(dist.entropy().item(), multivariate_normal(mean, cov).entropy(), rtol=1e-5)
    th.manual_seed(0)
    samples = th.stack([dist.sample()[0] for _ in range(4000)]).detach().numpy()
    assert np.allclose(np.cov(samples.T), cov, atol=0.1 * cov.max())


def test_common_start_policy_trains_saves_and_loads(tmp_path):
    model = _model(CommonStartPolicy)
    model.learn(64)
    assert model.policy.start_log_std.shape == (1,)
    model.save(tmp_path / "m.zip")
    loaded = PPO.load(tmp_path / "m.zip", device="cpu")
    assert isinstance(loaded.policy, CommonStartPolicy)
    obs = _obs(model, [0.0, 0.3]).numpy()
    a, _ = model.predict(obs, deterministic=True)
    b, _ = loaded.predict(obs, deterministic=True)
    assert np.array_equal(a, b)
