"""The floating-point environment the golden records need (tests/conftest.py): on a CPU with
AVX-512, numpy's AVX-512 dispatch targets are off in the test processes, whatever numpy's
version names them."""

from __future__ import annotations

import os

import pytest

from tests.conftest import _has_avx512

try:
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
except ImportError:  # numpy < 2
    from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__


@pytest.mark.skipif(not _has_avx512(), reason="the CPU has no AVX-512: nothing to cap")
def test_no_avx512_dispatch_target_is_on():
    on = [n for n in __cpu_dispatch__ if __cpu_features__.get(n)]
    avx512 = [n for n in on if n.startswith("AVX512") or n == "X86_V4"]
    assert not avx512, (
        f"numpy dispatches {avx512} (NPY_DISABLE_CPU_FEATURES="
        f"{os.environ.get('NPY_DISABLE_CPU_FEATURES')!r}): the golden records drift in the last bit"
    )
    assert os.environ.get("OPENBLAS_CORETYPE") == "Haswell"
