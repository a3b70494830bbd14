# Pilot (eighth session): the Retrieve-v2 recipe (train/hyperparams/ppo.yml) with the training reward's
# length shaping at the learner's discount (shaping_gamma 0.995).
default:
  n_timesteps: 3000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -4.5}
  env_kwargs: {}
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  eval_freq: 250000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 1000000
  report_episodes: 200

tether_env/Deploy-v2:
  learning_rate: lin_3e-4
  truncated_starts: {share: 0.5, steps: 64}
  policy: StartStdPolicy
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5, start_log_std_init: -2.0, phase_scale: 0.015}
  env_kwargs: {reward: {final_length: 1500.0, collapse: 700.0}}

tether_env/Retrieve-v1:
  n_timesteps: 4000000
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5}
  curriculum: {duration_orbits_range: [6.0, 8.0], steps: 3000000}

tether_env/Retrieve-v2:
  learning_rate: lin_3e-4
  truncated_starts: {share: 0.5, steps: 64}
  policy: StartStdPolicy
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5, start_log_std_init: -1.0, phase_scale: 0.015}
  env_kwargs: {reward: {final_length: 3000.0, collapse: 1200.0, shaping_gamma: 0.995}}
