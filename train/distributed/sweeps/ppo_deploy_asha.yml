# Random search with early stopping: 8 learning rates drawn log-uniformly x 2 seeds on the
# default task, 1M env steps each at most. Every trial reports its EvalCallback evaluation
# every 100k steps; ASHA stops the trials whose mean return is in the lower half at 200k, 400k
# and 800k steps (reduction factor 2), so most of the budget goes to the better half.
algo: ppo
timesteps: 1000000
seeds: [0, 1]
space:
  learning_rate: {loguniform: [3.0e-5, 1.0e-3]}
  eval_freq: 100000
num_samples: 8
cpus_per_trial: 1
scheduler: {name: asha, metric: return, grace_period: 200000, reduction_factor: 2}
