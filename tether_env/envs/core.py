"""Functional core of the formation envs: a batch of episodes as arrays, advanced by compiled code.

The single env is a batch of one and the vector env a batch of many; both call the same functions,
so they cannot drift apart. Per control step and per row:

    apply_action (reel-rate offset, saturated)  ->  physics.kernel.advance  ->  tally
    ->  observe  ->  reward terms  ->  termination

Row layout: ``prm`` (B, N_PRM) episode constants, ``ctrl`` (B, N_CTRL) the reel offset and the
previous action, ``tally`` (B, N_TALLY) episode totals, ``istats`` (B, N_STATS) the kernel's
statistics over the last control interval, ``work`` (B, N_ROW_WORK) scratch. Each layout is
declared once below (``PRM``, ``CTRL``, ``TALLY``, ``ROW_WORK``, ``observation_layout``); compiled
code reads the start columns through ``P``, ``C``, ``T``, ``RW``, ``O`` and Python code slices by
name (``prm[PRM["mu"]]``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.frames import KINEMATICS, N_KINEMATICS, K, formation_kinematics, out_of_plane_angle
from ..physics.kernel import N_STATS, N_WORK, S, advance, reset_statistics, reset_stats
from ..physics.layout import Layout
from ..physics.orbit import TWO_PI, anomaly_rate, time_from_anomaly
from ..physics.reel import offset_increment
from ..physics.reel import unstretched_lengths as reel_lengths
from ..physics.steady_strain import steady_strains
from ..physics.topology import (
    inertia_sum,
    spin_rate_after_inertia_change,
    tether_strain_rates,
    tether_strains,
)

# --- episode constants (prm) -------------------------------------------------------------------
PRM = Layout(
    "Prm",
    [
        ("e", 1),
        ("mu", 3),
        ("c", 1),  # C [m]
        ("damping", 1),
        ("law_kind", 1),
        ("law_start", 1),
        ("law_span", 1),
        ("li", 3),
        ("lf", 3),
        ("action_scale", 1),  # U [m/rad]
        ("offset_limit", 1),  # [m]
        ("spin0", 1),
        ("tau", 1),
        ("theta_end", 1),
        ("steps_per_orbit", 1),
        ("dtheta", 1),  # control interval [rad]
        ("max_eta", 1),
        ("length_tolerance", 1),
        ("inertia0", 1),  # Eq 60 at the initial lengths [m^2]
        ("slope_mode", 1),
        ("w_slack", 1),
        ("w_ripple", 1),
        ("w_track", 1),
        ("w_effort", 1),
        ("w_length", 1),
        ("w_collapse", 1),
        ("w_success", 1),
        ("version", 1),
        ("w_alive", 1),
        ("ripple_cap", 1),
        ("w_saturation", 1),
        ("w_tolerance", 1),
    ],
)
P = PRM.index
N_PRM = PRM.size
# --- control state (ctrl) ----------------------------------------------------------------------
CTRL = Layout(
    "Ctrl",
    [("offset", 3), ("rate", 3), ("slope", 3), ("theta_k", 1), ("prev_action", 6)],
)
C = CTRL.index
N_CTRL = CTRL.size
# --- episode totals (tally) --------------------------------------------------------------------
TALLY = Layout(
    "Tally",
    [
        ("evals", 1),
        ("slack_evals", 1),
        ("min_strain", 3),
        ("max_strain", 3),
        ("collapse_anomaly", 1),
        ("steps", 1),
        ("nonfinite", 1),
    ],
)
T = TALLY.index
N_TALLY = TALLY.size
# --- per-row scratch (work): kernel scratch, one target, kinematics and per-tether buffers -----
ROW_WORK = Layout(
    "RowWork",
    [
        ("kernel", N_WORK),
        ("target", 1),
        ("out_pos", 9),
        ("out_vel", 9),
        ("kinematics", KINEMATICS.size),
        ("lengths", 3),
        ("rates", 3),
        ("strain", 3),
        ("steady", 3),
        ("strain_rate", 3),
    ],
)
RW = ROW_WORK.index
N_ROW_WORK = ROW_WORK.size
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
# Task version 1 appends (eps - eps_ss) / eps_bar and its rate per tether, both x
# OBS_DEVIATION_SCALE (a damped formation keeps them ~0.3); the rate is divided by the breathing
# frequency 3 sqrt(C/l) [1/rad] of the equal-mass triangle, so the pair is the phase plane of the
# breathing mode.
OBS_DEVIATION_SCALE = 10.0
BREATHING_FREQUENCY_FACTOR = 3.0
# Observation vector (see the env docstring's table): the base entries, the previous action
# (3 or 6 numbers) and, in task version 1, the breathing-mode phase plane.
OBS_BASE = Layout(
    "Obs",
    [
        ("strain", 3),
        ("min_strain", 3),
        ("max_strain", 3),
        ("remaining_length", 3),
        ("reel_rate", 3),
        ("offset", 3),
        ("phase", 1),
        ("remaining_time", 1),
        ("sin_2beta", 1),
        ("cos_2beta", 1),
        ("spin", 1),
        ("spin_error", 1),
        ("eta", 2),
        ("eta_rate", 2),
        ("spin0", 1),
        ("tau", 1),
    ],
)
O = OBS_BASE.index
N_OBS_BASE = OBS_BASE.size
V1_OBS_FIELDS = (("strain_deviation", 3), ("strain_deviation_rate", 3))
N_OBS_V1_EXTRA = sum(width for _, width in V1_OBS_FIELDS)


def observation_layout(action_dim: int, version: int = 0) -> Layout:
    """Named layout of the observation vector for an action of ``action_dim`` numbers."""
    fields = [("prev_action", action_dim), *(V1_OBS_FIELDS if version >= 1 else ())]
    return OBS_BASE.extended(f"ObsV{version}A{action_dim}", fields)


def obs_size(action_dim: int, version: int = 0) -> int:
    """Length of the observation vector for an action of ``action_dim`` numbers."""
    return observation_layout(action_dim, version).size


@njit(cache=True, error_model="numpy", inline="always")
def law_of(prm):
    """The reel law of a row as the kernel's tuple (kind, theta_r0, span, l_i, l_f)."""
    return (
        int(prm[P.law_kind]),
        prm[P.law_start],
        prm[P.law_span],
        prm[P.li : P.li + 3],
        prm[P.lf : P.lf + 3],
    )


