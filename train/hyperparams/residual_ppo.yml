# Residual PPO: the agent's action in [-1, 1] x scale is added to the ShapingDamperPolicy's action
# (agents/residual.py). The correction fades out with the schedule phase, so in the settle phase
# the damper alone lands the lengths; EvalCallback keeps the best model.
default:
  n_timesteps: 1500000
  n_envs: 16
  policy: MlpPolicy
  residual: {base: damper, scale: 0.3, fade: true}
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.5}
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
  eval_freq: 150000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 1000000
  report_episodes: 200

# The damper already deploys every scenario; a gentle correction (small noise and steps) keeps it.
tether_env/Deploy-v0:
  policy_kwargs: {net_arch: [64, 64], log_std_init: -2.5}
  learning_rate: 1.0e-4
  clip_range: 0.1

# Issue 22 item 4 (an agent at the damper): the gentle correction of Deploy-v0, 1M steps,
# EvalCallback every 100k. Deploy-v2 and Retrieve-v2 ship the final model (= the damper on 200
# held-out episodes); on DeployStiff-v2 training past 100k steps degraded the damper (final model
# 86 %), so the shipped model is the EvalCallback best (docs/results.md). RetrieveStiff-v2: none.
tether_env/Retrieve-v2: &gentle
  n_timesteps: 1000000
  policy_kwargs: {net_arch: [64, 64], log_std_init: -2.5}
  learning_rate: 1.0e-4
  clip_range: 0.1
  eval_freq: 100000
tether_env/DeployStiff-v2: *gentle
tether_env/Deploy-v2: *gentle

# The stiff tasks' tethers ring at a tenth of a degree; a correction of at most 0.05 on the damper
# (scale) and 300k steps keep it near the damper. ReconfigureStiff-v2 (issue 24): 100.0 % on 200
# held-out episodes, as the damper. RetrieveStiff-v2 (issue 22 item 4): the same settings,
# written before its first run.
tether_env/ReconfigureStiff-v2: &stiff
  n_timesteps: 300000
  residual: {base: damper, scale: 0.05, fade: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -2.5}
  learning_rate: 1.0e-4
  clip_range: 0.1
  eval_freq: 100000
  n_eval_episodes: 32
  n_eval_envs: 32
tether_env/RetrieveStiff-v2: *stiff
