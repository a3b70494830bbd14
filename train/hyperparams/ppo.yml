# PPO from scratch (no behaviour cloning, no classical controller in the policy or the loop), keyed
# by env id (rl-baselines3-zoo layout); an env's entry is merged over `default`. Budgets are sized
# for 2 CPU cores (torch 1 thread). The v1 observations are O(1) by design, so the observation
# normalisation is fixed (none) and only the reward is scaled. The initial action noise is small
# (log_std -4.5: std 0.011 of the action range): white noise pumps the undamped breathing mode,
# and at std >= 0.03 the policy learns to deploy short (a shorter, faster-spinning formation is
# tauter, so it survives the noise) instead of damping.
default:
  n_timesteps: 3000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: false, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -4.5}
  env_kwargs: {}
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  eval_freq: 250000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 1000000
  report_episodes: 200

# Deploy-v2, the main job (issue 22): a learning rate decaying linearly to 0 keeps the policy from
# swinging between checkpoints; half the sub-envs cut at 64 steps (time-limit truncations that SB3
# bootstraps, train.running.envs.TruncatedStarts) make starts, where the sine law fails, 0.84 % of
# each rollout instead of 0.11 % (0.5/64 + 0.5/900: 7.5x, train.running.envs.start_share); a
# start-dependent std (agents.policies.StartStdPolicy: log_std -2 at the start, fading to -3.5 by
# phase ~0.05) lets PPO move the first actions away from the sine law's 0 (the damper's are
# -0.83; short, slow scenarios slacken without that); and the training env's length weight is 1500 instead of v2's 300 (collapse 700 keeps
# the v2 guarantees), so that a tether parked short of its target costs 1.0 per metre instead of
# 0.2: with v2's weight PPO parked one reel's offset on 3 of 10 seeds (0-53.5 % success). The
# EvalCallback and the held-out report score v2's own reward (train.running.envs.make_eval_env
# drops env_kwargs' reward). Judged on 10 seeds drawn at random (docs/results.md, issue 22).
tether_env/Deploy-v2:
  learning_rate: lin_3e-4
  truncated_starts: {share: 0.5, steps: 64}
  policy: StartStdPolicy
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5, start_log_std_init: -2.0, phase_scale: 0.015}
  env_kwargs: {reward: {final_length: 1500.0, collapse: 700.0}}

# Retrieve starts with a tether only ~0.5 m stretched, and the sine law's initial rate jump slackens
# it within 3 steps whatever a policy with small noise tries, so nothing is learned at the nominal
# tau. The curriculum starts at tau ~ U[6, 8] orbits (where the sine law itself stays taut) and
# anneals tau to the task's U[0.5, 1.5] over 3M steps.
tether_env/Retrieve-v1:
  n_timesteps: 4000000
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5}
  curriculum: {duration_orbits_range: [6.0, 8.0], steps: 3000000}

# Retrieve-v2 (issue 22): at the nominal tau PPO learned everything but the start, whose first
# actions must reach ~+0.8 within a few steps; with the start over-sampled (truncated starts) and
# explored widely (StartStdPolicy, log_std -1 at the start) it learned the start but parked the
# offsets long (0 %). A length weight of 3000 in the training env's reward (collapse 1200 keeps the
# v2 guarantees; 1500 left tether 2 5-14 m short in a third of the episodes, 59 %) undoes the
# parking: pilot seed 772603 90.0 %, and 5 seeds drawn at random (docs/results.md). The
# EvalCallback and the held-out report score v2's own reward. The price: the ripple is not damped
# (median 0.14-0.2, the damper's 0.034), as the length term dominates the normalised return.
tether_env/Retrieve-v2:
  learning_rate: lin_3e-4
  truncated_starts: {share: 0.5, steps: 64}
  policy: StartStdPolicy
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5, start_log_std_init: -1.0, phase_scale: 0.015}
  env_kwargs: {reward: {final_length: 3000.0, collapse: 1200.0}}