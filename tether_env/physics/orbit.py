"""Keplerian motion of the centre of mass, in the paper's units.

Time ``t`` is Omega * (time since perigee), so the mean anomaly equals ``t``. ``theta`` is the true
anomaly measured from perigee (the paper's reference line). Angles are unwrapped: theta grows
without bound, one 2 pi per orbit. All functions are numba-compiled and usable from Python and the
kernel.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

TWO_PI = 2.0 * math.pi
_KEPLER_TOL = 1e-15
_KEPLER_MAX_ITER = 50


@njit(cache=True, error_model="numpy")
def eccentric_anomaly(mean_anomaly: float, e: float, guess: float) -> float:
    """Solve Kepler's equation E - e sin E = M by Newton's method from ``guess`` [rad]."""
    if e == 0.0:
        return mean_anomaly
    ecc = guess
    for _ in range(_KEPLER_MAX_ITER):
        f = ecc - e * math.sin(ecc) - mean_anomaly
        step = f / (1.0 - e * math.cos(ecc))
        ecc -= step
        if abs(step) < _KEPLER_TOL * (1.0 + abs(ecc)):
            break
    return ecc


@njit(cache=True, error_model="numpy")
def anomaly_from_time(t: float, e: float) -> float:
    """True anomaly theta [rad, unwrapped] at time ``t`` [1/Omega] after perigee."""
    if e == 0.0:
        return t
    k = math.floor(t / TWO_PI)
    m = t - TWO_PI * k
    guess = m + e * math.sin(m) if e < 0.8 else math.pi
    ecc = eccentric_anomaly(m, e, guess)
    half = 0.5 * ecc
    theta = 2.0 * math.atan2(
        math.sqrt(1.0 + e) * math.sin(half), math.sqrt(1.0 - e) * math.cos(half)
    )
    return theta + TWO_PI * k


@njit(cache=True, error_model="numpy")
def time_from_anomaly(theta: float, e: float) -> float:
    """Time [1/Omega] after perigee at true anomaly ``theta`` [rad, unwrapped] (explicit)."""
    if e == 0.0:
        return theta
    k = math.floor(theta / TWO_PI)
    th = theta - TWO_PI * k
    half = 0.5 * th
    ecc = 2.0 * math.atan2(math.sqrt(1.0 - e) * math.sin(half), math.sqrt(1.0 + e) * math.cos(half))
    if ecc < 0.0:
        ecc += TWO_PI
    return ecc - e * math.sin(ecc) + TWO_PI * k


@njit(cache=True, error_model="numpy")
def anomaly_rate(theta: float, e: float) -> float:
    """d theta / dt in units of Omega: (1 + e cos theta)^2 / (1 - e^2)^(3/2)."""
    p = 1.0 + e * math.cos(theta)
    return p * p / (1.0 - e * e) ** 1.5


@njit(cache=True, error_model="numpy")
def tidal_factor(theta: float, e: float) -> float:
    """(a/R)^3 = GM/(R^3 Omega^2) = [(1 + e cos theta)/(1 - e^2)]^3, the gravity-gradient scale."""
    q = (1.0 + e * math.cos(theta)) / (1.0 - e * e)
    return q * q * q


@vectorize(["float64(float64, float64)"], cache=True)
def anomaly_rate_v(theta, e):  # pragma: no cover - thin numpy ufunc wrapper
    """Vectorised :func:`anomaly_rate`."""
    return anomaly_rate(theta, e)


@vectorize(["float64(float64, float64)"], cache=True)
def time_from_anomaly_v(theta, e):  # pragma: no cover - thin numpy ufunc wrapper
    """Vectorised :func:`time_from_anomaly`."""
    return time_from_anomaly(theta, e)
