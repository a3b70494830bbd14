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
from numba import njit

from .. import _validation as check
from ..errors import InfeasibleConfigurationError
from .frames import from_paper_axes, paper_coordinates_of, to_paper_axes
from .orbit import anomaly_rate, tidal_factor
from .params import FormationParams
from .state import FormationState, make_state, state_from_paper_of
from .steady_strain import unstretched_from_stretched
from .topology import TETHER_A, TETHER_B

_FIXED_POINT_ITER = 100
_FIXED_POINT_TOL = 1e-14
EQ43_RELATIVE_TOL = 1e-6


class SlackStartWarning(UserWarning):
    """The requested steady spin needs a compressed tether: the formation starts slack."""


# Status codes of the compiled steady-spin solve (:func:`steady_spin_of`).
EQ_OK, EQ_NO_TRIANGLE, EQ_UNBOUNDED = 0, 1, 2


@njit(cache=True, error_model="numpy")
def steady_spin_geometry_of(mu, l1, l2, out):
    """In-plane positions into ``out`` (3, 2) [m] (vertical, along-track), satellite 1 on the
    vertical, from the stretched lengths ``l1``, ``l2`` of tethers 1 and 2 (tether 3 follows,
    Eq 42); returns False when no triangle exists (l1 <= mu3 l2 / (mu2 + mu3))."""
    s23 = mu[1] + mu[2]
    y2 = mu[2] * l2 / s23
    y3 = -mu[1] * l2 / s23
    h2 = l1 * l1 - y2 * y2
    if h2 <= 0.0:
        return False
    h = math.sqrt(h2)
    out[0, 0], out[0, 1] = s23 * h, 0.0
    out[1, 0], out[1, 1] = -mu[0] * h, y2
    out[2, 0], out[2, 1] = -mu[0] * h, y3
    return True


@njit(cache=True, error_model="numpy")
def steady_spin_tension_coefficients_of(mu, positions, inertial_spin, n3):
    """Normalised tensions k_j (3,) that hold ``positions`` (3, 2) in rigid spin."""
    radial = inertial_spin**2 + 2 * n3
    along = inertial_spin**2 - n3
    demand = np.empty(6)
    matrix = np.zeros((6, 3))
    for i in range(3):
        demand[2 * i] = -mu[i] * positions[i, 0] * radial
        demand[2 * i + 1] = -mu[i] * positions[i, 1] * along
    for j in range(3):
        a, b = TETHER_A[j], TETHER_B[j]
        for d in range(2):
            dd = positions[b, d] - positions[a, d]
            matrix[2 * a + d, j] += dd
            matrix[2 * b + d, j] -= dd
    # the 6 equations are consistent (3 are implied by force and torque balance): normal equations
    return np.linalg.solve(matrix.T @ matrix, matrix.T @ demand)


@njit(cache=True, error_model="numpy")
def steady_spin_of(mu, c, lengths, inertial_spin, n3, positions, k, stretched):
    """Fixed point for the stretched lengths ``stretched`` (3,), in-plane ``positions`` (3, 2) and
    tensions ``k`` (3,) of the steady spin with unstretched ``lengths`` (3,) [m] and stiffness
    ``c`` [m]; returns a status (``EQ_OK``, ``EQ_NO_TRIANGLE``, ``EQ_UNBOUNDED``)."""
    for j in range(3):
        stretched[j] = lengths[j]
        k[j] = 0.0
    for _ in range(_FIXED_POINT_ITER):
        if not steady_spin_geometry_of(mu, stretched[0], stretched[1], positions):
            return EQ_NO_TRIANGLE
        k[:] = steady_spin_tension_coefficients_of(mu, positions, inertial_spin, n3)
        worst = 0.0
        new = np.empty(2)
        for j in range(2):
            denom = 1.0 - k[j] * lengths[j] / c
            if denom <= 0.0:
                return EQ_UNBOUNDED
            new[j] = lengths[j] / denom
        for j in range(2):
            worst = max(worst, abs(new[j] - stretched[j]) / lengths[j])
            stretched[j] = new[j]
        if worst < _FIXED_POINT_TOL:
            break
    if not steady_spin_geometry_of(mu, stretched[0], stretched[1], positions):
        return EQ_NO_TRIANGLE
    d = np.empty(2)
    d[0] = positions[0, 0] - positions[2, 0]
    d[1] = positions[0, 1] - positions[2, 1]
    stretched[2] = math.sqrt(np.dot(d, d))  # as np.linalg.norm (BLAS dot): the same bits
    return EQ_OK


@njit(cache=True, error_model="numpy")
def spin_and_tide(spin, theta, e, orbit_consistent):
    """Inertial spin rate and tidal factor of the steady spin being balanced."""
    if orbit_consistent:
        return anomaly_rate(theta, e) * (1.0 + spin), tidal_factor(theta, e)
    return 1.0 + spin, 1.0


