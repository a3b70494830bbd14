# rl-baselines3-zoo-compatible PPO entries (zoo keys only: no BC warm start, no residual), for
#   python -m rl_zoo3.train --gym-packages tether_env --env tether_env/Deploy-v1 --algo ppo \
#       -conf train/hyperparams/ppo_zoo.yml
# zoo builds a DummyVecEnv of gym.make envs (~3k env steps/s with 16 envs here) instead of the native
# vector env that `python -m train` uses (~11k env steps/s): use it for comparisons, not budgets.
tether_env/Deploy-v0: &ppo
  n_timesteps: !!float 3e6
  policy: MlpPolicy
  n_envs: 16
  normalize: "{'norm_obs': True, 'norm_reward': True, 'gamma': 0.995}"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
  n_steps: 512
  batch_size: 2048
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
tether_env/Retrieve-v0: *ppo
# v1: Deploy-v1 has the settings of train/hyperparams/ppo.yml (PPO from scratch, fixed observation
# scale). Retrieve-v1 reuses that Deploy-v1 entry, not ppo.yml's Retrieve-v1 one (4M steps,
# log_std_init -3.5 and a curriculum on tau, which zoo keys cannot express; at the nominal tau
# nothing is learned, see ppo.yml).
tether_env/Deploy-v1: &ppo_v1
  n_timesteps: !!float 3e6
  policy: MlpPolicy
  n_envs: 16
  normalize: "{'norm_obs': False, 'norm_reward': True, 'gamma': 0.995}"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-4.5)"
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
tether_env/Retrieve-v1: *ppo_v1
tether_env/Deploy-v2: *ppo_v1
