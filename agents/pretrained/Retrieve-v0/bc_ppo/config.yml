env_id: tether_env/Retrieve-v0
algo: bc_ppo
seed: 0
hyperparams:
  n_envs: 16
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  eval_freq: 150000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 1000000
  report_episodes: 200
  n_timesteps: 1500000
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -4.0
  env_kwargs: {}
  n_steps: 512
  batch_size: 2048
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-05
  clip_range: 0.1
  ent_coef: 0.0
  max_grad_norm: 0.5
  bc_warmstart:
    expert: damper
    rounds: 6
    noise: 0.1
    epochs: 100
  freeze_actor_steps: 200000
  target_kl: 0.02
