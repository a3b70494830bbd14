"""What the training statistics see under truncated starts (``train.running.envs``): the episode
statistics describe whole episodes of the task, not the cuts; the reward scale sees every row."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize, unwrap_vec_wrapper

from train.running.envs import (
    TruncatedStarts,
    WholeEpisodeMonitor,
    make_train_env,
    start_share,
)

ENV_ID = "tether_env/Deploy-v2"
N, STEPS, GAMMA = 4, 16, 0.995
RUN = {
    "normalize": {"norm_obs": False, "norm_reward": True},
    "truncated_starts": {"share": 0.5, "steps": STEPS},
}


def test_start_share_is_the_samples_fraction_of_starts():
    # 8 of 16 rows cut at 64 steps, the others 900-step episodes: 0.84 %, 7.5x the uncut 1/900
    assert abs(start_share(0.5, 64) - 0.00837) < 1e-5
    assert abs(start_share(0.5, 64) * 900 - 7.53) < 0.01


def test_cut_episodes_stay_out_of_the_episode_statistics_and_whole_ones_count():
    env = make_train_env(ENV_ID, N, seed=5, run=RUN, gamma=GAMMA)
    starts = unwrap_vec_wrapper(env, TruncatedStarts)
    assert isinstance(unwrap_vec_wrapper(env, WholeEpisodeMonitor), WholeEpisodeMonitor)
    env.reset()
    logged, cuts = [], 0
    zero = np.zeros((N, 3), dtype=np.float32)
    for _ in range(905):  # one whole 900-step episode on each uncut row
        _, _, dones, infos = env.step(zero)
        for i in np.flatnonzero(dones):
            if starts.cut[i]:
                cuts += 1
                assert infos[i][TruncatedStarts.CUT_KEY] and infos[i]["TimeLimit.truncated"]
                assert "episode" not in infos[i] and "is_success" not in infos[i]
            else:
                assert TruncatedStarts.CUT_KEY not in infos[i]
                logged.append(infos[i]["episode"]["l"])
    assert cuts == starts.cut.sum() * (905 // STEPS)
    assert len(logged) >= (~starts.cut).sum() and all(n > STEPS for n in logged)


def test_reward_scale_is_fitted_on_every_rows_return_accumulator_cuts_included():
    """On purpose (train.running.envs.make_train_env): fitted on the whole-episode rows only, PPO
    learned far less on Deploy-v2 (docs/results.md)."""
    env = make_train_env(ENV_ID, N, seed=6, run=RUN, gamma=GAMMA)
    assert isinstance(env, VecNormalize)
    cut = unwrap_vec_wrapper(env, TruncatedStarts).cut
    oracle, returns = RunningMeanStd(shape=()), np.zeros(N)
    env.reset()
    rng = np.random.default_rng(0)
    for _ in range(3 * STEPS):
        _, _, dones, _ = env.step(rng.uniform(-0.2, 0.2, (N, 3)).astype(np.float32))
        returns = returns * GAMMA + env.get_original_reward()
        oracle.update(returns)
        returns[dones] = 0.0  # the cut rows' every STEPS steps
    assert cut.any() and not cut.all()
    assert np.isclose(env.ret_rms.var, oracle.var, rtol=1e-12)
    assert np.isclose(env.ret_rms.count, oracle.count)
