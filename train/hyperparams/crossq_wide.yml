# CrossQ from scratch with SBX's default critic, [1024, 1024] (the paper's is 2048 wide; SBX's
# note: its authors found a wider critic significantly better than [256, 256]); otherwise
# crossq.yml. Slower per env step than crossq.yml on CPU (docs/training.md, the throughput
# table). Not tuned.
default:
  backend: sbx
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs:
    net_arch: {pi: [256, 256], qf: [1024, 1024]}
    batch_norm: true
    batch_norm_actor: true
    batch_norm_momentum: 0.99
    optimizer_kwargs: {b1: 0.5}
  env_kwargs: {}
  learning_rate: 1.0e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 2
  policy_delay: 3
  gamma: 0.995
  ent_coef: auto_0.01
  target_entropy: -9.0
  eval_freq: 100000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 500000
  report_episodes: 200
