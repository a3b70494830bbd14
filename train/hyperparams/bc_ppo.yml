# Behaviour-cloned PPO (algo bc_ppo): the actor starts as a clone of the shaping + damper
# controller, then PPO fine-tunes it. These are the settings of the v0 agents shipped as
# agents/pretrained/*-v0/bc_ppo (formerly named "ppo"); keyed by env id, merged over `default`.
default:
  n_timesteps: 3000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  env_kwargs: {}
  n_steps: 512
  batch_size: 2048
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  eval_freq: 250000
  n_eval_episodes: 32
  save_freq: 1000000
  report_episodes: 200

# Pure agent: the actor is warm-started by behaviour cloning of the shaping+damper controller
# (train/running/bc.py; observation statistics then stay fixed), the critic is trained alone for the first
# 200k steps, then PPO fine-tunes both on the task reward with small steps and little noise (the
# task punishes noisy reel rates hard). EvalCallback keeps the best model. No classical
# controller runs inside the shipped policy.
tether_env/Deploy-v0: &bc
  n_timesteps: 1500000
  policy_kwargs: {net_arch: [128, 128], log_std_init: -4.0}
  bc_warmstart: {expert: damper, rounds: 6, noise: 0.1, epochs: 100}
  freeze_actor_steps: 200000
  learning_rate: 3.0e-5
  n_epochs: 5
  clip_range: 0.1
  target_kl: 0.02
  n_eval_episodes: 64
  n_eval_envs: 64
  eval_freq: 150000

tether_env/Retrieve-v0: *bc
tether_env/Deploy-v1: *bc
tether_env/Retrieve-v1: *bc
tether_env/Deploy-v2: *bc
tether_env/Retrieve-v2: *bc
