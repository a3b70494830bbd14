env_id: tether_env/RetrieveStiff-v2
algo: ars
seed: 671225
from_scratch: true
hyperparams:
  n_envs: 64
  policy: LinearPolicy
  normalize:
    norm_obs: true
    norm_reward: false
  eval_freq: 5760000
  n_eval_episodes: 32
  n_eval_envs: 32
  save_freq: 11520000
  report_episodes: 100
  n_timesteps: 50000000
  policy_kwargs:
    with_bias: true
  env_kwargs: {}
  n_delta: 32
  n_top: 16
  delta_std: 0.003
  learning_rate: 0.003
  candidate_episodes: 1
  horizon_start: 250
  horizon_doubling: 5000000
  obs_stats: preserved
  warmup_episodes: 64
  subspace:
    from: 30000000
    fields:
    - 18
    delta_std: 0.05
    learning_rate: 0.05
  tied_groups: tethers
  backend: sb3
