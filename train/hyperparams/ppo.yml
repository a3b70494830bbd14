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

# Deploy-v2, the main job (issue 17): a learning rate decaying linearly to 0 keeps the policy from
# swinging by tens of points between checkpoints, and half the sub-envs cut at 64 steps
# (time-limit truncations that SB3 bootstraps, train.running.envs.TruncatedStarts) make starts, where most
# failures are, 0.84 % of each rollout instead of 0.11 % (0.5/64 + 0.5/900: 7.5x,
# train.running.envs.start_share). Pilot seed 542679, 3M steps, 200 held-out episodes: constant 3e-4
# 91.5 %; lin_3e-4 93.0 % with the truncated starts. A start-dependent std
# (agents.policies.StartStdPolicy, docs/figures/Deploy-v2/startstd/config.yml) removes the early
# slack but parks one tether's offset on 3 of 10 seeds (issue 22, docs/results.md): not the default.
tether_env/Deploy-v2:
  learning_rate: lin_3e-4
  truncated_starts: {share: 0.5, steps: 64}

# Retrieve starts with a tether only ~0.5 m stretched, and the sine law's initial rate jump slackens
# it within 3 steps whatever a policy with small noise tries, so nothing is learned at the nominal
# tau. The curriculum starts at tau ~ U[6, 8] orbits (where the sine law itself stays taut) and
# anneals tau to the task's U[0.5, 1.5] over 3M steps.
tether_env/Retrieve-v1:
  n_timesteps: 4000000
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5}
  curriculum: {duration_orbits_range: [6.0, 8.0], steps: 3000000}

# Retrieve-v2: the v2 reward's graded slack signal leaves only the start to learn (the ripple and
# final lengths reach the damper's within 2M steps at the nominal tau, but the first actions stay
# ~0 where +0.8 is needed). The tau curriculum starts where the sine law's start stays taut and
# moves the needed first action from ~0 to +0.8 gradually; v2 has no cliff on the way.
tether_env/Retrieve-v2:
  n_timesteps: 3500000
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5}
  curriculum: {duration_orbits_range: [6.0, 8.0], steps: 2500000}
