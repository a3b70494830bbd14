"""numba's on-disk cache, keyed by the package's source.

numba invalidates a cached function when its own file changes, not when a compiled function it
calls (in another module) changes: after an edit to, say, a task version's reward, the cached env
step would keep running the old reward. So unless the user chose ``NUMBA_CACHE_DIR``, the cache
lives in a directory named by a digest of every source file of the package: any edit compiles
afresh (about a minute), and an unchanged checkout reuses its cache.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parent


def source_digest(root: Path = PACKAGE_ROOT) -> str:
    """Digest of the names and contents of every ``*.py`` file under ``root``."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir(root: Path = PACKAGE_ROOT) -> Path:
    """``$XDG_CACHE_HOME/tether_env/numba/<digest>`` (``~/.cache`` by default)."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "tether_env" / "numba" / source_digest(root)


def use_source_keyed_cache() -> None:
    """Point numba's cache at :func:`cache_dir` unless ``NUMBA_CACHE_DIR`` is set. Must run
    before any compiled function of the package is defined (``tether_env/__init__`` does)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    numba.config.CACHE_DIR = str(cache_dir())


def _compile_step_kernels() -> None:
    """The env's batched steps (serial and parallel), compiled from their argument types, without
    running them: they need no reset, so they compile beside :func:`_compile_resets`."""
    import numba
    import numpy as np

    from .envs import core
    from .envs.batch import EpisodeBatch
    from .envs.config import TaskConfig

    task = TaskConfig()
    batch = EpisodeBatch.allocate(2, task)
    action = np.zeros((2, task.action_dim))
    args = (*batch.rows, action, batch.codes, np.ones(2, dtype=np.bool_))
    signature = tuple(numba.typeof(a) for a in args)
    core.step_batch_serial.compile(signature)
    core.step_batch_parallel.compile(signature)


def _compile_resets() -> None:
    """The env's reset (steady-spin solve, row constants, first observation) and a short
    ``physics.simulate`` (the kernel, the paper coordinates)."""
    from .envs.formation_env import TetherFormationEnv
    from .physics import FormationParams, equilibrium_state, simulate

    TetherFormationEnv().reset(seed=0)
    params = FormationParams()
    simulate(params, equilibrium_state(params, 1.0, (1000.0,) * 3), 0.1)


def _compile_episode_metrics() -> None:
    """The end-of-episode metrics (``envs.metrics.metrics_rows``), compiled from its argument
    types without an episode: it needs neither a step nor a reset, so it compiles beside both."""
    import numba
    import numpy as np

    from .envs.batch import EpisodeBatch
    from .envs.config import TaskConfig
    from .envs.metrics import METRICS, metrics_rows

    batch = EpisodeBatch.allocate(2, TaskConfig())
    rows = np.zeros(2, dtype=np.int64)
    out = np.empty((2, METRICS.size))
    args = (rows, batch.pos, batch.vel, batch.theta, batch.prm, batch.ctrl, batch.tally)
    args += (batch.ripple_hist, batch.codes, out)
    metrics_rows.compile(tuple(numba.typeof(a) for a in args))


# Parts compiled at once, one process each; then the next group, if any. None of the parts
# runs another's kernels, so they all compile side by side (a single group: a second group of
# one part, an episode run, once left a core idle for 12 s of a cold test run).
GROUPS = (
    {
        "steps": _compile_step_kernels,
        "resets": _compile_resets,
        "metrics": _compile_episode_metrics,
    },
)


def compile_part(name: str) -> None:
    """Compile one part of :data:`GROUPS` into the cache."""
    for group in GROUPS:
        if name in group:
            group[name]()


def kernels_cached() -> bool:
    """Whether numba's cache holds an index of the env's step kernels, resets and episode
    metrics (a cold cache, such as a fresh clone's, does not; a stale entry is still recompiled
    by numba itself)."""
    import numba

    root = Path(numba.config.CACHE_DIR)
    names = (
        "core.step_batch_parallel-*.nbi",
        "core.step_batch_serial-*.nbi",
        "reset.load_rows-*.nbi",
        "metrics.metrics_rows-*.nbi",
    )
    return all(any(root.rglob(name)) for name in names)


def compile_in_parallel(env: dict | None = None) -> None:
    """Fill the cache with the package's kernels, one process per part of each of :data:`GROUPS`
    at once: on a cold cache (about a minute of compilation on one core), the parts share the
    work instead of each process that needs the kernels compiling all of them."""
    import subprocess
    import sys

    for group in GROUPS:
        procs = [
            subprocess.Popen(
                [sys.executable, "-c", f"import {__name__} as c; c.compile_part({name!r})"],
                env=env,
            )
            for name in group
        ]
        for proc in procs:
            proc.wait()