@njit(cache=True, error_model="numpy", inline="always")
def offset_of(ctrl):
    """The reel-rate offset of a row as the kernel's tuple (o, u, s, theta_k)."""
    return (
        ctrl[C.offset : C.offset + 3],
        ctrl[C.rate : C.rate + 3],
        ctrl[C.slope : C.slope + 3],
        ctrl[C.theta_k],
    )


@njit(cache=True, error_model="numpy")
def unstretched_lengths(prm, ctrl, theta, out_len, out_rate):
    """Law + offset lengths [m] and rates [m/rad] at ``theta`` for one row
    (:func:`tether_env.physics.reel.unstretched_lengths`)."""
    reel_lengths(law_of(prm), offset_of(ctrl), theta, out_len, out_rate)


@njit(cache=True, error_model="numpy")
def apply_action(prm, ctrl, action, theta):
    """Turn an action in [-1, 1] into the reel-rate offset held over the next interval.

    Value u = a U (m/rad); in value-slope mode the slope is a_slope U / dtheta. The offset at the
    end of the interval saturates at +-offset_limit (the rate is reduced to land on the limit).
    """
    dth = prm[P.dtheta]
    scale = prm[P.action_scale]
    lim = prm[P.offset_limit]
    slope_mode = prm[P.slope_mode] > 0.5
    for j in range(3):
        u = action[j] * scale
        s = action[3 + j] * scale / dth if slope_mode else 0.0
        end = ctrl[C.offset + j] + u * dth + 0.5 * s * dth * dth
        if end > lim:
            u -= (end - lim) / dth
        elif end < -lim:
            u += (-lim - end) / dth
        ctrl[C.rate + j] = u
        ctrl[C.slope + j] = s
    ctrl[C.theta_k] = theta
    n_act = 6 if slope_mode else 3
    for j in range(n_act):
        ctrl[C.prev_action + j] = action[j]


