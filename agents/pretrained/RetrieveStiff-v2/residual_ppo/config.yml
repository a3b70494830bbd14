env_id: tether_env/RetrieveStiff-v2
algo: residual_ppo
seed: 1
from_scratch: false
hyperparams:
  n_envs: 16
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  eval_freq: 100000
  n_eval_episodes: 32
  n_eval_envs: 32
  save_freq: 1000000
  report_episodes: 200
  n_timesteps: 300000
  residual:
    base: damper
    scale: 0.05
    fade: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -2.5
  env_kwargs: {}
  n_steps: 512
  batch_size: 2048
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 0.0001
  clip_range: 0.1
  ent_coef: 0.0
  max_grad_norm: 0.5
  backend: sb3
