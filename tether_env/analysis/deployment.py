"""Spin-rate change under slow tether deployment/retrieval and the resulting critical initial
spin, paper Eqs 59-65.

Nomenclature: beta'_0 -> ``spin_rate`` (relative to the orbital frame, units of the orbital
rate), l_j0,i / l_j0,f -> ``initial_lengths_m`` / ``final_lengths_m`` (m, tethers 1-2, 2-3, 3-1).
Assumptions: circular orbit, in-plane, rigid spin before and after, orbital angular momentum
unchanged, and (as in Eq 61) unstretched lengths standing in for stretched ones; pass stretched
lengths to get the exact Eq 60 version.
"""

from __future__ import annotations

from collections.abc import Sequence

from tether_env import _validation as check
from tether_env.analysis.steady_spin import _critical_inertial_spin
from tether_env.physics.topology import inertia_sum, spin_rate_after_inertia_change


def _inertias(mu, initial_lengths_m, final_lengths_m) -> tuple[float, float]:
    """(I_i, I_f) / m, the initial and final in-plane moments of inertia about the mass centre
    (Eq 60) [m^2]."""
    l_i = check.triple("initial_lengths_m", initial_lengths_m)
    l_f = check.triple("final_lengths_m", final_lengths_m)
    return inertia_sum(mu, l_i), inertia_sum(mu, l_f)


def spin_rate_after_length_change(
    mass_ratios: Sequence[float],
    spin_rate: float,
    initial_lengths_m: float | Sequence[float],
    final_lengths_m: float | Sequence[float],
) -> float:
    """Spin rate beta'_f after the tethers change from l_j0,i to l_j0,f, Eq 63.

    Angular momentum about the mass centre is conserved: (1 + beta'_f) I_f = (1 + beta'_0) I_i
    with I = mu_1 mu_2 l_1^2 + mu_2 mu_3 l_2^2 + mu_3 mu_1 l_3^2 (times m). Dimensionless.
    """
    mu = check.mass_ratios(mass_ratios)
    spin = check.finite_float("spin_rate", spin_rate)
    inertia_i, inertia_f = _inertias(mu, initial_lengths_m, final_lengths_m)
    return float(spin_rate_after_inertia_change(spin, inertia_i, inertia_f))


def deployment_critical_spin_rate(
    mass_ratios: Sequence[float],
    initial_lengths_m: float | Sequence[float],
    final_lengths_m: float | Sequence[float],
    retrograde: bool = False,
) -> float:
    """Critical initial spin rate beta'_0 keeping a taut steady spin through a length change,
    Eqs 64 (prograde) and 65 (retrograde).

    Eq 63 with Eq 54 (or 56) at the end state gives
        prograde:   beta'_0 > (I_f/I_i) sqrt(1 + 3 mu_i/(1 - mu_i)) - 1,
        retrograde: beta'_0 < -(I_f/I_i) sqrt(1 + 3 mu_i/(1 - mu_i)) - 1,
    for all i; both agree with the printed Eqs 64-65 (5.32 for equal masses, 500 m -> 1 km).
    |1 + beta'| changes monotonically with the lengths, so the binding state is the end with the
    lower |1 + beta'|: for retrieval (I_f < I_i) that is the start and the result reduces to Eq 54
    (56), as the paper states after Eq 65. Dimensionless. Eq 55 must hold as well.
    """
    mu = check.mass_ratios(mass_ratios)
    inertia_i, inertia_f = _inertias(mu, initial_lengths_m, final_lengths_m)
    ratio = max(1.0, inertia_f / inertia_i)
    w_cr = ratio * _critical_inertial_spin(mu)
    return -w_cr - 1.0 if retrograde else w_cr - 1.0
