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
  n_timesteps: 30000000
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
  # lost it by 23M as the statistics moved; it ran 27.3M of an 80M budget). Preserved
  # statistics (obs_stats: preserved, warmup_episodes: 64; repaired in the tenth session) keep
  # the start, but their pilots fail the rest of the episode and score 0 % on the EvalCallback,
  # where this recipe's best policy scores 39.0 % held out on RetrieveStiff-v2; so they are an
  # option (agents.ars), not the default (docs/results.md, "ARS: why the frozen and preserved").
  horizon_start: 250
  horizon_doubling: 5000000
  obs_stats: online

# RetrieveStiff-v2 (issue 22 item 3, docs/results.md, "ARS: a late stage along the schedule
# phase"): the preserved statistics keep the start as the horizon grows, and from 30M env steps
# (whole episodes from ~26M) the late stage searches only the weights on the schedule phase
# (field 18: 0 at the start, 1 at the end) in raw units, which shift the late reel rates and the
# final lengths and leave the start alone. Seed 286705, drawn at random: 74.5 % on 1000 paired
# held-out episodes against the smooth law's 70.3 % (exact McNemar p = 0.037; the damper 86.5 %
# on 200), in 58 min beside another training; untied, seed 504350 ended at 0 %. With the
# actions' weights tied across the tethers (tied_groups: tethers, the twelfth session) two
# random seeds, 866665 and 671225, score 93.0 % and 97.0 % on 100 held-out episodes (the damper:
# 86.0 %; docs/results.md, "ARS with the tethers' weights tied").
tether_env/RetrieveStiff-v2:
  n_timesteps: 50000000
  obs_stats: preserved
  warmup_episodes: 64
  subspace: {from: 30000000, fields: [18], delta_std: 0.05, learning_rate: 0.05}
  tied_groups: tethers

# DeployStiff-v2 (issue 22 item 3, docs/results.md, "ARS with the tethers' weights tied"): the
# RetrieveStiff-v2 recipe with every perturbation moving the three tethers' actions alike
# (tied_groups: tethers; agents.ars), a search in 22 dimensions instead of 120. Untied, no
# DeployStiff-v2 run had a success on its EvalCallback; tied, both seeds run (11, the pilots', and
# 694842, drawn at random) reached 100 % of 32 whole episodes by 28.8M env steps.
tether_env/DeployStiff-v2:
  n_timesteps: 50000000
  obs_stats: preserved
  warmup_episodes: 64
  subspace: {from: 30000000, fields: [18], delta_std: 0.05, learning_rate: 0.05}
  tied_groups: tethers