@njit(cache=True, error_model="numpy")
def equilibrium_state_of(
    mu, c, e, lengths, spin, theta, orbit_consistent, pos, vel, k, stretched, scratch
):
    """The steady spin of :func:`equilibrium_state` into inertial ``pos``, ``vel`` (3, 3), with
    its tensions ``k`` and stretched lengths ``stretched`` (3,); ``scratch`` (2, 3, 3). Returns the
    status of :func:`steady_spin_of`."""
    inertial_spin, n3 = spin_and_tide(spin, theta, e, orbit_consistent)
    positions = np.empty((3, 2))
    status = steady_spin_of(mu, c, lengths, inertial_spin, n3, positions, k, stretched)
    if status != EQ_OK:
        return status
    # paper axes (x0 normal, y0 vertical, z0 along-track); rigid rotation at beta' (d/dtheta)
    w = anomaly_rate(theta, e) * spin
    p, v = scratch[0], scratch[1]
    for i in range(3):
        p[i, 0], p[i, 1], p[i, 2] = 0.0, positions[i, 0], positions[i, 1]
        v[i, 0], v[i, 1], v[i, 2] = w * 0.0, w * -positions[i, 1], w * positions[i, 0]
    from_paper_axes(p, v, theta, e, pos, vel)
    return EQ_OK


@njit(cache=True, error_model="numpy")
def beta_arguments_of(pos, vel, theta, e, r, axes_yz, scratch):
    """r_1, r_2 into ``r`` (2,) and the (vertical, along-track) axes of satellites 1, 2 into
    ``axes_yz`` (2, 2), from which the caller takes beta_i = arctan2(along, vertical) with numpy
    (see :func:`perturbed_equilibrium_states`); ``scratch`` (2, 3, 3)."""
    to_paper_axes(pos, vel, theta, e, scratch[0], scratch[1])
    coords = np.empty((6, 3))
    paper_coordinates_of(pos, vel, theta, e, coords)
    for i in range(2):
        r[i] = coords[0, i]
        axes_yz[i, 0], axes_yz[i, 1] = scratch[0][i, 1], scratch[0][i, 2]


@njit(cache=True, error_model="numpy")
def perturb_state_of(mu, e, theta, r, beta, beta_rate, eta_rate, tilt, pos, vel, scratch):
    """The perturbed steady spin of :func:`perturbed_equilibrium_state` into ``pos``, ``vel``
    (3, 3): satellites 1, 2 at (r, beta) with eta = r' = 0, rates ``beta_rate``, ``eta_rate``
    (2,), then a rigid tilt by ``tilt`` [rad] about inertial X; ``scratch`` (2, 3, 3)."""
    zero = np.zeros(2)
    state_from_paper_of(
        mu, theta, e, r, beta, zero, zero, beta_rate, eta_rate, scratch[0], scratch[1]
    )
    ct, st = math.cos(tilt), math.sin(tilt)
    rot = np.zeros((3, 3))
    rot[0, 0], rot[1, 1], rot[1, 2], rot[2, 1], rot[2, 2] = 1.0, ct, -st, st, ct
    pos[:] = scratch[0] @ rot.T  # numpy's matmul (BLAS): the same bits as before
    vel[:] = scratch[1] @ rot.T


@njit(cache=True, error_model="numpy")
def _equilibria_v(mu, c, e, lengths, spin, theta, consistent, pos, vel, k, stretched, r, yz, st):
    scratch = np.empty((2, 3, 3))
    for n in range(spin.shape[0]):
        st[n] = equilibrium_state_of(
            mu[n],
            c[n],
            e[n],
            lengths[n],
            spin[n],
            theta[n],
            consistent,
            pos[n],
            vel[n],
            k[n],
            stretched[n],
            scratch,
        )
        if st[n] == EQ_OK:
            beta_arguments_of(pos[n], vel[n], theta[n], e[n], r[n], yz[n], scratch)


@njit(cache=True, error_model="numpy")
def _perturb_v(mu, e, theta, r, beta, beta_rate, eta_rate, tilt, status, pos, vel):
    scratch = np.empty((2, 3, 3))
    for n in range(theta.shape[0]):
        if status[n] == EQ_OK:
            perturb_state_of(
                mu[n],
                e[n],
                theta[n],
                r[n],
                beta[n],
                beta_rate[n],
                eta_rate[n],
                tilt[n],
                pos[n],
                vel[n],
                scratch,
            )