@njit(cache=True, error_model="numpy")
def advance_row(pos, vel, time, theta, prm, ctrl, istats, work, steps):
    """Integrate one row over one control interval; returns (new time, new theta, ok).

    ``work`` (N_ROW_WORK,) and ``steps`` (1,) int64 are the row's scratch.
    """
    e = prm[P.e]
    theta_next = theta + prm[P.dtheta]
    targets = work[RW.target : RW.target + 1]
    targets[0] = time_from_anomaly(theta_next, e)
    steps[0] = max(1, int(math.ceil((targets[0] - time) * prm[P.steps_per_orbit] / TWO_PI - 1e-9)))
    out_p = work[RW.out_pos : RW.out_pos + 9].reshape((1, 3, 3))
    out_v = work[RW.out_vel : RW.out_vel + 9].reshape((1, 3, 3))
    reset_stats(istats)
    formation = (e, prm[P.mu : P.mu + 3], prm[P.c], prm[P.damping], True)
    done = advance(
        pos,
        vel,
        time,
        targets,
        steps,
        formation,
        law_of(prm),
        offset_of(ctrl),
        out_p,
        out_v,
        istats,
        work[RW.kernel : RW.kernel + N_WORK],
    )
    # the offset at the end of the interval becomes the new base
    d = theta_next - ctrl[C.theta_k]
    for j in range(3):
        ctrl[C.offset + j] += offset_increment(ctrl[C.rate + j], ctrl[C.slope + j], d)
    ctrl[C.theta_k] = theta_next
    return targets[0], theta_next, done == 1


@njit(cache=True, error_model="numpy")
def tally_interval(tally, istats):
    """Fold the interval statistics into the episode totals."""
    tally[T.evals] += istats[S.evals]
    tally[T.slack_evals] += istats[S.slack_evals]
    for j in range(3):
        tally[T.min_strain + j] = min(tally[T.min_strain + j], istats[S.min_strain + j])
        tally[T.max_strain + j] = max(tally[T.max_strain + j], istats[S.max_strain + j])
    tally[T.collapse_anomaly] = min(tally[T.collapse_anomaly], istats[S.collapse_anomaly])
    tally[T.nonfinite] = max(tally[T.nonfinite], istats[S.nonfinite])
    tally[T.steps] += 1.0


@njit(cache=True, error_model="numpy")
def reset_tally(tally):
    """Episode totals (``TALLY``) at the start (see :func:`physics.kernel.reset_statistics`)."""
    reset_statistics(tally, T.min_strain, T.max_strain, T.collapse_anomaly)


@njit(cache=True, error_model="numpy")
def length_potential(prm, ctrl):
    """The v1 length penalty the episode would pay if it ended now: w_final_length mean_j |o_j| /
    |l_f,j - l_i,j| + w_tolerance mean_j min(1, |o_j| / (tol l_f,j)). The offset o is the only
    departure from l_f once the law is done; the second term is the success tolerance, smoothed
    into a ramp, so the step that brings a length inside it is paid at once."""
    linear = 0.0
    outside = 0.0
    for j in range(3):
        off = abs(ctrl[C.offset + j])
        linear += off / abs(prm[P.lf + j] - prm[P.li + j]) / 3.0
        outside += min(1.0, off / (prm[P.length_tolerance] * prm[P.lf + j])) / 3.0
    return prm[P.w_length] * linear + prm[P.w_tolerance] * outside


@njit(cache=True, error_model="numpy")
def step_row(
    pos, vel, time, theta, prm, ctrl, tally, istats, action, obs, parts, ripple_hist, work, steps
):
    """One control step of one row. Returns (time, theta, end code)."""
    offset_before = length_potential(prm, ctrl) if prm[P.version] >= 1.0 else 0.0
    apply_action(prm, ctrl, action, theta)
    time, theta, ok = advance_row(pos, vel, time, theta, prm, ctrl, istats, work, steps)
    tally_interval(tally, istats)
    lengths = work[RW.lengths : RW.lengths + 3]
    rates = work[RW.rates : RW.rates + 3]
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    step = int(tally[T.steps]) - 1
    ripple = 0.0
    if ok:
        ripple = observe_state(pos, vel, theta, prm, ctrl, istats, work, obs)
    else:  # no state to observe: a finite, neutral observation, and the episode ends
        obs[:] = 0.0
    if step < ripple_hist.shape[0]:
        ripple_hist[step] = ripple
    code = termination(prm, tally, istats, theta, lengths, pos, vel, ok)
    reward_parts(prm, ctrl, tally, istats, action, ripple, lengths, code, offset_before, parts)
    return time, theta, code


