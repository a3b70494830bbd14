"""Functional core of the formation envs: a batch of episodes as arrays, advanced by compiled code.

The single env is a batch of one and the vector env a batch of many; both call the same functions,
so they cannot drift apart. Per control step and per row:

    apply_action (reel-rate offset, saturated)  ->  physics.kernel.advance  ->  accumulate
    ->  observe  ->  reward terms  ->  termination

Row layout: ``prm`` (B, N_PRM) episode constants, ``ctrl`` (B, N_CTRL) the reel offset and the
previous action, ``acc`` (B, N_ACC) episode accumulators, ``istats`` (B, N_STATS) the kernel's
statistics over the last control interval. Column indices are the ``P_*``, ``C_*``, ``A_*`` names.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.kernel import (
    N_STATS,
    STAT_COLLAPSE_ANOMALY,
    STAT_EVALS,
    STAT_MAX_STRAIN,
    STAT_MIN_STRAIN,
    STAT_NONFINITE,
    STAT_SLACK_EVALS,
    TETHER_A,
    TETHER_B,
    advance,
)
from ..physics.orbit import TWO_PI, anomaly_rate, tidal_factor, time_from_anomaly
from ..physics.reel import law_shape

# --- episode constants (prm) -------------------------------------------------------------------
P_E, P_MU, P_C, P_DAMP = 0, 1, 4, 5
P_LAW_KIND, P_LAW_START, P_LAW_SPAN, P_LI, P_LF = 6, 7, 8, 9, 12
P_U, P_OFF_LIM, P_SPIN0, P_TAU, P_THETA_END, P_SPO, P_DTHETA = 15, 16, 17, 18, 19, 20, 21
P_MAX_ETA, P_LEN_TOL, P_INERTIA0, P_TIDAL, P_SLOPE_MODE = 22, 23, 24, 25, 26
P_W_SLACK, P_W_RIPPLE, P_W_TRACK, P_W_EFFORT, P_W_LEN, P_W_COLLAPSE, P_W_SUCCESS = range(27, 34)
P_VERSION, P_W_ALIVE, P_RIPPLE_CAP, P_W_SATURATION = 34, 35, 36, 37
N_PRM = 38
# --- control state (ctrl) ----------------------------------------------------------------------
C_OFFSET, C_RATE, C_SLOPE, C_THETA_K, C_PREV_ACTION = 0, 3, 6, 9, 10
N_CTRL = 16
# --- accumulators (acc) ------------------------------------------------------------------------
A_EVALS, A_SLACK, A_MIN, A_MAX, A_COLLAPSE, A_STEPS, A_NONFINITE = 0, 1, 2, 5, 8, 9, 10
A_RIPPLE_MAX = 11
N_ACC = 12
# --- reward parts (per step) -------------------------------------------------------------------
R_SLACK, R_RIPPLE, R_TRACK, R_EFFORT, R_LENGTH, R_COLLAPSE, R_SUCCESS, R_ALIVE, R_SATURATION = (
    range(9)
)
N_REWARD = 9
REWARD_NAMES = (
    "slack",
    "ripple",
    "tracking",
    "effort",
    "final_length",
    "collapse",
    "success",
    "alive",
    "saturation",
)
# --- termination codes -------------------------------------------------------------------------
END_NONE, END_HORIZON, END_COLLAPSE, END_OUT_OF_PLANE, END_LENGTH, END_NONFINITE, END_SLACK = range(
    7
)
END_REASONS = (
    "",
    "horizon",
    "collapse",
    "out_of_plane",
    "length_out_of_range",
    "nonfinite",
    "slack",  # task version 1 only: the first slack substep ends the episode
)
# Unstretched lengths must stay within [LENGTH_MIN_FACTOR, LENGTH_MAX_FACTOR] x the manoeuvre's
# shorter / longer length; the offset saturation keeps them there, this is a safety net.
LENGTH_MIN_FACTOR, LENGTH_MAX_FACTOR = 0.25, 2.0
# Observation normalisation scales.
OBS_SPIN_SCALE = 10.0
OBS_SPIN_ERROR_SCALE = 10.0
OBS_ETA_RATE_SCALE = 0.5
OBS_TAU_SCALE = 1.5
# Normalised observations are saturated at +-OBS_LIMIT (documented in the env docstring); only a
# collapsing formation (strain ~ -0.5, i.e. ~ -1000 eps_bar) reaches it.
OBS_LIMIT = 100.0
PEAK_ANGLES = np.radians(np.array([30.0, 90.0, 150.0]))
# Task version 1 appends (eps - eps_ss) / eps_bar and its rate per tether, both x
# OBS_DEVIATION_SCALE (a damped formation keeps them ~0.3); the rate is divided by the breathing
# frequency 3 sqrt(C/l) [1/rad] of the equal-mass triangle, so the pair is the phase plane of the
# breathing mode.
OBS_DEVIATION_SCALE = 10.0
BREATHING_FREQUENCY_FACTOR = 3.0
N_OBS_BASE = 30
N_OBS_V1_EXTRA = 6


def obs_size(action_dim: int, version: int = 0) -> int:
    """Length of the observation vector for an action of ``action_dim`` numbers."""
    return N_OBS_BASE + action_dim + (N_OBS_V1_EXTRA if version >= 1 else 0)


@njit(cache=True, error_model="numpy")
def unstretched_lengths(prm, ctrl, theta, out_len, out_rate):
    """Law + offset lengths [m] and rates [m/rad] at ``theta`` for one row."""
    span = prm[P_LAW_SPAN]
    g, dg = law_shape(int(prm[P_LAW_KIND]), (theta - prm[P_LAW_START]) / span)
    d = theta - ctrl[C_THETA_K]
    for j in range(3):
        delta = prm[P_LF + j] - prm[P_LI + j]
        out_len[j] = (
            prm[P_LI + j]
            + g * delta
            + ctrl[C_OFFSET + j]
            + d * (ctrl[C_RATE + j] + 0.5 * ctrl[C_SLOPE + j] * d)
        )
        out_rate[j] = dg / span * delta + ctrl[C_RATE + j] + ctrl[C_SLOPE + j] * d


@njit(cache=True, error_model="numpy")
def apply_action(prm, ctrl, action, theta):
    """Turn an action in [-1, 1] into the reel-rate offset held over the next interval.

    Value u = a U (m/rad); in value-slope mode the slope is a_slope U / dtheta. The offset at the
    end of the interval saturates at +-offset_limit (the rate is reduced to land on the limit).
    """
    dth = prm[P_DTHETA]
    scale = prm[P_U]
    lim = prm[P_OFF_LIM]
    slope_mode = prm[P_SLOPE_MODE] > 0.5
    for j in range(3):
        u = action[j] * scale
        s = action[3 + j] * scale / dth if slope_mode else 0.0
        end = ctrl[C_OFFSET + j] + u * dth + 0.5 * s * dth * dth
        if end > lim:
            u -= (end - lim) / dth
        elif end < -lim:
            u += (-lim - end) / dth
        ctrl[C_RATE + j] = u
        ctrl[C_SLOPE + j] = s
    ctrl[C_THETA_K] = theta
    n_act = 6 if slope_mode else 3
    for j in range(n_act):
        ctrl[C_PREV_ACTION + j] = action[j]


@njit(cache=True, error_model="numpy")
def advance_row(pos, vel, time, theta, prm, ctrl, istats):
    """Integrate one row over one control interval; returns (new time, new theta, ok)."""
    e = prm[P_E]
    theta_next = theta + prm[P_DTHETA]
    targets = np.empty(1)
    targets[0] = time_from_anomaly(theta_next, e)
    steps = np.empty(1, dtype=np.int64)
    steps[0] = max(1, int(math.ceil((targets[0] - time) * prm[P_SPO] / TWO_PI - 1e-9)))
    out_p = np.empty((1, 3, 3))
    out_v = np.empty((1, 3, 3))
    for k in range(N_STATS):
        istats[k] = 0.0
    for j in range(3):
        istats[STAT_MIN_STRAIN + j] = np.inf
        istats[STAT_MAX_STRAIN + j] = -np.inf
    istats[STAT_COLLAPSE_ANOMALY] = np.inf
    done = advance(
        pos,
        vel,
        time,
        targets,
        steps,
        e,
        prm[P_MU : P_MU + 3],
        prm[P_C],
        prm[P_DAMP],
        prm[P_TIDAL] > 0.5,
        int(prm[P_LAW_KIND]),
        prm[P_LAW_START],
        prm[P_LAW_SPAN],
        prm[P_LI : P_LI + 3],
        prm[P_LF : P_LF + 3],
        ctrl[C_OFFSET : C_OFFSET + 3],
        ctrl[C_RATE : C_RATE + 3],
        ctrl[C_SLOPE : C_SLOPE + 3],
        ctrl[C_THETA_K],
        out_p,
        out_v,
        istats,
    )
    # the offset at the end of the interval becomes the new base
    d = theta_next - ctrl[C_THETA_K]
    for j in range(3):
        ctrl[C_OFFSET + j] += d * (ctrl[C_RATE + j] + 0.5 * ctrl[C_SLOPE + j] * d)
    ctrl[C_THETA_K] = theta_next
    return targets[0], theta_next, done == 1


@njit(cache=True, error_model="numpy")
def accumulate(acc, istats):
    """Fold the interval statistics into the episode accumulators."""
    acc[A_EVALS] += istats[STAT_EVALS]
    acc[A_SLACK] += istats[STAT_SLACK_EVALS]
    for j in range(3):
        acc[A_MIN + j] = min(acc[A_MIN + j], istats[STAT_MIN_STRAIN + j])
        acc[A_MAX + j] = max(acc[A_MAX + j], istats[STAT_MAX_STRAIN + j])
    acc[A_COLLAPSE] = min(acc[A_COLLAPSE], istats[STAT_COLLAPSE_ANOMALY])
    acc[A_NONFINITE] = max(acc[A_NONFINITE], istats[STAT_NONFINITE])
    acc[A_STEPS] += 1.0


@njit(cache=True, error_model="numpy")
def out_of_plane_angle(p):
    """eta of a satellite at ``p`` (3,) relative to the centre of mass: its elevation above the
    orbital plane [rad]."""
    r = math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
    return math.asin(min(1.0, max(-1.0, p[2] / r)))


@njit(cache=True, error_model="numpy")
def formation_kinematics(pos, vel, theta, e, mu, out):
    """Orbital-frame angles of the formation: out = (beta_1, beta'_1, eta_1..3, eta'_1..3,
    inertial spin w [Omega], tidal factor n3). Rates are d/dtheta."""
    c, s = math.cos(theta), math.sin(theta)
    rate = anomaly_rate(theta, e)
    h = 0.0
    inertia = 0.0
    for i in range(3):
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        vx, vy, vz = vel[i, 0] + rate * y, vel[i, 1] - rate * x, vel[i, 2]  # rotating-frame rate
        vert, along = x * c + y * s, -x * s + y * c
        dvert, dalong = vx * c + vy * s, -vx * s + vy * c
        rho2 = vert * vert + along * along
        r = math.sqrt(rho2 + z * z)
        if i == 0:
            out[0] = math.atan2(along, vert)
            out[1] = (vert * dalong - along * dvert) / rho2 / rate
        r_dot = (vert * dvert + along * dalong + z * vz) / r
        out[2 + i] = out_of_plane_angle(pos[i])
        out[5 + i] = (vz * r - z * r_dot) / (r * math.sqrt(rho2)) / rate
        h += mu[i] * (x * vel[i, 1] - y * vel[i, 0])
        inertia += mu[i] * (x * x + y * y)
    out[8] = h / inertia
    out[9] = tidal_factor(theta, e)


@njit(cache=True, error_model="numpy")
def tether_strains(pos, lengths, out):
    """Strain of each tether, |rho_b - rho_a| / l_j0 - 1, into ``out`` (3,)."""
    for j in range(3):
        a, b = TETHER_A[j], TETHER_B[j]
        d2 = 0.0
        for c in range(3):
            d2 += (pos[b, c] - pos[a, c]) ** 2
        out[j] = math.sqrt(d2) / lengths[j] - 1.0


@njit(cache=True, error_model="numpy")
def tether_strain_rates(pos, vel, lengths, rates, theta_dot, out):
    """d eps_j / d theta [1/rad] of each tether: relative speed along the tether over l_j0, minus
    the reel's share (1 + eps) l_j0' / l_j0; ``vel`` are d/dt, ``rates`` d l_j0 / d theta."""
    for j in range(3):
        a, b = TETHER_A[j], TETHER_B[j]
        d2 = 0.0
        dv = 0.0
        for c in range(3):
            d = pos[b, c] - pos[a, c]
            d2 += d * d
            dv += d * (vel[b, c] - vel[a, c])
        dist = math.sqrt(d2)
        out[j] = (dv / dist / theta_dot - dist * rates[j] / lengths[j]) / lengths[j]


@njit(cache=True, error_model="numpy")
def mean_relative_offset(prm, ctrl):
    """mean_j |o_j| / |l_f,j - l_i,j|: the final-length error if the episode ended now."""
    total = 0.0
    for j in range(3):
        total += abs(ctrl[C_OFFSET + j]) / abs(prm[P_LF + j] - prm[P_LI + j])
    return total / 3.0


@njit(cache=True, error_model="numpy")
def steady_strains(prm, lengths, spin_w, beta1, n3, out):
    """Equal-mass steady-spin strain of each tether at the current orientation (continuous Eqs
    14-30, see tether_env.analysis.continuous_spin); returns the mean steady strain."""
    c = prm[P_C]
    mean = 0.0
    for j in range(3):
        k = (spin_w * spin_w + n3 * (0.5 + 3.0 * math.cos(2.0 * (beta1 - PEAK_ANGLES[j])))) / 9.0
        out[j] = k * lengths[j] / (c - k * lengths[j])
        kbar = (spin_w * spin_w + 0.5 * n3) / 9.0
        mean += kbar * lengths[j] / (c - kbar * lengths[j]) / 3.0
    return mean


@njit(cache=True, error_model="numpy")
def step_row(pos, vel, time, theta, prm, ctrl, acc, istats, action, obs, parts, ripple_hist):
    """One control step of one row. Returns (time, theta, end code)."""
    offset_before = mean_relative_offset(prm, ctrl)
    apply_action(prm, ctrl, action, theta)
    time, theta, ok = advance_row(pos, vel, time, theta, prm, ctrl, istats)
    accumulate(acc, istats)
    lengths = np.empty(3)
    rates = np.empty(3)
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    step = int(acc[A_STEPS]) - 1
    ripple = 0.0
    if ok:
        ripple = observe_state(pos, vel, theta, prm, ctrl, istats, lengths, rates, obs)
    else:  # no state to observe: a finite, neutral observation, and the episode ends
        obs[:] = 0.0
    if step < ripple_hist.shape[0]:
        ripple_hist[step] = ripple
    acc[A_RIPPLE_MAX] = max(acc[A_RIPPLE_MAX], ripple)
    code = termination(prm, acc, istats, theta, lengths, pos, vel, ok)
    reward_parts(prm, ctrl, acc, istats, action, ripple, lengths, code, offset_before, parts)
    return time, theta, code


@njit(cache=True, error_model="numpy")
def observe_state(pos, vel, theta, prm, ctrl, istats, lengths, rates, obs):
    """Fill ``obs`` from a finite state; returns the strain ripple rho (see the env docstring)."""
    kin = np.empty(10)
    strain = np.empty(3)
    steady = np.empty(3)
    formation_kinematics(pos, vel, theta, prm[P_E], prm[P_MU : P_MU + 3], kin)
    tether_strains(pos, lengths, strain)
    mean_ss = steady_strains(prm, lengths, kin[8], kin[0], kin[9], steady)
    ripple = 0.0
    for j in range(3):
        ripple += abs(strain[j] - steady[j]) / (3.0 * mean_ss)
    observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs)
    if prm[P_VERSION] >= 1.0:
        strain_rate = np.empty(3)
        theta_dot = anomaly_rate(theta, prm[P_E])
        tether_strain_rates(pos, vel, lengths, rates, theta_dot, strain_rate)
        base = obs.shape[0] - N_OBS_V1_EXTRA
        for j in range(3):
            omega = BREATHING_FREQUENCY_FACTOR * math.sqrt(prm[P_C] / lengths[j])
            deviation = OBS_DEVIATION_SCALE * (strain[j] - steady[j]) / mean_ss
            rate = OBS_DEVIATION_SCALE * strain_rate[j] / (omega * mean_ss)
            obs[base + j] = min(OBS_LIMIT, max(-OBS_LIMIT, deviation))
            obs[base + 3 + j] = min(OBS_LIMIT, max(-OBS_LIMIT, rate))
    return ripple


@njit(cache=True, error_model="numpy")
def observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs):
    """Fill the normalised observation vector (see the env docstring's table)."""
    span = prm[P_LAW_SPAN]
    for j in range(3):
        dl = prm[P_LF + j] - prm[P_LI + j]
        obs[j] = strain[j] / mean_ss
        obs[3 + j] = istats[STAT_MIN_STRAIN + j] / mean_ss
        obs[6 + j] = istats[STAT_MAX_STRAIN + j] / mean_ss
        obs[9 + j] = (prm[P_LF + j] - lengths[j]) / dl
        obs[12 + j] = rates[j] / prm[P_U]
        obs[15 + j] = ctrl[C_OFFSET + j] / prm[P_OFF_LIM]
    start = prm[P_LAW_START]
    obs[18] = min(1.0, max(0.0, (theta - start) / span))
    obs[19] = (prm[P_THETA_END] - theta) / (prm[P_THETA_END] - start)
    obs[20] = math.sin(2.0 * kin[0])
    obs[21] = math.cos(2.0 * kin[0])
    obs[22] = kin[1] / OBS_SPIN_SCALE
    inertia = 0.0
    for j in range(3):
        a, b = TETHER_A[j], TETHER_B[j]
        inertia += prm[P_MU + a] * prm[P_MU + b] * lengths[j] * lengths[j]
    expected = prm[P_INERTIA0] / inertia * (1.0 + prm[P_SPIN0]) - 1.0  # Eq 63
    obs[23] = OBS_SPIN_ERROR_SCALE * ((1.0 + kin[1]) / (1.0 + expected) - 1.0)
    max_eta = prm[P_MAX_ETA]
    for i in range(2):
        obs[24 + i] = kin[2 + i] / max_eta
        obs[26 + i] = kin[5 + i] / OBS_ETA_RATE_SCALE
    obs[28] = prm[P_SPIN0] / OBS_SPIN_SCALE
    obs[29] = prm[P_TAU] / OBS_TAU_SCALE
    n_act = 6 if prm[P_SLOPE_MODE] > 0.5 else 3
    for j in range(n_act):
        obs[N_OBS_BASE + j] = ctrl[C_PREV_ACTION + j]
    for k in range(N_OBS_BASE + n_act):
        obs[k] = min(OBS_LIMIT, max(-OBS_LIMIT, obs[k]))


@njit(cache=True, error_model="numpy")
def termination(prm, acc, istats, theta, lengths, pos, vel, ok):
    """End code for the row (END_NONE if the episode goes on)."""
    if not ok or acc[A_NONFINITE] > 0:
        return END_NONFINITE
    if acc[A_COLLAPSE] < np.inf:
        return END_COLLAPSE
    if prm[P_VERSION] >= 1.0 and istats[STAT_SLACK_EVALS] > 0:
        return END_SLACK
    for i in range(3):
        if abs(out_of_plane_angle(pos[i])) > prm[P_MAX_ETA]:
            return END_OUT_OF_PLANE
    for j in range(3):
        short = min(prm[P_LI + j], prm[P_LF + j])
        long = max(prm[P_LI + j], prm[P_LF + j])
        if lengths[j] < LENGTH_MIN_FACTOR * short or lengths[j] > LENGTH_MAX_FACTOR * long:
            return END_LENGTH
    if theta >= prm[P_THETA_END] - 1e-9:
        return END_HORIZON
    return END_NONE


@njit(cache=True, error_model="numpy")
def final_length_error(prm, lengths):
    """(max |l_j - l_f,j| [m], max |l_j - l_f,j| / |l_f,j - l_i,j|, all within tolerance)."""
    err_m = 0.0
    err_rel = 0.0
    within = True
    for j in range(3):
        e = abs(lengths[j] - prm[P_LF + j])
        err_m = max(err_m, e)
        err_rel = max(err_rel, e / abs(prm[P_LF + j] - prm[P_LI + j]))
        if e > prm[P_LEN_TOL] * prm[P_LF + j]:
            within = False
    return err_m, err_rel, within


@njit(cache=True, error_model="numpy")
def reward_parts(prm, ctrl, acc, istats, action, ripple, lengths, code, offset_before, parts):
    """Signed reward terms of this step (their sum is the reward); see the env docstring."""
    for k in range(N_REWARD):
        parts[k] = 0.0
    effort = 0.0
    for j in range(action.shape[0]):
        effort += action[j] * action[j] / action.shape[0]
    parts[R_EFFORT] = -prm[P_W_EFFORT] * effort
    if prm[P_VERSION] >= 1.0:
        _reward_parts_v1(prm, ctrl, acc, action, ripple, lengths, code, offset_before, parts)
        return
    evals = max(istats[STAT_EVALS], 1.0)
    parts[R_SLACK] = -prm[P_W_SLACK] * istats[STAT_SLACK_EVALS] / evals
    parts[R_RIPPLE] = -prm[P_W_RIPPLE] * ripple
    track = 0.0
    for j in range(3):
        track += abs(ctrl[C_OFFSET + j]) / (3.0 * prm[P_OFF_LIM])
    parts[R_TRACK] = -prm[P_W_TRACK] * track
    if code != END_NONE:
        _, err_rel, within = final_length_error(prm, lengths)
        parts[R_LENGTH] = -prm[P_W_LEN] * min(err_rel, 1.0)
        if code == END_COLLAPSE or code == END_NONFINITE:
            parts[R_COLLAPSE] = -prm[P_W_COLLAPSE]
        if code == END_HORIZON and within and acc[A_SLACK] == 0.0:
            parts[R_SUCCESS] = prm[P_W_SUCCESS]


@njit(cache=True, error_model="numpy")
def _reward_parts_v1(prm, ctrl, acc, action, ripple, lengths, code, offset_before, parts):
    """Task version 1: bounded per-step terms, a telescoping length term, failure ends the episode.

    The length term pays the change of mean_j |o_j| / |l_f - l_i| each step; it sums to the final
    mean relative length error (the offset starts at 0), but arrives when the offset is made.
    """
    parts[R_ALIVE] = prm[P_W_ALIVE]
    # the part of the action the offset limit cancelled (a rate into the limit does nothing, so
    # without this term the policy has no gradient out of a parked offset)
    wasted = 0.0
    for j in range(3):
        wasted += abs(action[j] - ctrl[C_RATE + j] / prm[P_U]) / 3.0
    parts[R_SATURATION] = -prm[P_W_SATURATION] * wasted
    parts[R_RIPPLE] = -prm[P_W_RIPPLE] * min(ripple, prm[P_RIPPLE_CAP]) / prm[P_RIPPLE_CAP]
    if code == END_NONFINITE:
        parts[R_COLLAPSE] = -prm[P_W_COLLAPSE]
        return
    parts[R_LENGTH] = -prm[P_W_LEN] * (mean_relative_offset(prm, ctrl) - offset_before)
    if code == END_SLACK:
        parts[R_SLACK] = -prm[P_W_SLACK]
    elif code != END_NONE and code != END_HORIZON:
        parts[R_COLLAPSE] = -prm[P_W_COLLAPSE]
    elif code == END_HORIZON:
        _, _, within = final_length_error(prm, lengths)
        if within and acc[A_SLACK] == 0.0:
            parts[R_SUCCESS] = prm[P_W_SUCCESS]


@njit(cache=True, error_model="numpy", inline="always")
def _step_one(b, pos, vel, time, theta, prm, ctrl, acc, istats, action, obs, parts, ripple, codes):
    time[b], theta[b], codes[b] = step_row(
        pos[b],
        vel[b],
        time[b],
        theta[b],
        prm[b],
        ctrl[b],
        acc[b],
        istats[b],
        action[b],
        obs[b],
        parts[b],
        ripple[b],
    )


# Two entry points, serial (single env: no thread start-up) and parallel (vector env). They are
# separate functions, not two jit flavours of one: numba's on-disk cache keys a function by name
# and signature only, so the flavours would overwrite each other's cached machine code.
@njit(cache=True, error_model="numpy")
def step_batch_serial(
    pos, vel, time, theta, prm, ctrl, acc, istats, action, obs, parts, ripple, codes, active
):
    """Advance the active rows one control step, one after the other."""
    for b in range(pos.shape[0]):
        if active[b]:
            _step_one(
                b, pos, vel, time, theta, prm, ctrl, acc, istats, action, obs, parts, ripple, codes
            )


@njit(cache=True, parallel=True, error_model="numpy")
def step_batch_parallel(
    pos, vel, time, theta, prm, ctrl, acc, istats, action, obs, parts, ripple, codes, active
):
    """Advance the active rows one control step, in parallel over rows."""
    for b in prange(pos.shape[0]):
        if active[b]:
            _step_one(
                b, pos, vel, time, theta, prm, ctrl, acc, istats, action, obs, parts, ripple, codes
            )


@njit(cache=True, error_model="numpy")
def observe_row(pos, vel, theta, prm, ctrl, obs):
    """Observation of a freshly reset row (no interval statistics yet: min = max = strain)."""
    lengths = np.empty(3)
    rates = np.empty(3)
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    istats = np.empty(N_STATS)
    tether_strains(pos, lengths, istats[STAT_MIN_STRAIN : STAT_MIN_STRAIN + 3])
    istats[STAT_MAX_STRAIN : STAT_MAX_STRAIN + 3] = istats[STAT_MIN_STRAIN : STAT_MIN_STRAIN + 3]
    observe_state(pos, vel, theta, prm, ctrl, istats, lengths, rates, obs)