def perturbed_equilibrium_states(
    mu, c, e, lengths, spin, theta, spin_rate_error, out_of_plane_rate, tilt_rad, orbit_consistent
):
    """:func:`perturbed_equilibrium_state` for N formations at once, unchecked: arrays mu, lengths
    (N, 3), c, e, spin, theta, tilt_rad (N,), spin_rate_error, out_of_plane_rate (N, 2). Returns
    (pos, vel) (N, 3, 3) inertial, k and stretched (N, 3) of the unperturbed steady spin, and
    the status (N,) of the solve (``EQ_OK`` where pos and vel are set)."""
    n = spin.shape[0]
    pos, vel = np.zeros((n, 3, 3)), np.zeros((n, 3, 3))
    k, stretched, r, yz = np.zeros((n, 3)), np.zeros((n, 3)), np.ones((n, 2)), np.ones((n, 2, 2))
    status = np.empty(n, dtype=np.int64)
    _equilibria_v(
        mu, c, e, lengths, spin, theta, orbit_consistent, pos, vel, k, stretched, r, yz, status
    )
    # beta through numpy's arctan2, not the compiled (libm) one: the two differ by 1 ulp for ~8 %
    # of angles on AVX-512 machines, and a chaotic episode amplifies 1 ulp in the start to O(1),
    # so this keeps the env's starting states bit-identical to those the agents were trained on.
    beta = np.arctan2(yz[:, :, 1], yz[:, :, 0])
    beta_rate = spin[:, None] + spin_rate_error
    _perturb_v(mu, e, theta, r, beta, beta_rate, out_of_plane_rate, tilt_rad, status, pos, vel)
    return pos, vel, k, stretched, status


def _check_solve(status, params, spin_rate) -> None:
    if status == EQ_NO_TRIANGLE:
        raise InfeasibleConfigurationError(
            f"no steady-spin triangle for mass_ratios={params.mass_ratios!r}: tether 1 is too "
            f"short for tether 2 (need l1 > mu3 l2 / (mu2 + mu3))"
        )
    if status == EQ_UNBOUNDED:
        raise InfeasibleConfigurationError(
            f"stiffness_m={params.stiffness_m!r} is below the critical stiffness for "
            f"spin_rate={spin_rate!r} (paper Eqs 34/55): the tethers would stretch without bound"
        )


def steady_spin_geometry(mu: np.ndarray, stretched_12: tuple[float, float]) -> np.ndarray:
    """In-plane positions (3, 2) [m] (vertical, along-track) with satellite 1 on the vertical.

    ``stretched_12`` are the stretched lengths of tethers 1 and 2; tether 3 follows (Eq 42).
    """
    l1, l2 = (float(x) for x in stretched_12)
    out = np.empty((3, 2))
    if not steady_spin_geometry_of(np.asarray(mu, dtype=np.float64), l1, l2, out):
        raise InfeasibleConfigurationError(
            f"no steady-spin triangle: tether 1 ({l1!r} m) is too short for tether 2 ({l2!r} m) "
            f"with mass_ratios={tuple(mu)!r} (need l1 > mu3 l2 / (mu2 + mu3))"
        )
    return out


def steady_spin_tension_coefficients(
    mu: np.ndarray, positions: np.ndarray, inertial_spin: float, n3: float
) -> np.ndarray:
    """Normalised tensions k_j (3,) that hold ``positions`` (3, 2) in rigid spin."""
    return steady_spin_tension_coefficients_of(
        np.asarray(mu, dtype=np.float64),
        np.ascontiguousarray(positions, dtype=np.float64),
        float(inertial_spin),
        float(n3),
    )


def _solve_equilibrium(params, spin_rate, lengths, inertial_spin, n3):
    """Stretched lengths and k given the unstretched lengths (errors for infeasible ones)."""
    positions, k, stretched = np.empty((3, 2)), np.empty(3), np.empty(3)
    status = steady_spin_of(
        params.mu, params.stiffness_m, lengths, inertial_spin, n3, positions, k, stretched
    )
    _check_solve(status, params, spin_rate)
    return k, stretched


def _check_equilibrium(params, spin, lengths, k, stretched, stacklevel=3) -> None:
    """Eq 43 (error) and the critical spin (warning) of a solved steady spin."""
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
            stacklevel=stacklevel,
        )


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
    pos, vel, k, stretched = np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3)
    status = equilibrium_state_of(
        params.mu,
        params.stiffness_m,
        params.eccentricity,
        lengths,
        spin,
        theta,
        bool(orbit_consistent),
        pos,
        vel,
        k,
        stretched,
        np.empty((2, 3, 3)),
    )
    _check_solve(status, params, spin)
    _check_equilibrium(params, spin, lengths, k, stretched)
    return make_state(params, pos, vel, theta, lengths)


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
    inertial_spin, n3 = spin_and_tide(spin, theta, params.eccentricity, bool(orbit_consistent))
    k, stretched = _solve_equilibrium(params, spin, lengths, inertial_spin, n3)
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
    spin = check.finite_float("spin_rate", spin_rate)
    lengths = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    theta = check.finite_float("anomaly_rad", anomaly_rad)
    tilt = check.finite_float("tilt_rad", tilt_rad)
    pos, vel, k, stretched, status = perturbed_equilibrium_states(
        params.mu[None],
        np.array([params.stiffness_m]),
        np.array([params.eccentricity]),
        lengths[None],
        np.array([spin]),
        np.array([theta]),
        _rate_pair("spin_rate_error", spin_rate_error)[None],
        _rate_pair("out_of_plane_rate", out_of_plane_rate)[None],
        np.array([tilt]),
        bool(orbit_consistent),
    )
    _check_solve(status[0], params, spin)
    _check_equilibrium(params, spin, lengths, k[0], stretched[0])
    return make_state(params, pos[0], vel[0], theta, lengths)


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
