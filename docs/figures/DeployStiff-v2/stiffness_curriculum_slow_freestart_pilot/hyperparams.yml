# Pilot (issue 22 item 3): the wide start-std recipe with a curriculum in stiffness: C = 1e6 m
# for the first 3M steps, stiffened geometrically to the task's 1e8 m by 9M (twice slower than the 6M pilot), the exploration std
# capped in proportion to 1e6 / C after the start only (log_std <= -3.5 + ln(1e6/C)); the start std
# (start_log_std, init -1) is left to PPO, so the step-0 action can still move by O(1) on a stiff tether.
default:
  n_timesteps: 10000000
  n_envs: 16
  policy: StartStdPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5, start_log_std_init: -1.0, phase_scale: 0.015}
  n_steps: 1024
  batch_size: 4096
  n_epochs: 10
  gamma: 0.9995
  gae_lambda: 0.995
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  truncated_starts: {share: 0.5, steps: 64}
  stiffness_curriculum: {start: 1.0e6, begin: 3000000, end: 9000000, log_std_caps: {log_std: -3.5}}
  eval_freq: 500000
  n_eval_episodes: 16
  n_eval_envs: 16
  save_freq: 2000000
  report_episodes: 100
tether_env/DeployStiff-v2:
  env_kwargs: {reward: {final_length: 1500.0, collapse: 700.0}}
tether_env/RetrieveStiff-v2:
  env_kwargs: {reward: {final_length: 3000.0, collapse: 1200.0}}
