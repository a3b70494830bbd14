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
