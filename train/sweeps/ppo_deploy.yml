# PPO on Deploy (behaviour-cloning warm start of train/hyperparams/ppo.yml): fine-tuning learning
# rate x 2 seeds, 4 trials of 300k steps. About 10 min with two trials at a time on 2 free cores.
env_id: tether_env/Deploy-v0
algo: ppo
timesteps: 300000
seeds: [0, 1]
space:
  learning_rate: {grid: [3.0e-5, 1.0e-4]}
  eval_freq: 100000
num_samples: 1
cpus_per_trial: 1
