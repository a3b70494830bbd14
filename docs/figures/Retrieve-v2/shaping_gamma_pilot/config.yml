env_id: tether_env/Retrieve-v2
algo: ppo
seed: 88314
from_scratch: true
hyperparams:
  n_envs: 16
  policy: StartStdPolicy
  normalize:
    norm_obs: false
    norm_reward: true
  eval_freq: 250000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 1000000
  report_episodes: 200
  n_timesteps: 3000000
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -3.5
    start_log_std_init: -1.0
    phase_scale: 0.015
  env_kwargs:
    reward:
      final_length: 3000.0
      collapse: 1200.0
      shaping_gamma: 0.995
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  truncated_starts:
    share: 0.5
    steps: 64
  backend: sb3
