# TD3 from scratch, keyed by env id (same budget logic as sac.yml); not tuned.
default:
  n_timesteps: 600000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  policy_kwargs: {net_arch: [128, 128]}
  env_kwargs: {}
  learning_rate: 1.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  train_freq: 1
  gradient_steps: 2
  gamma: 0.995
  tau: 0.005
  action_noise_std: 0.02
  eval_freq: 75000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 500000
  report_episodes: 200
