# PPO with generalized state-dependent exploration (gSDE) from the behaviour-cloned actor.
# White Gaussian action noise ruins Retrieve episodes (any slack substep fails the episode), so the
# exploration here is a fixed random linear map of the policy's last hidden layer, resampled once
# per rollout (sde_sample_freq: -1): smooth in time and small (log_std_init -6). Keys as in ppo.yml;
# `use_sde` / `sde_sample_freq` go to the SB3 PPO constructor.
# Result (docs/results.md): it does NOT improve on the cloned policy. EvalCallback success stays at
# the BC value (84.4 %) until the first actor updates, then drifts to 82.8 %; best model = BC.
# Run two trainings side by side with NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 (see results.md).
default:
  n_timesteps: 2000000
  n_envs: 16
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}
  policy_kwargs: {net_arch: [128, 128], log_std_init: -6.0}
  env_kwargs: {}
  bc_warmstart: {expert: damper, rounds: 6, noise: 0.1, epochs: 100}
  freeze_actor_steps: 200000
  use_sde: true
  sde_sample_freq: -1
  n_steps: 512
  batch_size: 2048
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 1.0e-5
  clip_range: 0.1
  target_kl: 0.01
  ent_coef: 0.0
  max_grad_norm: 0.5
  eval_freq: 100000
  n_eval_episodes: 64
  n_eval_envs: 64
  save_freq: 1000000
  report_episodes: 200

tether_env/Retrieve-v0: {}
tether_env/Deploy-v0: {}
