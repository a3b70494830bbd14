"""Tether reel laws: unstretched length l_j0(theta) for the three tethers.

A law maps the true anomaly theta [rad] to the unstretched lengths [m]. Every law here is
``l_i + (l_f - l_i) * g(phi)`` with phi = (theta - theta_r0) / (2 pi tau) clipped to [0, 1] and a
shape ``g`` with g(0) = 0 and g(1) = 1:

==================  ==========================  =======================  =====================
law                 g(phi)                      rate at start            rate at end
==================  ==========================  =======================  =====================
``SineLaw``         sin(pi phi / 2)  (Eq 57)    (l_f - l_i)/(4 tau)      0
``CosineLaw``       (1 - cos(pi phi)) / 2       0                        0
``QuinticLaw``      10 phi^3 - 15 phi^4 + 6 phi^5  0                     0
``ConstantLengths`` 0                           0                        0
==================  ==========================  =======================  =====================

The sine law of the paper (Eqs 57-58) therefore starts at full rate: the jump in reel rate at
theta_r0 excites the tethers' breathing mode.

On top of any law the kernel adds a per-tether reel-rate offset that is piecewise linear in theta
over a control interval (the RL action channel): rate(theta) = u + s (theta - theta_k), so that the
length offset is o_k + u (theta - theta_k) + s/2 (theta - theta_k)^2. See :class:`ReelRateOffset`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numba import njit

from .. import _validation as check

LAW_CONSTANT = 0
LAW_SINE = 1
LAW_COSINE = 2
LAW_QUINTIC = 3


@njit(cache=True, error_model="numpy")
def law_shape(kind: int, phi: float) -> tuple[float, float]:
    """Shape g(phi) and dg/dphi of law ``kind`` at phase ``phi`` (clipped to [0, 1])."""
    if kind == LAW_CONSTANT or phi <= 0.0:
        return 0.0, 0.0
    if phi >= 1.0:
        return 1.0, 0.0
    if kind == LAW_SINE:
        half_pi = 0.5 * math.pi
        return math.sin(half_pi * phi), half_pi * math.cos(half_pi * phi)
    if kind == LAW_COSINE:
        return 0.5 * (1.0 - math.cos(math.pi * phi)), 0.5 * math.pi * math.sin(math.pi * phi)
    # quintic smoothstep
    p2 = phi * phi
    return p2 * phi * (10.0 + phi * (-15.0 + 6.0 * phi)), 30.0 * p2 * (1.0 - phi) * (1.0 - phi)


@njit(cache=True, error_model="numpy", inline="always")
def offset_increment(rate, slope, d):
    """Change of the length offset [m] over ``d`` rad of a rate ``rate`` + ``slope`` (theta -
    theta_k) [m/rad]: d (u + s d / 2)."""
    return d * (rate + 0.5 * slope * d)


@njit(cache=True, error_model="numpy", inline="always")
def law_phase(law, offset, theta):
    """(g, dg/dtheta, theta - theta_k) of ``law`` and ``offset`` at ``theta``: what the lengths
    and reel rates of all three tethers share (:func:`unstretched_lengths`)."""
    kind, start, span, _, _ = law
    g, dg = law_shape(kind, (theta - start) / span)
    return g, dg / span, theta - offset[3]


@njit(cache=True, error_model="numpy", inline="always")
def unstretched_length(law, offset, g, d, j):
    """l_j0 [m] of tether ``j`` from the shared ``g``, ``d`` of :func:`law_phase`."""
    li, lf = law[3], law[4]
    off0, off_u, off_s = offset[0], offset[1], offset[2]
    return li[j] + g * (lf[j] - li[j]) + off0[j] + offset_increment(off_u[j], off_s[j], d)


@njit(cache=True, error_model="numpy", inline="always")
def reel_rate(law, offset, dg, d, j):
    """d l_j0/d theta [m/rad] of tether ``j`` from the shared ``dg``, ``d`` of :func:`law_phase`."""
    li, lf = law[3], law[4]
    return dg * (lf[j] - li[j]) + offset[1][j] + offset[2][j] * d


@njit(cache=True, error_model="numpy")
def unstretched_lengths(law, offset, theta, out_len, out_rate):
    """Unstretched lengths l_j0 [m] and reel rates d l_j0/d theta [m/rad] at ``theta``, (3,) each.

    ``law`` = (kind, theta_r0, span, l_i (3,), l_f (3,)) (see :meth:`_ShapedLaw.kernel_args`) and
    ``offset`` = (o (3,), u (3,), s (3,), theta_k) (:meth:`ReelRateOffset.kernel_args`):
    l_j0 = l_i + (l_f - l_i) g(phi) + o + (theta - theta_k) (u + s (theta - theta_k) / 2).
    The one definition (:func:`law_phase`, :func:`unstretched_length`, :func:`reel_rate`) used
    by the integrator kernel, the env core and the Python wrappers.
    """
    g, dg, d = law_phase(law, offset, theta)
    for j in range(3):
        out_len[j] = unstretched_length(law, offset, g, d, j)
        out_rate[j] = reel_rate(law, offset, dg, d, j)


@njit(cache=True, error_model="numpy")
def _unstretched_lengths_v(law, offset, theta, out_len, out_rate):
    for n in range(theta.shape[0]):
        unstretched_lengths(law, offset, theta[n], out_len[n], out_rate[n])


_NO_OFFSET = (np.zeros(3), np.zeros(3), np.zeros(3), 0.0)


def law_lengths(law: tuple, offset: tuple | None, anomaly_rad) -> tuple[np.ndarray, np.ndarray]:
    """Lengths [m] and d/dtheta [m/rad] of ``law`` plus ``offset`` (kernel tuples, offset None =
    zero), each of shape ``(*anomaly.shape, 3)``: :func:`unstretched_lengths` per anomaly."""
    theta = np.asarray(anomaly_rad, dtype=np.float64)
    flat = np.ascontiguousarray(theta.reshape(-1))
    lengths = np.empty((flat.shape[0], 3))
    rates = np.empty((flat.shape[0], 3))
    kind, start, span, li, lf = law
    law = (
        int(kind),
        float(start),
        float(span),
        np.asarray(li, np.float64),
        np.asarray(lf, np.float64),
    )
    _unstretched_lengths_v(law, offset or _NO_OFFSET, flat, lengths, rates)
    return lengths.reshape(*theta.shape, 3), rates.reshape(*theta.shape, 3)


@dataclass(frozen=True)
class _ShapedLaw:
    """Common part of the length laws: l = l_i + (l_f - l_i) g((theta - theta_r0)/(2 pi tau))."""

    initial_lengths_m: tuple[float, float, float]
    final_lengths_m: tuple[float, float, float]
    duration_orbits: float
    start_anomaly_rad: float = 0.0
    kind: ClassVar[int] = LAW_SINE

    def __post_init__(self) -> None:
        li = check.triple("initial_lengths_m", self.initial_lengths_m)
        lf = check.triple("final_lengths_m", self.final_lengths_m)
        object.__setattr__(self, "initial_lengths_m", tuple(float(x) for x in li))
        object.__setattr__(self, "final_lengths_m", tuple(float(x) for x in lf))
        object.__setattr__(
            self, "duration_orbits", check.positive_float("duration_orbits", self.duration_orbits)
        )
        object.__setattr__(
            self,
            "start_anomaly_rad",
            check.finite_float("start_anomaly_rad", self.start_anomaly_rad),
        )

    @property
    def span_rad(self) -> float:
        """Anomaly span 2 pi tau of the manoeuvre [rad]."""
        return 2.0 * math.pi * self.duration_orbits

    @property
    def end_anomaly_rad(self) -> float:
        """Anomaly at which the final lengths are reached [rad]."""
        return self.start_anomaly_rad + self.span_rad

    def kernel_args(self) -> tuple[int, float, float, np.ndarray, np.ndarray]:
        """(kind, theta_r0, span, l_i (3,), l_f (3,)) as passed to the integrator kernel."""
        return (
            self.kind,
            self.start_anomaly_rad,
            self.span_rad,
            np.asarray(self.initial_lengths_m, dtype=np.float64),
            np.asarray(self.final_lengths_m, dtype=np.float64),
        )

    def lengths(self, anomaly_rad: np.ndarray | float) -> np.ndarray:
        """Unstretched lengths [m], shape ``(*anomaly.shape, 3)``."""
        return law_lengths(self.kernel_args(), None, anomaly_rad)[0]

    def rates(self, anomaly_rad: np.ndarray | float) -> np.ndarray:
        """Reel rates d l_j0 / d theta [m/rad], shape ``(*anomaly.shape, 3)``."""
        return law_lengths(self.kernel_args(), None, anomaly_rad)[1]


@dataclass(frozen=True)
class SineLaw(_ShapedLaw):
    """The paper's deploy/retrieve law, Eqs 57-58.

    l = l_i + (l_f - l_i) sin((theta - theta_r0)/(4 tau)).

    Args:
        initial_lengths_m: l_j0,i [m], 3 values (a scalar is broadcast).
        final_lengths_m: l_j0,f [m].
        duration_orbits: tau, orbits to complete the change (> 0).
        start_anomaly_rad: theta_r0, anomaly at which reeling starts [rad].
    """

    kind: ClassVar[int] = LAW_SINE


@dataclass(frozen=True)
class CosineLaw(_ShapedLaw):
    """Smooth 1 - cos law with zero reel rate at both ends (same arguments as :class:`SineLaw`)."""

    kind: ClassVar[int] = LAW_COSINE


@dataclass(frozen=True)
class QuinticLaw(_ShapedLaw):
    """Quintic smoothstep law, zero rate and acceleration at both ends (arguments as SineLaw)."""

    kind: ClassVar[int] = LAW_QUINTIC


@dataclass(frozen=True, init=False)
class ConstantLengths(_ShapedLaw):
    """Constant unstretched lengths ``lengths_m`` [m] (station keeping)."""

    kind: ClassVar[int] = LAW_CONSTANT

    def __init__(self, lengths_m) -> None:
        lengths = tuple(float(x) for x in check.triple("lengths_m", lengths_m))
        object.__setattr__(self, "initial_lengths_m", lengths)
        object.__setattr__(self, "final_lengths_m", lengths)
        object.__setattr__(self, "duration_orbits", 1.0)
        object.__setattr__(self, "start_anomaly_rad", 0.0)

    @property
    def lengths_m(self) -> tuple[float, float, float]:
        """The constant unstretched lengths [m]."""
        return self.initial_lengths_m

    def __repr__(self) -> str:
        return f"ConstantLengths(lengths_m={self.lengths_m!r})"


ReelLaw = _ShapedLaw


@dataclass(frozen=True)
class ReelRateOffset:
    """Additive reel-rate offset, piecewise linear in theta from ``anomaly_rad`` on.

    rate_j(theta) = rate_m_per_rad_j + slope_m_per_rad2_j (theta - anomaly_rad) and the length
    offset is length_m_j + integral of the rate. Slope 0 is a zero-order hold.
    """

    length_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rate_m_per_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    slope_m_per_rad2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    anomaly_rad: float = 0.0
    _arrays: tuple = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self) -> None:
        arrs = tuple(
            check.triple(name, getattr(self, name), positive=False)
            for name in ("length_m", "rate_m_per_rad", "slope_m_per_rad2")
        )
        check.finite_float("anomaly_rad", self.anomaly_rad)
        object.__setattr__(self, "_arrays", arrs)

    def kernel_args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(offset (3,), rate (3,), slope (3,), theta_k) as passed to the kernel."""
        return (*self._arrays, float(self.anomaly_rad))

    def lengths(self, anomaly_rad) -> np.ndarray:
        """Length offset [m] at ``anomaly_rad``, shape ``(*anomaly.shape, 3)``."""
        o, u, s, th0 = self.kernel_args()
        d = np.asarray(anomaly_rad, dtype=np.float64)[..., None] - th0
        return o + offset_increment(u, s, d)
