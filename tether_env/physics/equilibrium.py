"""Steady-spin initial conditions (paper Eqs 35-43), computed by a direct force balance.

This is an independent route to the paper's closed forms (``tether_env.analysis`` implements those):
for a formation spinning rigidly at inertial rate w with satellite 1 on the local vertical
(beta_1 = 0), force balance on satellite i in the orbital frame (x along the vertical,
y along-track, in-plane) is

    sum_j k_ij (rho_j - rho_i) = -mu_i diag(w^2 + 2 n3, w^2 - n3) rho_i,

with k_ij = tension / (m Omega^2 l_ij) (the paper's lambda_j / l_j) and n3 = (a/R)^3. The torque
balance forces the principal axes onto the local vertical, hence tether 2 (2-3) is horizontal and
Eq 42 constrains the stretched lengths. Strains follow from eps_j = k_j l_j / C.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .. import _validation as check
from ..errors import InfeasibleConfigurationError
from .orbit import anomaly_rate, tidal_factor
from .params import FormationParams
from .state import (
    FormationState,
    from_orbital_frame,
    make_state,
    paper_coordinates,
    state_from_paper,
    to_orbital_frame,
)
from .steady_strain import unstretched_from_stretched
from .topology import TETHER_ENDS

_FIXED_POINT_ITER = 100
_FIXED_POINT_TOL = 1e-14
EQ43_RELATIVE_TOL = 1e-6


class SlackStartWarning(UserWarning):
    """The requested steady spin needs a compressed tether: the formation starts slack."""


def steady_spin_geometry(mu: np.ndarray, stretched_12: tuple[float, float]) -> np.ndarray:
    """In-plane positions (3, 2) [m] (vertical, along-track) with satellite 1 on the vertical.

    ``stretched_12`` are the stretched lengths of tethers 1 and 2; tether 3 follows (Eq 42).
    """
    l1, l2 = stretched_12
    s23 = mu[1] + mu[2]
    y2 = mu[2] * l2 / s23
    y3 = -mu[1] * l2 / s23
    h2 = l1 * l1 - y2 * y2
    if h2 <= 0.0:
        raise InfeasibleConfigurationError(
            f"no steady-spin triangle: tether 1 ({l1!r} m) is too short for tether 2 ({l2!r} m) "
            f"with mass_ratios={tuple(mu)!r} (need l1 > mu3 l2 / (mu2 + mu3))"
        )
    h = math.sqrt(h2)
    return np.array([[s23 * h, 0.0], [-mu[0] * h, y2], [-mu[0] * h, y3]])


def steady_spin_tension_coefficients(
    mu: np.ndarray, positions: np.ndarray, inertial_spin: float, n3: float
) -> np.ndarray:
    """Normalised tensions k_j (3,) that hold ``positions`` (3, 2) in rigid spin."""
    demand = -mu[:, None] * positions * np.array([inertial_spin**2 + 2 * n3, inertial_spin**2 - n3])
    matrix = np.zeros((6, 3))
    for j, (a, b) in enumerate(TETHER_ENDS):
        d = positions[b] - positions[a]
        matrix[2 * a : 2 * a + 2, j] += d
        matrix[2 * b : 2 * b + 2, j] -= d
    # the 6 equations are consistent (3 are implied by force and torque balance): normal equations
    return np.linalg.solve(matrix.T @ matrix, matrix.T @ demand.reshape(-1))


def _solve_equilibrium(params, spin_rate, lengths, inertial_spin, n3):
    """Fixed point for stretched lengths, positions and k given the unstretched lengths."""
    mu, c = params.mu, params.stiffness_m
    stretched = lengths.copy()
    k = np.zeros(3)
    for _ in range(_FIXED_POINT_ITER):
        positions = steady_spin_geometry(mu, (stretched[0], stretched[1]))
        k = steady_spin_tension_coefficients(mu, positions, inertial_spin, n3)
        denom = 1.0 - k[:2] * lengths[:2] / c
        if np.any(denom <= 0.0):
            raise InfeasibleConfigurationError(
                f"stiffness_m={c!r} is below the critical stiffness for spin_rate={spin_rate!r} "
                f"(paper Eqs 34/55): the tethers would stretch without bound"
            )
        new = lengths[:2] / denom
        done = np.max(np.abs(new - stretched[:2]) / lengths[:2]) < _FIXED_POINT_TOL
        stretched[:2] = new
        if done:
            break
    positions = steady_spin_geometry(mu, (stretched[0], stretched[1]))
    stretched[2] = float(np.linalg.norm(positions[0] - positions[2]))
    return positions, k, stretched


def equilibrium_state(
    params: FormationParams,
    spin_rate: float,
    unstretched_lengths_m,
    anomaly_rad: float = 0.0,
    *,
    orbit_consistent: bool = False,
) -> FormationState:
    """The paper's steady-spin initial condition (Eqs 35-43): beta_1 = 0, r' = 0, rigid rotation.

    Args:
        params: formation parameters.
        spin_rate: beta' = d beta / d theta of every satellite (relative to the orbital frame).
        unstretched_lengths_m: l_j0 [m] (3,). For mu_2 != mu_3, l_30 must satisfy Eq 43 (see
            ``tether_env.analysis.third_tether_length``); otherwise InfeasibleConfigurationError.
        anomaly_rad: true anomaly of the start [rad].
        orbit_consistent: if False (the paper), strains and geometry are those of the circular-orbit
            equilibrium (inertial spin 1 + beta', tidal factor 1). If True they match the
            instantaneous equilibrium at ``anomaly_rad``: inertial spin theta_dot (1 + beta') and
            tidal factor (a/R)^3 there. The rates are beta' in d/dtheta in both cases.

    Below the critical spin (Eq 54) the balance needs a compressive tether 2; the state is then
    built from the same formulas (tether 2 shorter than its unstretched length, i.e. slack) and a
    ``SlackStartWarning`` is issued, as in the paper's Fig 2 case beta' = 0.5.
    """
    spin = check.finite_float("spin_rate", spin_rate)
    lengths = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    theta = check.finite_float("anomaly_rad", anomaly_rad)
    e = params.eccentricity
    rate = anomaly_rate(theta, e)
    inertial_spin, n3 = _spin_and_tide(params, spin, theta, orbit_consistent)
    positions, k, stretched = _solve_equilibrium(params, spin, lengths, inertial_spin, n3)
    implied_l30 = unstretched_from_stretched(stretched[2], k[2], params.stiffness_m)
    if abs(implied_l30 - lengths[2]) > EQ43_RELATIVE_TOL * lengths[2]:
        raise InfeasibleConfigurationError(
            f"unstretched_lengths_m={tuple(lengths.tolist())!r} violate the steady-spin length "
            f"condition "
            f"(paper Eq 43, corrected) for mass_ratios={params.mass_ratios!r}: with l10, l20 as "
            f"given, l30 must be {float(implied_l30)!r} m"
        )
    if np.any(k <= 0.0):
        warnings.warn(
            f"spin_rate={spin!r} is below the critical spin for steady rotation (paper Eq 54): "
            f"tether(s) {[j + 1 for j in np.flatnonzero(k <= 0)]} start slack",
            SlackStartWarning,
            stacklevel=2,
        )
    # paper axes (x0 normal, y0 vertical, z0 along-track); rigid rotation at beta' (d/dtheta)
    pos = np.column_stack([np.zeros(3), positions[:, 0], positions[:, 1]])
    vel = rate * spin * np.column_stack([np.zeros(3), -positions[:, 1], positions[:, 0]])
    pos_in, vel_in = from_orbital_frame(pos, vel, theta, e)
    return make_state(params, pos_in, vel_in, theta, lengths)


def _spin_and_tide(params, spin, theta, orbit_consistent):
    """Inertial spin rate and tidal factor of the steady spin being balanced."""
    if orbit_consistent:
        e = params.eccentricity
        return anomaly_rate(theta, e) * (1.0 + spin), tidal_factor(theta, e)
    return 1.0 + spin, 1.0


def steady_spin_unstretched_l30(
    params: FormationParams,
    spin_rate: float,
    l10_m: float,
    l20_m: float,
    anomaly_rad: float = 0.0,
    *,
    orbit_consistent: bool = False,
) -> float:
    """Unstretched l30 [m] that makes (l10, l20, l30) a steady-spin triangle (Eq 43, by force
    balance), for the same ``anomaly_rad``/``orbit_consistent`` as :func:`equilibrium_state`."""
    spin = check.finite_float("spin_rate", spin_rate)
    lengths = np.array(
        [check.positive_float("l10_m", l10_m), check.positive_float("l20_m", l20_m), 1.0]
    )
    theta = check.finite_float("anomaly_rad", anomaly_rad)
    inertial_spin, n3 = _spin_and_tide(params, spin, theta, orbit_consistent)
    _, k, stretched = _solve_equilibrium(params, spin, lengths, inertial_spin, n3)
    return float(unstretched_from_stretched(stretched[2], k[2], params.stiffness_m))


def perturbed_equilibrium_state(
    params: FormationParams,
    spin_rate: float,
    unstretched_lengths_m,
    anomaly_rad: float = 0.0,
    *,
    orbit_consistent: bool = False,
    spin_rate_error=(0.0, 0.0),
    out_of_plane_rate=(0.0, 0.0),
    tilt_rad: float = 0.0,
) -> FormationState:
    """The steady spin of :func:`equilibrium_state` with rate errors, out-of-plane rates and a tilt.

    Satellites 1 and 2 keep the equilibrium's r_i and beta_i (paper coordinates); eta_i = 0,
    r'_i = 0, beta'_i = ``spin_rate`` + ``spin_rate_error[i]`` and eta'_i = ``out_of_plane_rate[i]``
    (d/dtheta); satellite 3 follows from the mass-centre condition (Eqs 4-6), so an equal
    out-of-plane rate is a rigid tilt rate (Fig 4). The whole state is then rotated by
    ``tilt_rad`` about the local vertical at perigee (inertial X).

    Args:
        params, spin_rate, unstretched_lengths_m, anomaly_rad, orbit_consistent: as for
            :func:`equilibrium_state`.
        spin_rate_error: (2,) beta'_i - spin_rate for satellites 1 and 2, or a scalar.
        out_of_plane_rate: (2,) eta'_i for satellites 1 and 2, or a scalar.
        tilt_rad: rotation of the formation about inertial X [rad].
    """
    base = equilibrium_state(
        params, spin_rate, unstretched_lengths_m, anomaly_rad, orbit_consistent=orbit_consistent
    )
    theta = base.anomaly_rad
    coords = paper_coordinates(
        base.position_m[None], base.velocity[None], np.array([theta]), params.eccentricity
    )
    # beta through numpy's arctan2, not the compiled (libm) one: the two differ by 1 ulp for ~8 %
    # of angles on AVX-512 machines, and a chaotic episode amplifies 1 ulp in the start to O(1),
    # so this keeps the env's starting states bit-identical to those the agents were trained on.
    axes, _ = to_orbital_frame(
        base.position_m[None], base.velocity[None], np.array([theta]), params.eccentricity
    )
    beta = np.arctan2(axes[0, :2, 2], axes[0, :2, 1])
    pair = np.zeros(2)
    state = state_from_paper(
        params,
        coords["r"][0, :2],
        beta,
        pair,
        pair,
        spin_rate + _rate_pair("spin_rate_error", spin_rate_error),
        _rate_pair("out_of_plane_rate", out_of_plane_rate),
        base.unstretched_lengths_m,
        theta,
    )
    tilt = check.finite_float("tilt_rad", tilt_rad)
    ct, st = math.cos(tilt), math.sin(tilt)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, ct, -st], [0.0, st, ct]])
    return FormationState(
        state.position_m @ rot.T,
        state.velocity @ rot.T,
        state.anomaly_rad,
        state.time,
        state.unstretched_lengths_m,
    )


def _rate_pair(name: str, value) -> np.ndarray:
    """``value`` as a finite (2,) float array (satellites 1 and 2); a scalar is broadcast."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(2, float(arr))
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ValueError(
            f"{name} must be a finite scalar or pair (satellites 1 and 2), got {value!r}"
        )
    return arr
