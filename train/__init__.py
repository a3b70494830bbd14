"""Training, evaluation and studies of the benchmark's agents, in four groups::

    group         what it holds                             modules
    reporting     held-out scores of any policy, results    evaluate, aggregate, compare,
                  over seeds, shipping an agent             baseline_table, ship, tables
    running       one training run, CLI to run directory    cli, runconfig, config, run, envs,
                                                            replay, callbacks, bc, rundir, seeds,
                                                            threads
    distributed   many runs on Ray                          sweep/ (Tune), sweeps/*.yml, rllib
    studies       experiments on the benchmark itself       homotopy, feasibility, decentralised,
                                                            control_precision, linear_policy

The groups import in one direction: reporting imports no other group, running imports reporting
(a run ends with its held-out report), distributed and studies import both and not each other.
``hyperparams/*.yml`` stays at the top: running, the sweeps, the decentralised runs and rl-zoo3
read it, and the shipped agents' command lines name ``train/hyperparams/``.

The top level holds only the commands, as users type them; each is an entry module of four lines
that calls its group's ``main``::

    python -m train                  running.cli (train/__main__.py)
    python -m train.evaluate         reporting.evaluate
    python -m train.aggregate        reporting.aggregate
    python -m train.compare          reporting.compare
    python -m train.baseline_table   reporting.baseline_table
    python -m train.ship             reporting.ship
    python -m train.sweep            distributed.sweep
    python -m train.rllib            distributed.rllib
    python -m train.homotopy         studies.homotopy
    python -m train.feasibility      studies.feasibility
    python -m train.decentralised    studies.decentralised
    python -m train.control_precision studies.control_precision
    python -m train.linear_policy    studies.linear_policy

Short entry modules, not the dotted paths (``python -m train.reporting.evaluate``) nor a
dispatcher (``python -m train evaluate``): the commands are the public interface, named by the
README, the docs, CI, the tests and every run's and shipped agent's ``command.txt``, so they stay
as they were; the grouping is for readers of the code, not for users. Both alternatives would
change every recorded command, and a dispatcher's subcommands would share ``python -m train``'s
argument list with the main job. ``tests/train/test_layout.py`` checks all of this.

Imports ``tether_env`` and ``agents``; nothing imports this package back.
"""
