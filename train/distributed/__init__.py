"""Distributed: many runs on Ray, each a training of the running group.

:mod:`.sweep` (Ray Tune sweeps over hyperparameters and seeds, ``python -m train.sweep``; the
sweep files in ``sweeps/``) and :mod:`.rllib` (RLlib PPO on any tether_env id, in its own venv,
``python -m train.rllib``).
"""
