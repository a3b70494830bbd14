"""Training and evaluation scripts: ``python -m train`` and ``python -m train.evaluate``.

Imports ``tether_env`` and ``agents``; nothing imports this package back.
"""
