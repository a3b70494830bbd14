"""Exact comparisons of infos: a single env's dicts and a vector env's batched ones."""

import numpy as np


def assert_same_value(a, b, where: str = "value") -> None:
    """Equal values (NaN equal to NaN): arrays of one dtype, numbers of one kind (a batched float
    comes back as np.float64, which equals the single env's float), other objects equal."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert type(a) is type(b) and a.dtype == b.dtype, (where, a, b)
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, (bool, int, float, np.number, np.bool_)):
        assert np.asarray(a).dtype.kind == np.asarray(b).dtype.kind, (where, a, b)
        np.testing.assert_array_equal(a, b, err_msg=where)
    else:
        assert type(a) is type(b) and a == b, (where, a, b)


def assert_info_equal(a: dict, b: dict, where: str = "info") -> None:
    """Two infos of one env (or of one sub-env, ``infos.row_info``): same keys, equal values."""
    assert sorted(a) == sorted(b), (where, sorted(set(a) ^ set(b)))
    for key in a:
        if isinstance(a[key], dict):
            assert_info_equal(a[key], b[key], f"{where}[{key!r}]")
        else:
            assert_same_value(a[key], b[key], f"{where}[{key!r}]")


def assert_infos_equal(a: dict, b: dict, where: str = "infos") -> None:
    """Batched infos equal key by key: masks, dtypes and values (object arrays element-wise)."""
    assert sorted(a) == sorted(b), (where, sorted(set(a) ^ set(b)))
    for key in a:
        x, y = a[key], b[key]
        if isinstance(x, dict):
            assert_infos_equal(x, y, f"{where}[{key!r}]")
            continue
        assert x.dtype == y.dtype and x.shape == y.shape, (where, key, x.dtype, y.dtype)
        if x.dtype == object:
            for k, (u, v) in enumerate(zip(x, y, strict=True)):
                assert_same_value(u, v, f"{where}[{key!r}][{k}]")
        else:
            np.testing.assert_array_equal(x, y, err_msg=f"{where}[{key!r}]")
