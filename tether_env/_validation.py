"""Input validation shared by every layer: each error names the parameter, its value and the
allowed range, so a user can fix the call without reading the source."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

MASS_RATIO_SUM_TOL = 1e-9


def finite_float(name: str, value: float) -> float:
    """Return ``value`` as float or raise ``ValueError`` naming ``name`` if it is not finite."""
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a finite real number, got {value!r}") from exc
    if not math.isfinite(out):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return out


def positive_float(name: str, value: float) -> float:
    """Return ``value`` as float, requiring a finite number > 0."""
    out = finite_float(name, value)
    if out <= 0.0:
        raise ValueError(f"{name} must be > 0 (allowed range (0, inf)), got {value!r}")
    return out


def in_range(name: str, value: float, low: float, high: float, *, high_open: bool = True) -> float:
    """Return ``value`` as float, requiring ``low <= value < high`` (or ``<= high``)."""
    out = finite_float(name, value)
    ok = low <= out < high if high_open else low <= out <= high
    if not ok:
        bracket = ")" if high_open else "]"
        raise ValueError(f"{name} must lie in [{low}, {high}{bracket}, got {value!r}")
    return out


def triple(name: str, values: float | Sequence[float], *, positive: bool = True) -> np.ndarray:
    """Return a float64 array of shape (3,) (a scalar is broadcast), finite and, if asked, > 0."""
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be 3 finite numbers, got {values!r}") from exc
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise ValueError(f"{name} must have 3 entries (one per tether/satellite), got {values!r}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {values!r}")
    if positive and np.any(arr <= 0.0):
        raise ValueError(f"{name} must be > 0 (allowed range (0, inf)), got {values!r}")
    return arr


def mass_ratios(values: Sequence[float]) -> np.ndarray:
    """Validate mass ratios mu_i = m_i/m: three finite numbers > 0 that sum to 1 (within 1e-9)."""
    arr = np.asarray(values, dtype=np.float64) if not np.isscalar(values) else np.array([values])
    if arr.shape != (3,):
        raise ValueError(f"mass_ratios must have 3 entries (one per satellite), got {values!r}")
    arr = triple("mass_ratios", arr)
    total = float(arr.sum())
    if abs(total - 1.0) > MASS_RATIO_SUM_TOL:
        raise ValueError(
            f"mass_ratios must be > 0 and sum to 1 (within {MASS_RATIO_SUM_TOL:g}), "
            f"got {tuple(arr.tolist())!r} (sum {total!r})"
        )
    return arr
