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
