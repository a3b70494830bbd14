"""One compute thread per training run, so that two runs share two cores without contention.

torch: :func:`train.running.run.execute` calls ``torch.set_num_threads(1)``; numba: the caller's
``NUMBA_NUM_THREADS``. JAX (the SBX backend) sizes its CPU thread pools (XLA's ``XLAEigen``
intra-op pool and the PjRt client's pool) once, when it starts its CPU backend, from the
environment variable ``PJRT_NPROC`` (then ``NPROC``, then the cores the process may run on:
``DefaultThreadPoolSize`` in XLA's ``xla/pjrt/utils.cc``). XLA does not read
``OMP_NUM_THREADS``, and the flags often quoted for this,
``XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"``, leave a
jitted matmul on two busy threads with jax 0.10.2 (measured, docs/training.md); ``PJRT_NPROC=1``
leaves it on one. :func:`single_thread_xla` sets it where the training commands start, before
anything imports JAX, unless the user has set it (or ``NPROC``) already.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

XLA_THREADS_VARIABLES = ("PJRT_NPROC", "NPROC")  # read by XLA in this order
ONE_THREAD = "1"


def single_thread_xla(environ: MutableMapping[str, str] | None = None) -> bool:
    """Set ``PJRT_NPROC=1`` in ``environ`` (default ``os.environ``) unless it or ``NPROC`` is
    set; returns whether it set it. It takes effect if JAX has not started its CPU backend."""
    environ = os.environ if environ is None else environ
    if any(name in environ for name in XLA_THREADS_VARIABLES):
        return False
    environ[XLA_THREADS_VARIABLES[0]] = ONE_THREAD
    return True
