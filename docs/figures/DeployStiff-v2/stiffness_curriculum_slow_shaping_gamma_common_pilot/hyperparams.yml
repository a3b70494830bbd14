# Pilot (issue 22 item 3, eighth session): the slow stiffness curriculum, the training reward's shaping
# at the learner's discount (shaping_gamma 0.9995), a constant learning rate, and the start's wide
# exploration one draw shared by the three reels (CommonStartPolicy; its std capped at e^1.3 x 1e6 / C).
default:
  n_timesteps: 10000000
  n_envs: 16
  policy: CommonStartPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5, start_log_std_init: -1.0, phase_scale: 0.015}
  n_steps: 1024
  batch_size: 4096
  n_epochs: 10
  gamma: 0.9995
  gae_lambda: 0.995
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  truncated_starts: {share: 0.5, steps: 64}
  stiffness_curriculum: {start: 1.0e6, begin: 3000000, end: 9000000, log_std_caps: {log_std: -3.5, start_log_std: 1.3}}
  eval_freq: 500000
  n_eval_episodes: 16
  n_eval_envs: 16
  save_freq: 2000000
  report_episodes: 100
tether_env/DeployStiff-v2:
  env_kwargs: {reward: {final_length: 1500.0, collapse: 700.0, shaping_gamma: 0.9995}}
tether_env/RetrieveStiff-v2:
  env_kwargs: {reward: {final_length: 3000.0, collapse: 1200.0, shaping_gamma: 0.9995}}
