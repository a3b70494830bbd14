# CrossQ from scratch (no behaviour cloning, no classical controller in the policy or the loop),
# keyed by env id; runs on SBX (backend: sbx, the jax extra). CrossQ (Bhatt et al., ICLR 2024):
# SAC without target networks (so no tau), batch renormalisation in the critic and the actor
# (current and next state-action pairs through the critic in one batch), Adam with b1 = 0.5,
# learning rate 1e-3 and one actor update per 3 critic updates (policy_delay 3): the paper's and
# SBX's defaults. The rest is sac.yml's, so that they compare like for like: networks [256, 256],
# low target entropy, one gradient step per 8 env steps (2 per 16-env step; the paper runs 1 per
# env step, too many for 2 cores). The paper's critic is wider, 2048 (SBX's default 1024; SBX's
# note: CrossQ works with [256, 256], and its authors found a wider critic significantly better):
# crossq_wide.yml, slower per env step on CPU (docs/training.md, the throughput table). Not tuned.
default:
  backend: sbx
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs:
    net_arch: {pi: [256, 256], qf: [256, 256]}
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
