"""Input checks for the closed-form analysis: each error names the argument, its value and the
allowed range. Same helper names as ``tether_env.physics._validation`` so the two can merge."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

MASS_RATIO_SUM_TOL = 1e-9


def finite_float(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` naming ``name`` if not finite."""
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a finite real number, got {value!r}") from exc
    if not math.isfinite(out):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return out


def positive_float(name: str, value: float) -> float:
    """Return ``value`` as a float, requiring a finite number > 0."""
    out = finite_float(name, value)
    if out <= 0.0:
        raise ValueError(f"{name} must be > 0 (allowed range (0, inf)), got {value!r}")
    return out


def triple(name: str, values: float | Sequence[float]) -> np.ndarray:
    """Return a float64 array of shape (3,), finite and > 0; a scalar is broadcast."""
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be 3 finite numbers > 0, got {values!r}") from exc
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise ValueError(f"{name} must have 3 entries (one per tether/satellite), got {values!r}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(f"{name} must be finite and > 0 (allowed range (0, inf)), got {values!r}")
    return arr


def mass_ratios(values: Sequence[float]) -> np.ndarray:
    """Validate mu_i = m_i/m: three finite numbers > 0 summing to 1 (within 1e-9)."""
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"mass_ratios must be 3 finite numbers > 0, got {values!r}") from exc
    if arr.shape != (3,):
        raise ValueError(f"mass_ratios must be a sequence of 3 numbers, got {values!r}")
    arr = triple("mass_ratios", arr)
    total = float(arr.sum())
    if abs(total - 1.0) > MASS_RATIO_SUM_TOL:
        raise ValueError(
            f"mass_ratios must be > 0 and sum to 1 (within {MASS_RATIO_SUM_TOL:g}), "
            f"got {tuple(np.asarray(values).tolist())!r} (sum {total!r})"
        )
    return arr
