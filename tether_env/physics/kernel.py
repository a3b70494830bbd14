"""The compiled integrator: the one kernel behind ``simulate``, the single env, the vector env
and the paper scripts.

Formulation. Satellite positions ``pos[i]`` [m] and velocities ``vel[i]`` [m per 1/Omega] relative
to the centre of mass, in non-rotating (inertial) axes: X toward perigee, Y in the orbital plane 90
deg ahead, Z along the orbit normal. The independent variable is time t [1/Omega] since perigee.
The acceleration of satellite i (per unit of Omega^2) is

    a_i = n3(theta) (3 (rho_i . R) R - rho_i) + sum_j (C / mu_i) T(eps_j) u_ij,

with R = (cos theta, sin theta, 0) the local vertical, n3 = (a/R)^3 the O(1/R^3) tidal factor,
eps_j = |rho_b - rho_a| / l_j0(theta) - 1 the strain of tether j, T(eps) = eps (+ damping *
d eps/dt) when eps > 0 and 0 when slack, and u_ij the unit vector from i along the tether. The
forces depend on position and time only (no Coriolis terms), so an explicit symplectic
Runge-Kutta-Nystrom splitting applies: Blanes & Moan (2002) SRKN6b, order 4, six force
evaluations per step, no numerical damping of the tethers' breathing mode.

theta(t) comes from Kepler's equation at nodes on step boundaries, at most
``kepler_node_spacing(e)`` apart (1 deg of mean anomaly over the perigee rate, shortened as 0.1/e
for e > 0.1); in between it is the cubic Hermite interpolant in (theta, dtheta/dt) of the two nodes,
error < ~2e-10 rad for every e. With damping > 0 the kick uses the velocity at the stage (an
explicit treatment of a dissipative term; the scheme is then no longer symplectic).

Running statistics (``stats``, columns ``STAT_COL``) are accumulated at every force evaluation, so
no slack event between output samples is missed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import Layout
from .orbit import anomaly_from_time, anomaly_rate
from .reel import law_phase, reel_rate, unstretched_length
from .topology import TETHER_A, TETHER_B, separation

# Blanes & Moan (2002), J. Comput. Appl. Math. 142, 313-330, Table 3: SRKN6b (order 4).
# Drift coefficients a_1..a_7 (symmetric) and kick coefficients b_1..b_6 (symmetric).
_A1, _A2, _A3 = 0.0792036964311957, 0.353172906049774, -0.0420650803577195
_A4 = 1.0 - 2.0 * (_A1 + _A2 + _A3)
_B1, _B2 = 0.209515106613362, -0.143851773179818
_B3 = 0.5 - _B1 - _B2
DRIFT = np.array([_A1, _A2, _A3, _A4, _A3, _A2, _A1])
KICK = np.array([_B1, _B2, _B3, _B3, _B2, _B1])
FORCE_EVALS_PER_STEP = 6

# Layout of the running-statistics vector.
STATS = Layout(
    "Stats",
    [
        ("min_strain", 3),  # minimum strain of tethers 1..3
        ("max_strain", 3),  # maximum strain of tethers 1..3
        ("evals", 1),  # number of force evaluations (substeps)
        ("slack_evals", 1),  # evaluations with at least one slack tether (eps <= 0)
        (
            "collapse_anomaly",
            1,
        ),  # first theta with a tether shorter than half its length (inf: never)
        ("nonfinite", 1),  # 1.0 if the state became non-finite
    ],
)
STAT_COL = STATS.index
N_STATS = STATS.size
# Scratch of one ``advance`` call: accelerations (3, 3) and strains.
WORK = Layout("Work", [("accelerations", 9), ("strain", 3)])
WORK_COL = WORK.index
N_WORK = WORK.size

COLLAPSE_STRAIN = -0.5
# Spacing of Kepler solves [1/Omega of mean anomaly]: 1 deg / (perigee dtheta/dt), shortened
# further as 0.1/e above e = 0.1.
# theta(t) in between is the cubic Hermite interpolant in (theta, dtheta/dt) of the two nodes;
# its error stays below ~1e-10 rad for every e (tests/physics/test_integrator.py).
KEPLER_NODE_SPACING = math.radians(1.0)
KEPLER_NODE_REFERENCE_E = 0.1


@njit(cache=True, error_model="numpy")
def kepler_node_spacing(e: float) -> float:
    """Time between Kepler solves [1/Omega] for eccentricity ``e``."""
    perigee_rate = (1.0 + e) ** 2 / (1.0 - e * e) ** 1.5
    return KEPLER_NODE_SPACING * min(1.0, KEPLER_NODE_REFERENCE_E / max(e, 1e-300)) / perigee_rate


__all__ = [
    "TETHER_A",
    "TETHER_B",
    "advance",
    "accelerations",
    "new_stats",
    "reset_statistics",
    "reset_stats",
]


@njit(cache=True, error_model="numpy")
def reset_statistics(vec, min_strain, max_strain, collapse_anomaly):
    """Set a vector of strain statistics to its start, whatever its layout: counters 0, the three
    minimum strains from index ``min_strain`` +inf, the three maxima from ``max_strain`` -inf and
    the collapse anomaly at ``collapse_anomaly`` +inf (no collapse)."""
    for k in range(vec.shape[0]):
        vec[k] = 0.0
    for j in range(3):
        vec[min_strain + j] = np.inf
        vec[max_strain + j] = -np.inf
    vec[collapse_anomaly] = np.inf


@njit(cache=True, error_model="numpy")
def reset_stats(stats):
    """Set a statistics vector (``STATS``) to its start (see :func:`reset_statistics`)."""
    reset_statistics(stats, STAT_COL.min_strain, STAT_COL.max_strain, STAT_COL.collapse_anomaly)


def new_stats() -> np.ndarray:
    """A fresh statistics vector (see :func:`reset_stats`)."""
    stats = np.empty(N_STATS)
    reset_stats(stats)
    return stats


@njit(cache=True, error_model="numpy")
def accelerations(pos, vel, theta, theta_dot, formation, law, offset, acc, strain):
    """Fill ``acc`` (3, 3) and ``strain`` (3,) for the state at anomaly ``theta``; return #slack.

    ``formation`` = (e, mu (3,), C [m], damping [1/Omega], tidal); ``law`` = (kind, theta_r0,
    span, l_i (3,), l_f (3,)) and ``offset`` = (o (3,), rate (3,), slope (3,), theta_k) give the
    unstretched lengths (:func:`tether_env.physics.reel.unstretched_lengths`; the reel rates only
    with damping, where the strain rate needs them).
    """
    e, mu, stiffness, damping, tidal = formation
    if tidal:
        c = math.cos(theta)
        s = math.sin(theta)
        q = (1.0 + e * c) / (1.0 - e * e)
        n3 = q * q * q
    for i in range(3):
        if tidal:
            radial = 3.0 * (pos[i, 0] * c + pos[i, 1] * s)
            acc[i, 0] = n3 * (radial * c - pos[i, 0])
            acc[i, 1] = n3 * (radial * s - pos[i, 1])
            acc[i, 2] = -n3 * pos[i, 2]
        else:
            acc[i, 0] = 0.0
            acc[i, 1] = 0.0
            acc[i, 2] = 0.0
    g, dg, d_offset = law_phase(law, offset, theta)
    n_slack = 0
    for j in range(3):
        a = TETHER_A[j]
        b = TETHER_B[j]
        dx, dy, dz, dist = separation(pos, j)
        l0 = unstretched_length(law, offset, g, d_offset, j)
        eps = dist / l0 - 1.0
        strain[j] = eps
        if eps <= 0.0:
            n_slack += 1
            continue
        tension = eps
        if damping > 0.0:
            # d eps/dt = (u . dv)/l0 - (dist/l0^2) dl0/dtheta * dtheta/dt
            dv = (
                dx * (vel[b, 0] - vel[a, 0])
                + dy * (vel[b, 1] - vel[a, 1])
                + dz * (vel[b, 2] - vel[a, 2])
            ) / dist
            l0_rate = reel_rate(law, offset, dg, d_offset, j)  # only damping needs the rate
            eps_rate = dv / l0 - dist / (l0 * l0) * l0_rate * theta_dot
            tension = max(0.0, eps + damping * eps_rate)
        f = stiffness * tension / dist
        fa = f / mu[a]
        fb = f / mu[b]
        acc[a, 0] += fa * dx
        acc[a, 1] += fa * dy
        acc[a, 2] += fa * dz
        acc[b, 0] -= fb * dx
        acc[b, 1] -= fb * dy
        acc[b, 2] -= fb * dz
    return n_slack


@njit(cache=True, error_model="numpy", inline="always")
def _hermite(x, span, theta_a, rate_a, theta_b, rate_b):
    """Cubic Hermite interpolant of theta(t) and its derivative at fraction x of a node span."""
    x2 = x * x
    x3 = x2 * x
    theta = (
        (2.0 * x3 - 3.0 * x2 + 1.0) * theta_a
        + (x3 - 2.0 * x2 + x) * span * rate_a
        + (-2.0 * x3 + 3.0 * x2) * theta_b
        + (x3 - x2) * span * rate_b
    )
    theta_dot = (
        (6.0 * x2 - 6.0 * x) * (theta_a - theta_b) / span
        + (3.0 * x2 - 4.0 * x + 1.0) * rate_a
        + (3.0 * x2 - 2.0 * x) * rate_b
    )
    return theta, theta_dot


@njit(cache=True, error_model="numpy", inline="always")
def _record(stats, strain, n_slack, theta):
    """Fold one force evaluation into the running statistics."""
    stats[STAT_COL.evals] += 1.0
    if n_slack > 0:
        stats[STAT_COL.slack_evals] += 1.0
    for j in range(3):
        eps = strain[j]
        if eps < stats[STAT_COL.min_strain + j]:
            stats[STAT_COL.min_strain + j] = eps
        if eps > stats[STAT_COL.max_strain + j]:
            stats[STAT_COL.max_strain + j] = eps
        if eps < COLLAPSE_STRAIN and theta < stats[STAT_COL.collapse_anomaly]:
            stats[STAT_COL.collapse_anomaly] = theta


@njit(cache=True, error_model="numpy")
def advance(
    pos, vel, t0, t_targets, n_steps, formation, law, offset, out_pos, out_vel, stats, work
):
    """Integrate one formation from time ``t0`` through the times ``t_targets`` (K,).

    ``formation``, ``law`` and ``offset`` are the tuples of :func:`accelerations`; ``work``
    (N_WORK,) is scratch (see ``WORK``), so the call allocates nothing.

    Segment k (from the previous target to ``t_targets[k]``) takes ``n_steps[k]`` equal steps; the
    state at each target is written to ``out_pos[k]``, ``out_vel[k]`` (K, 3, 3). ``pos``/``vel`` are
    updated in place to the last state reached. ``stats`` (N_STATS,) is updated (not reset).
    Returns the number of targets completed; fewer than K means the state became non-finite.
    """
    e = formation[0]
    acc = work[WORK_COL.accelerations : WORK_COL.accelerations + 9].reshape((3, 3))
    strain = work[WORK_COL.strain : WORK_COL.strain + 3]
    t = t0
    theta_a = anomaly_from_time(t, e)
    rate_a = anomaly_rate(theta_a, e)
    theta_b = theta_a
    rate_b = rate_a
    node_spacing = kepler_node_spacing(e)
    for k in range(t_targets.shape[0]):
        n = n_steps[k]
        h = (t_targets[k] - t) / n
        # Kepler nodes every `per_node` steps (<= KEPLER_NODE_SPACING of mean anomaly)
        per_node = max(1, min(n, int(node_spacing / h)))
        left_in_node = 0
        node_t0 = t
        node_len = h
        for step in range(n):
            if left_in_node == 0:
                left_in_node = min(per_node, n - step)
                node_t0 = t
                node_len = left_in_node * h
                theta_b = anomaly_from_time(t + node_len, e)
                rate_b = anomaly_rate(theta_b, e)
            local = t - node_t0
            for stage in range(7):
                dt = DRIFT[stage] * h
                for i in range(3):
                    pos[i, 0] += dt * vel[i, 0]
                    pos[i, 1] += dt * vel[i, 1]
                    pos[i, 2] += dt * vel[i, 2]
                local += dt
                if stage == 6:
                    break
                if e == 0.0:
                    theta = node_t0 + local
                    theta_dot = 1.0
                else:
                    theta, theta_dot = _hermite(
                        local / node_len, node_len, theta_a, rate_a, theta_b, rate_b
                    )
                n_slack = accelerations(
                    pos, vel, theta, theta_dot, formation, law, offset, acc, strain
                )
                _record(stats, strain, n_slack, theta)
                dk = KICK[stage] * h
                for i in range(3):
                    vel[i, 0] += dk * acc[i, 0]
                    vel[i, 1] += dk * acc[i, 1]
                    vel[i, 2] += dk * acc[i, 2]
            t += h
            left_in_node -= 1
            if left_in_node == 0:
                t = node_t0 + node_len  # the node end is exact: no drift from repeated additions
                theta_a = theta_b
                rate_a = rate_b
        finite = True
        for i in range(3):
            for c in range(3):
                if not (math.isfinite(pos[i, c]) and math.isfinite(vel[i, c])):
                    finite = False
        if not finite:
            stats[STAT_COL.nonfinite] = 1.0
            return k
        out_pos[k] = pos
        out_vel[k] = vel
    return t_targets.shape[0]
