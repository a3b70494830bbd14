"""Suite-wide set-up: with several xdist workers, the numba cache is filled once before they
start, its parts compiled side by side (``tether_env._numba_cache.compile_in_parallel``), instead
of every worker compiling every kernel it meets on a cold cache (and so do the subprocesses some
tests start). A cache that holds the kernels already is left alone."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

# One torch (OpenMP) and one numba thread per process unless the caller chose: two xdist workers
# with the default pools (a thread per core each) oversubscribe 2 cores; the README's command
# ran 337 s warm that way on 2026-12-21, against 134 s with one thread each. Set before any test
# module imports torch or numba.
for _var in ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def _has_avx512() -> bool:
    try:
        with open("/proc/cpuinfo") as f:
            return any(line.startswith("flags") and " avx512f" in line for line in f)
    except OSError:
        return False


# The golden records (tests/envs/golden) compare every value bit for bit. numpy's AVX-512 math
# kernels and OpenBLAS's AVX-512 kernels round some results differently in the last bit from the
# AVX2 ones the records were made with: on an AMD EPYC with AVX-512 (2026-12-21) 38 of the 65
# golden cases drifted (relative 1e-13 to 1e-15, e.g. final_spin_rate 5.254648797170845 against
# ...842), and all 65 held with numpy's dispatch capped at AVX2 and OpenBLAS's Haswell kernels.
# So on such a CPU the suite runs with those (every AVX-512 CPU has AVX2), set before anything
# imports numpy; xdist's workers and the tests' subprocesses inherit them. A caller's own
# setting wins. numpy names its AVX-512 targets by version (2.4: X86_V4, AVX512_ICL; 1.24:
# AVX512F ... AVX512_ICL) and warns on a name it does not dispatch, so the names are asked of
# the installed numpy, in a subprocess that has no cap (.ci/lowest runs numpy 1.24: with 2.4's
# names its AVX-512 kernels stayed on and 31 tests failed there).
_AVX512_DISPATCH = """
try:
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
except ImportError:  # numpy < 2
    from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
print(" ".join(n for n in __cpu_dispatch__
               if __cpu_features__.get(n) and (n.startswith("AVX512") or n == "X86_V4")))
"""


def _avx512_targets() -> str:
    """The AVX-512 dispatch targets of the installed numpy that this CPU runs ('' if none)."""
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    out = subprocess.run(
        [sys.executable, "-c", _AVX512_DISPATCH], env=env, capture_output=True, text=True
    )
    if out.returncode:
        raise RuntimeError(f"could not list numpy's CPU dispatch targets: {out.stderr}")
    return out.stdout.strip()


if _has_avx512():
    if "NPY_DISABLE_CPU_FEATURES" not in os.environ and (_targets := _avx512_targets()):
        os.environ["NPY_DISABLE_CPU_FEATURES"] = _targets
    os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")


def _workers(config) -> int:
    try:
        n = config.getoption("numprocesses")
    except ValueError:  # xdist not installed or disabled (-p no:xdist)
        return 0
    return int(n or 0) if not isinstance(n, str) else 2  # "auto"/"logical": several


def pytest_configure(config):
    # xdist's default ``-n 2`` scheduling (``load``) splits a module's tests between workers, so
    # a module-scoped fixture ran on both: the paper's ``--quick`` run (27 s) twice in a cold
    # run. ``loadgroup`` is ``load`` that keeps each ``xdist_group`` on one worker. The workers
    # parse the command line themselves, so they learn it from their workerinput.
    if getattr(config.option, "dist", "no") == "load":
        config.option.dist = "loadgroup"
    if getattr(config, "workerinput", {}).get("loadgroup"):
        config.option.loadgroup = True  # the worker then sends its tests' group names


# The tests that load JAX (SBX learners, XLA threads) share one worker: JAX's import and first
# compilations (~6 s) are then paid once, not on both workers.
JAX_GROUP = pytest.mark.xdist_group("jax")


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    node.workerinput["loadgroup"] = node.config.option.dist == "loadgroup"


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    config = session.config
    if hasattr(config, "workerinput") or _workers(config) < 2:
        return
    from tether_env._numba_cache import compile_in_parallel, kernels_cached

    if kernels_cached():
        return
    start = time.perf_counter()
    compile_in_parallel()
    config.stash[_COMPILE_SECONDS] = time.perf_counter() - start


_COMPILE_SECONDS = pytest.StashKey[float]()


def pytest_terminal_summary(terminalreporter, config):
    seconds = config.stash.get(_COMPILE_SECONDS, None)
    if seconds is not None:
        terminalreporter.write_line(
            f"numba kernels compiled before the workers started: {seconds:.1f} s"
        )
