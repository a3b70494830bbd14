# PPO on the default task (tether_env.DEFAULT_ENV_ID; --env overrides) with the base config of
# train/hyperparams/ppo.yml: learning rate x 2 seeds, 4 trials of 300k env steps, two at a time
# on 2 cores (one trial per core). Configurations are ranked by their mean over the two seeds.
algo: ppo
timesteps: 300000
seeds: [0, 1]
space:
  learning_rate: {grid: [1.0e-4, 3.0e-4]}
  eval_freq: 100000
num_samples: 1
cpus_per_trial: 1
