# ARS from scratch (sb3-contrib's augmented random search, agents.ars: each +/- pair of
# perturbations is run on common scenarios, and env steps are counted once). ARS ranks whole
# episodes by the task's own undiscounted return, so it needs no discount and no reward scale: the
# observations are normalised (VecNormalize's running mean and std, which ARS applies to every
# candidate), the reward is not. One update runs 2 n_delta candidates on n_eval_episodes episodes
# each (n_envs sub-envs run them side by side): 32 x 2 = 64 episodes, ~576k env steps on a stiff
# task (~8,900 control steps an episode). The policy is linear in the normalised observation,
# with a bias, its actions clipped to [-1, 1]; it starts at zero (the sine law's action).
default:
  n_timesteps: 120000000
  n_envs: 64
  policy: LinearPolicy
  policy_kwargs: {with_bias: true}
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {}
  n_delta: 16
  n_top: 8
  delta_std: 0.02
  learning_rate: 0.02
  candidate_episodes: 2
  n_eval_episodes: 32
  n_eval_envs: 32
  eval_freq: 5760000
  save_freq: 11520000
  report_episodes: 100
