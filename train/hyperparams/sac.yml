# SAC from scratch (no behaviour cloning, no classical controller in the policy or the loop), keyed
# by env id. SAC's tanh-squashed Gaussian keeps actions inside [-1, 1] (no parked mean past the
# clip); a low target entropy keeps the exploration noise small. One gradient step per 8 env steps
# keeps a run CPU-sized.
default:
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs: {net_arch: [256, 256]}
  env_kwargs: {}
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 2
  gamma: 0.995
  tau: 0.005
  ent_coef: auto_0.01
  target_entropy: -9.0
  eval_freq: 100000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 500000
  report_episodes: 200