@njit(cache=True, error_model="numpy")
def observe_state(pos, vel, theta, prm, ctrl, istats, work, obs):
    """Fill ``obs`` from a finite state; returns the strain ripple rho (see the env docstring).

    ``work`` holds the row's current lengths and rates (``RW.lengths``, ``RW.rates``) and the
    buffers for the kinematics and strains.
    """
    lengths = work[RW.lengths : RW.lengths + 3]
    rates = work[RW.rates : RW.rates + 3]
    kin = work[RW.kinematics : RW.kinematics + N_KINEMATICS]
    strain = work[RW.strain : RW.strain + 3]
    steady = work[RW.steady : RW.steady + 3]
    formation_kinematics(pos, vel, theta, prm[P.e], prm[P.mu : P.mu + 3], kin)
    tether_strains(pos, lengths, strain)
    mean_ss = steady_strains(prm[P.c], lengths, kin[K.spin], kin[K.beta1], kin[K.tidal], steady)
    ripple = 0.0
    for j in range(3):
        ripple += abs(strain[j] - steady[j]) / (3.0 * mean_ss)
    observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs)
    if prm[P.version] >= 1.0:
        strain_rate = work[RW.strain_rate : RW.strain_rate + 3]
        theta_dot = anomaly_rate(theta, prm[P.e])
        tether_strain_rates(pos, vel, lengths, rates, theta_dot, strain_rate)
        base = obs.shape[0] - N_OBS_V1_EXTRA  # strain_deviation, then strain_deviation_rate
        for j in range(3):
            omega = BREATHING_FREQUENCY_FACTOR * math.sqrt(prm[P.c] / lengths[j])
            deviation = OBS_DEVIATION_SCALE * (strain[j] - steady[j]) / mean_ss
            rate = OBS_DEVIATION_SCALE * strain_rate[j] / (omega * mean_ss)
            obs[base + j] = min(OBS_LIMIT, max(-OBS_LIMIT, deviation))
            obs[base + 3 + j] = min(OBS_LIMIT, max(-OBS_LIMIT, rate))
    return ripple


@njit(cache=True, error_model="numpy")
def observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs):
    """Fill the normalised observation vector (see the env docstring's table)."""
    span = prm[P.law_span]
    for j in range(3):
        dl = prm[P.lf + j] - prm[P.li + j]
        obs[O.strain + j] = strain[j] / mean_ss
        obs[O.min_strain + j] = istats[S.min_strain + j] / mean_ss
        obs[O.max_strain + j] = istats[S.max_strain + j] / mean_ss
        obs[O.remaining_length + j] = (prm[P.lf + j] - lengths[j]) / dl
        obs[O.reel_rate + j] = rates[j] / prm[P.action_scale]
        obs[O.offset + j] = ctrl[C.offset + j] / prm[P.offset_limit]
    start = prm[P.law_start]
    obs[O.phase] = min(1.0, max(0.0, (theta - start) / span))
    obs[O.remaining_time] = (prm[P.theta_end] - theta) / (prm[P.theta_end] - start)
    obs[O.sin_2beta] = math.sin(2.0 * kin[K.beta1])
    obs[O.cos_2beta] = math.cos(2.0 * kin[K.beta1])
    obs[O.spin] = kin[K.beta1_rate] / OBS_SPIN_SCALE
    inertia = inertia_sum(prm[P.mu : P.mu + 3], lengths)
    expected = spin_rate_after_inertia_change(prm[P.spin0], prm[P.inertia0], inertia)  # Eq 63
    obs[O.spin_error] = OBS_SPIN_ERROR_SCALE * ((1.0 + kin[K.beta1_rate]) / (1.0 + expected) - 1.0)
    max_eta = prm[P.max_eta]
    for i in range(2):
        obs[O.eta + i] = kin[K.eta + i] / max_eta
        obs[O.eta_rate + i] = kin[K.eta_rate + i] / OBS_ETA_RATE_SCALE
    obs[O.spin0] = prm[P.spin0] / OBS_SPIN_SCALE
    obs[O.tau] = prm[P.tau] / OBS_TAU_SCALE
    n_act = 6 if prm[P.slope_mode] > 0.5 else 3
    for j in range(n_act):
        obs[N_OBS_BASE + j] = ctrl[C.prev_action + j]
    for k in range(N_OBS_BASE + n_act):
        obs[k] = min(OBS_LIMIT, max(-OBS_LIMIT, obs[k]))


