# TQC from scratch (no behaviour cloning, no classical controller in the policy or the loop), keyed
# by env id; runs on SBX (backend: sbx, the jax extra). Truncated Quantile Critics (Kuznetsov et
# al. 2020): SAC with distributional critics, n_critics x n_quantiles quantiles, the top
# top_quantiles_to_drop_per_net of each net dropped from the target (TQC's defaults: 2 critics, 25
# quantiles, drop 2). Everything else is sac.yml's, so that the two compare like for like: the same
# network, low target entropy and one gradient step per 8 env steps (2 per 16-env step). Not tuned.
default:
  backend: sbx
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs: {net_arch: [256, 256], n_quantiles: 25, n_critics: 2}
  env_kwargs: {}
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 2
  gamma: 0.995
  tau: 0.005
  top_quantiles_to_drop_per_net: 2
  ent_coef: auto_0.01
  target_entropy: -9.0
  eval_freq: 100000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 500000
  report_episodes: 200

# The baseline table of issue 22 (docs/results.md): the training env of ppo.yml's entry for the
# same task, so that the learners compare on one environment (half the sub-envs cut at 64 steps,
# the training reward's stronger length term; the EvalCallback and the held-out report score v2's
# own reward), at a budget of 500k env steps (two trainings at once fit ~15 min each on 2 cores),
# evaluated every 50k. Not tuned: written before the first run.
tether_env/Deploy-v2:
  n_timesteps: 500000
  eval_freq: 50000
  truncated_starts: {share: 0.5, steps: 64}
  env_kwargs: {reward: {final_length: 1500.0, collapse: 700.0}}

tether_env/Retrieve-v2:
  n_timesteps: 500000
  eval_freq: 50000
  truncated_starts: {share: 0.5, steps: 64}
  env_kwargs: {reward: {final_length: 3000.0, collapse: 1200.0}}
