"""Hyperparameter and seed sweeps with Ray Tune: ``python -m train.sweep NAME``.

    python -m train.sweep ppo_deploy                        # local Ray, one trial per core
    python -m train.sweep ppo_deploy --address HOST:6379    # an existing cluster (or RAY_ADDRESS)
    python -m train.sweep --resume runs/sweeps/ppo_deploy   # finish an interrupted sweep

``NAME`` is ``train/distributed/sweeps/NAME.yml`` or a path to such a file. Each trial is one
:func:`train.running.run.train` training with its usual run directory (``OUT/runs/TRIAL_ID``). A
trial reports to Ray Tune at every EvalCallback evaluation (success rate, mean return, env step)
with a checkpoint (the model and its VecNormalize statistics), so a scheduler (``scheduler: asha``)
can stop weak trials early, and a failed or interrupted trial restarts from its last
evaluation (``max_failures`` retries, ``--resume OUT``). The results come from Tune's
``ResultGrid``: configurations are compared at equal budgets (each at the last evaluation all
its seeds reached, :mod:`.ranking`), by mean success over seeds, then mean return, with the
spread (min, max, seeds); every trial is listed below them. ``OUT/results.md`` and
``OUT/results.json`` (default OUT: ``runs/sweeps/NAME``); Tune's own state lives in OUT too.

Sweep file keys (``train/distributed/sweeps/ppo_deploy.yml`` is an example):

* ``env_id``, ``algo`` (as in ``python -m train``), ``config`` (base hyperparameter YAML;
  default ``train/hyperparams/ALGO.yml``), ``timesteps``, ``n_envs`` (None: the config's);
* ``seeds``: training seeds, always a grid (every configuration runs with every seed; no two
  seeds share a sub-env scenario stream, see :mod:`train.running.seeds`);
* ``space``: hyperparameter -> ``{grid: [...]}``, ``{choice: [...]}``, ``{uniform: [lo, hi]}``,
  ``{loguniform: [lo, hi]}``, ``{randint: [lo, hi]}`` or a fixed value; a dotted key
  (``policy_kwargs.net_arch``) sets an entry of a nested dict;
* ``num_samples``: how often the grid is repeated with fresh random draws (random search);
* ``cpus_per_trial`` (default 1): Ray resources of a trial, and its numba, OpenMP and torch
  thread count, so concurrent trials do not fight over the cores;
* ``report``: also run the 200-episode held-out report in every run directory (default false:
  the sweep compares on the EvalCallback seeds; evaluate the winner with ``train.evaluate``);
* ``scheduler`` (default none: every trial runs its budget): ``{name: asha, metric: return,
  grace_period: STEPS, reduction_factor: 2}``, Tune's ASHA on the EvalCallback reports, in env
  steps (``metric``: ``return`` or ``success``; ``grace_period``: the first rung, at least one
  ``eval_freq``); a stopped trial keeps its run directory without ``model.zip``;
* ``max_failures`` (default 1): how often Tune restarts a failed trial (from its last
  checkpoint; a trial that failed before its first evaluation starts afresh, and the failed
  attempt's directory is kept as ``TRIAL_ID.failedK``).

The package, one module per idea: :mod:`.grid` (the sweep file and its search space),
:mod:`.schedulers` (ASHA), :mod:`.trial` (Tune's trainable), :mod:`.search` (Ray and the Tuner),
:mod:`.ranking` (trials and configurations at equal budgets), :mod:`.report` (results.md and
results.json), :mod:`.preflight` (the refusals before Ray starts) and :mod:`.cli`.
"""

from __future__ import annotations

from .cli import main, parser  # noqa: E402,I001 - reads this package's docstring
from .grid import (
    SAMPLERS,
    SWEEPS_DIR,
    SweepSpec,
    load_sweep,
    param_space,
    sampler,
    set_dotted,
    sweep_path,
    trial_budget,
    trial_hyperparams,
)
from .ranking import METRICS, config_rows, rank, result_rows, trial_status
from .report import RESULTS_JSON, RESULTS_MD, results_table, write_results
from .schedulers import TIME_ATTR, check_scheduler, make_scheduler
from .search import SWEEP_FILE, init_ray, run_sweep, thread_env
from .trial import (
    CHECKPOINT_META,
    TRIAL_HYPERPARAMS,
    TuneReport,
    evaluation_metrics,
    restore_checkpoint,
    run_trial,
    set_aside,
    set_threads,
    trial,
    trial_argv,
    trial_metrics,
)

__all__ = [
    "CHECKPOINT_META",
    "METRICS",
    "RESULTS_JSON",
    "RESULTS_MD",
    "SAMPLERS",
    "SWEEPS_DIR",
    "SWEEP_FILE",
    "TIME_ATTR",
    "TRIAL_HYPERPARAMS",
    "SweepSpec",
    "TuneReport",
    "check_scheduler",
    "config_rows",
    "evaluation_metrics",
    "init_ray",
    "load_sweep",
    "main",
    "make_scheduler",
    "param_space",
    "parser",
    "rank",
    "restore_checkpoint",
    "result_rows",
    "results_table",
    "run_sweep",
    "run_trial",
    "sampler",
    "set_aside",
    "set_dotted",
    "set_threads",
    "sweep_path",
    "thread_env",
    "trial",
    "trial_argv",
    "trial_budget",
    "trial_hyperparams",
    "trial_metrics",
    "trial_status",
    "write_results",
]