@njit(cache=True, error_model="numpy")
def termination(prm, tally, istats, theta, lengths, pos, vel, ok):
    """End code for the row (END_NONE if the episode goes on)."""
    if not ok or tally[T.nonfinite] > 0:
        return END_NONFINITE
    if tally[T.collapse_anomaly] < np.inf:
        return END_COLLAPSE
    if prm[P.version] >= 1.0 and istats[S.slack_evals] > 0:
        return END_SLACK
    for i in range(3):
        if abs(out_of_plane_angle(pos[i])) > prm[P.max_eta]:
            return END_OUT_OF_PLANE
    for j in range(3):
        short = min(prm[P.li + j], prm[P.lf + j])
        long = max(prm[P.li + j], prm[P.lf + j])
        if lengths[j] < LENGTH_MIN_FACTOR * short or lengths[j] > LENGTH_MAX_FACTOR * long:
            return END_LENGTH
    if theta >= prm[P.theta_end] - 1e-9:
        return END_HORIZON
    return END_NONE


@njit(cache=True, error_model="numpy")
def final_length_error(prm, lengths):
    """(max |l_j - l_f,j| [m], max |l_j - l_f,j| / |l_f,j - l_i,j|, all within tolerance)."""
    err_m = 0.0
    err_rel = 0.0
    within = True
    for j in range(3):
        e = abs(lengths[j] - prm[P.lf + j])
        err_m = max(err_m, e)
        err_rel = max(err_rel, e / abs(prm[P.lf + j] - prm[P.li + j]))
        if e > prm[P.length_tolerance] * prm[P.lf + j]:
            within = False
    return err_m, err_rel, within


@njit(cache=True, error_model="numpy")
def reward_parts(prm, ctrl, tally, istats, action, ripple, lengths, code, offset_before, parts):
    """Signed reward terms of this step (their sum is the reward); see the env docstring."""
    for k in range(N_REWARD):
        parts[k] = 0.0
    effort = 0.0
    for j in range(action.shape[0]):
        effort += action[j] * action[j] / action.shape[0]
    parts[R_EFFORT] = -prm[P.w_effort] * effort
    if prm[P.version] >= 1.0:
        _reward_parts_v1(prm, ctrl, tally, action, ripple, lengths, code, offset_before, parts)
        return
    evals = max(istats[S.evals], 1.0)
    parts[R_SLACK] = -prm[P.w_slack] * istats[S.slack_evals] / evals
    parts[R_RIPPLE] = -prm[P.w_ripple] * ripple
    track = 0.0
    for j in range(3):
        track += abs(ctrl[C.offset + j]) / (3.0 * prm[P.offset_limit])
    parts[R_TRACK] = -prm[P.w_track] * track
    if code != END_NONE:
        _, err_rel, within = final_length_error(prm, lengths)
        parts[R_LENGTH] = -prm[P.w_length] * min(err_rel, 1.0)
        if code == END_COLLAPSE or code == END_NONFINITE:
            parts[R_COLLAPSE] = -prm[P.w_collapse]
        if code == END_HORIZON and within and tally[T.slack_evals] == 0.0:
            parts[R_SUCCESS] = prm[P.w_success]


