# Diagnostic (issue 22 item 3): the stiffness-curriculum pilots' soft stage alone, for the whole
# budget: DeployStiff-v2 (0.1 deg step, its scenarios) on a tether of C = 1e6 m (the task's
# spread kept), the wide start-std recipe. The EvalCallback runs on the same soft tether (the
# env kwargs reach it): can PPO from scratch solve the 0.1 deg task where the tolerance is wide?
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
  eval_freq: 500000
  n_eval_episodes: 16
  n_eval_envs: 16
  save_freq: 2000000
  report_episodes: 100
tether_env/DeployStiff-v2:
  env_kwargs: {stiffness_m: 1.0e+6, reward: {final_length: 1500.0, collapse: 700.0}}
