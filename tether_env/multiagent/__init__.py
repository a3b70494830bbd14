"""Multi-agent formation: each satellite reels its own tether.

* :mod:`.satellites` - what each satellite observes of the single env's observation and which
  entries of its action it sets (numpy only);
* :mod:`.parallel` - the PettingZoo Parallel env (``parallel_env(env_id)``) and its AEC form
  (``env(env_id)``), over the single env: needs the ``marl`` extra (pettingzoo);
* :mod:`.vector` - the agents of many formations as the rows of one Gymnasium vector env with an
  agent-id feature, over the native vector env (shared-parameter training; numpy only);
* :mod:`.sb3` - the same for Stable-Baselines3 (needs the ``train`` extra).

``import tether_env`` imports none of these; ``parallel_env``, ``env`` and
``TetherFormationParallelEnv`` are loaded from :mod:`.parallel` (and with it pettingzoo) on
first use, so the numpy-only modules work without the extra.
"""

from __future__ import annotations

from typing import Any

from .satellites import AGENTS

_FROM_PARALLEL = ("parallel_env", "env", "TetherFormationParallelEnv")

__all__ = ["AGENTS", *_FROM_PARALLEL]


def __getattr__(name: str) -> Any:
    if name in _FROM_PARALLEL:
        from . import parallel

        return getattr(parallel, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
