# Behaviour-cloned SAC (algo bc_sac), the settings of agents/pretrained/*-v0/bc_sac (formerly
# named "sac"). SAC hyperparameters keyed by env id. One gradient step per 8 env steps (16 envs,
# 2 gradient steps per vector step) keeps a run CPU-sized. The actor is warm-started by behaviour cloning of
# the damper (train/running/bc.py) and frozen while the critics learn for the first 150k steps.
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
  ent_coef: auto_0.001
  target_entropy: -9.0
  bc_warmstart: {expert: damper, rounds: 6, noise: 0.1, epochs: 100, log_std: -4.0}
  freeze_actor_steps: 150000
  eval_freq: 75000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 500000
  report_episodes: 200