@njit(cache=True, error_model="numpy")
def _reward_parts_v1(prm, ctrl, tally, action, ripple, lengths, code, offset_before, parts):
    """Task version 1: bounded per-step terms, a telescoping length term, failure ends the episode.

    The length term pays the change of mean_j |o_j| / |l_f - l_i| each step; it sums to the final
    mean relative length error (the offset starts at 0), but arrives when the offset is made.
    """
    parts[R_ALIVE] = prm[P.w_alive]
    # the part of the action the offset limit cancelled (a rate into the limit does nothing, so
    # without this term the policy has no gradient out of a parked offset)
    wasted = 0.0
    for j in range(3):
        wasted += abs(action[j] - ctrl[C.rate + j] / prm[P.action_scale]) / 3.0
    parts[R_SATURATION] = -prm[P.w_saturation] * wasted
    parts[R_RIPPLE] = -prm[P.w_ripple] * min(ripple, prm[P.ripple_cap]) / prm[P.ripple_cap]
    if code == END_NONFINITE:
        parts[R_COLLAPSE] = -prm[P.w_collapse]
        return
    parts[R_LENGTH] = -(length_potential(prm, ctrl) - offset_before)
    if code == END_SLACK:
        parts[R_SLACK] = -prm[P.w_slack]
    elif code != END_NONE and code != END_HORIZON:
        parts[R_COLLAPSE] = -prm[P.w_collapse]
    elif code == END_HORIZON:
        _, _, within = final_length_error(prm, lengths)
        if within and tally[T.slack_evals] == 0.0:
            parts[R_SUCCESS] = prm[P.w_success]


@njit(cache=True, error_model="numpy", inline="always")
def _step_one(
    b,
    pos,
    vel,
    time,
    theta,
    prm,
    ctrl,
    tally,
    istats,
    obs,
    parts,
    ripple,
    work,
    steps,
    action,
    codes,
):
    time[b], theta[b], codes[b] = step_row(
        pos[b],
        vel[b],
        time[b],
        theta[b],
        prm[b],
        ctrl[b],
        tally[b],
        istats[b],
        action[b],
        obs[b],
        parts[b],
        ripple[b],
        work[b],
        steps[b],
    )


# Two entry points, serial (single env: no thread start-up) and parallel (vector env). They are
# separate functions, not two jit flavours of one: numba's on-disk cache keys a function by name
# and signature only, so the flavours would overwrite each other's cached machine code. The row
# arrays come first, in the order of ``EpisodeBatch.rows``. (They are separate arguments, not one
# tuple: a tuple of arrays read inside ``prange`` gave wrong results with numba 0.68.)
@njit(cache=True, error_model="numpy")
def step_batch_serial(
    pos,
    vel,
    time,
    theta,
    prm,
    ctrl,
    tally,
    istats,
    obs,
    parts,
    ripple,
    work,
    steps,
    action,
    codes,
    active,
):
    """Advance the active rows one control step, one after the other."""
    for b in range(pos.shape[0]):
        if active[b]:
            _step_one(
                b,
                pos,
                vel,
                time,
                theta,
                prm,
                ctrl,
                tally,
                istats,
                obs,
                parts,
                ripple,
                work,
                steps,
                action,
                codes,
            )


@njit(cache=True, parallel=True, error_model="numpy")
def step_batch_parallel(
    pos,
    vel,
    time,
    theta,
    prm,
    ctrl,
    tally,
    istats,
    obs,
    parts,
    ripple,
    work,
    steps,
    action,
    codes,
    active,
):
    """Advance the active rows one control step, in parallel over rows."""
    for b in prange(pos.shape[0]):
        if active[b]:
            _step_one(
                b,
                pos,
                vel,
                time,
                theta,
                prm,
                ctrl,
                tally,
                istats,
                obs,
                parts,
                ripple,
                work,
                steps,
                action,
                codes,
            )


@njit(cache=True, error_model="numpy")
def observe_row(pos, vel, theta, prm, ctrl, work, obs):
    """Observation of a freshly reset row (no interval statistics yet: min = max = strain)."""
    lengths = work[RW.lengths : RW.lengths + 3]
    rates = work[RW.rates : RW.rates + 3]
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    istats = np.empty(N_STATS)
    tether_strains(pos, lengths, istats[S.min_strain : S.min_strain + 3])
    istats[S.max_strain : S.max_strain + 3] = istats[S.min_strain : S.min_strain + 3]
    observe_state(pos, vel, theta, prm, ctrl, istats, work, obs)
