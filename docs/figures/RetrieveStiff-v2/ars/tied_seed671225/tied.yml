# ARS from scratch (sb3-contrib's augmented random search, agents.ars: each +/- pair of
# perturbations is run on common scenarios, and env steps are counted once). ARS ranks whole
# episodes by the task's own undiscounted return, so it needs no discount and no reward scale: the
# observations are normalised (VecNormalize's running mean and std, which ARS applies to every
# candidate), the reward is not. One update runs 2 n_delta candidates on candidate_episodes
# episodes each (ARS's n_eval_episodes; n_envs sub-envs run them side by side): 64 x 1 = 64
# episodes, ~570k env steps on a stiff task (~8,900 control steps an episode).
# The stiff tether leaves a narrow ridge: with perturbations of std 0.02 or 0.01 (steps 0.02,
# 0.01; 16 pairs, 2 episodes each) the EvalCallback return fell on both stiff tasks within 12-17M
# steps (docs/results.md, "ARS on the stiff tasks"); hence 0.003, with 32 pairs of 1 episode. The
# policy is linear in the normalised observation, with a bias, its actions clipped to [-1, 1]; it
# starts at zero (the sine law's action).
default:
  n_timesteps: 50000000
  n_envs: 64
  policy: LinearPolicy
  policy_kwargs: {with_bias: true}
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {}
  n_delta: 32
  n_top: 16
  delta_std: 0.003
  learning_rate: 0.003
  candidate_episodes: 1
  n_eval_episodes: 32
  n_eval_envs: 32
  eval_freq: 5760000
  save_freq: 11520000
  report_episodes: 100
  # the horizon curriculum: candidates scored on their first 250 steps, doubling every 5M env
  # steps (whole episodes from ~26M), the observation statistics updated online (the
  # horizon_pilot of docs/results.md, "ARS on the stiff tasks", which learnt the start and then
  # lost it by 23M as the statistics moved; it ran 27.3M of an 80M budget). Neither statistics
  # fix tried (frozen after a warm-up; preserved) learnt the start at all, so they are options
  # (agents.ars: obs_stats, warmup_episodes), not the default.
  horizon_start: 250
  horizon_doubling: 5000000
  obs_stats: preserved
  warmup_episodes: 64
  # from 30M env steps (whole episodes from ~26M) the perturbations move only the weights on
  # the schedule phase (field 18), in raw units: 0 at the start, 1 at the end
  subspace: {from: 30000000, fields: [18], delta_std: 0.05, learning_rate: 0.05}
  # the actions' weights tied across the tethers (agents.ars: tied_groups)
  tied_groups: tethers
