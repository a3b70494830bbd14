"""Functional core of the formation envs: a batch of episodes as arrays, advanced by compiled code.

The single env is a batch of one and the vector env a batch of many; both call the same functions,
so they cannot drift apart. Per control step and per row:

    apply_action (reel-rate offset, saturated)  ->  physics.kernel.advance  ->  tally
    ->  observe  ->  termination  ->  the task version's reward terms (``tasks``)

The row layouts are declared once in :mod:`tether_env.envs.rows`; the task versions (reward,
termination at slack, extra observations, weights) live in :mod:`tether_env.envs.tasks`, one
module each, and are reached through its compiled dispatch on the weights row ``wts``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.frames import N_KINEMATICS, K, formation_kinematics, out_of_plane_angle
from ..physics.kernel import N_STATS, N_WORK, S, advance, reset_statistics, reset_stats
from ..physics.layout import Layout
from ..physics.orbit import TWO_PI, time_from_anomaly
from ..physics.reel import offset_increment
from ..physics.reel import unstretched_lengths as reel_lengths
from ..physics.steady_strain import steady_strains
from ..physics.topology import inertia_sum, spin_rate_after_inertia_change, tether_strains
from . import tasks
from .rows import (  # noqa: F401  (re-exported: the row layouts' one declaration is rows.py)
    CTRL,
    END_COLLAPSE,
    END_HORIZON,
    END_LENGTH,
    END_NONE,
    END_NONFINITE,
    END_OUT_OF_PLANE,
    END_REASONS,
    END_SLACK,
    LENGTH_MAX_FACTOR,
    LENGTH_MIN_FACTOR,
    N_CTRL,
    N_OBS_BASE,
    N_PRM,
    N_REWARD,
    N_ROW_WORK,
    N_TALLY,
    OBS_BASE,
    OBS_ETA_RATE_SCALE,
    OBS_LIMIT,
    OBS_SPIN_ERROR_SCALE,
    OBS_SPIN_SCALE,
    OBS_TAU_SCALE,
    PRM,
    REWARD_NAMES,
    ROW_WORK,
    RW,
    TALLY,
    C,
    O,
    P,
    T,
)


def observation_layout(action_dim: int, version: int) -> Layout:
    """Named layout of the observation vector for an action of ``action_dim`` numbers."""
    fields = [("prev_action", action_dim), *tasks.observation_fields(version)]
    return OBS_BASE.extended(f"ObsV{version}A{action_dim}", fields)


def obs_size(action_dim: int, version: int) -> int:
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


@njit(cache=True, error_model="numpy", inline="always")
def _step_one(
    b,
    pos,
    vel,
    time,
    theta,
    prm,
    wts,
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
        wts[b],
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
    wts,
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
                wts,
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
    wts,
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
                wts,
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
def step_row(
    pos,
    vel,
    time,
    theta,
    prm,
    wts,
    ctrl,
    tally,
    istats,
    action,
    obs,
    parts,
    ripple_hist,
    work,
    steps,
):
    """One control step of one row. Returns (time, theta, end code)."""
    before = tasks.potential(wts, prm, ctrl)
    apply_action(prm, ctrl, action, theta)
    time, theta, ok = advance_row(pos, vel, time, theta, prm, ctrl, istats, work, steps)
    tally_interval(tally, istats)
    lengths = work[RW.lengths : RW.lengths + 3]
    rates = work[RW.rates : RW.rates + 3]
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    step = int(tally[T.steps]) - 1
    ripple = 0.0
    if ok:
        ripple, ok = observe_state(pos, vel, theta, prm, wts, ctrl, istats, work, obs)
    if not ok:  # no state to observe: a finite, neutral observation, and the episode ends
        obs[:] = 0.0
        ripple = 0.0
        work[RW.mean_steady_strain] = 0.0
    if step < ripple_hist.shape[0]:
        ripple_hist[step] = ripple
    code = termination(prm, wts, tally, istats, theta, lengths, pos, ok)
    tasks.reward_parts(
        wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
    )
    return time, theta, code


@njit(cache=True, error_model="numpy")
def observe_state(pos, vel, theta, prm, wts, ctrl, istats, work, obs):
    """Fill ``obs`` from a state; returns (the strain ripple rho, every entry finite).

    ``work`` holds the row's current lengths and rates (``RW.lengths``, ``RW.rates``) and the
    buffers for the kinematics and strains; eps_bar is left in ``RW.mean_steady_strain``. Entries
    saturate at +-OBS_LIMIT; a non-finite entry is reported, never clamped into range.
    """
    lengths = work[RW.lengths : RW.lengths + 3]
    rates = work[RW.rates : RW.rates + 3]
    kin = work[RW.kinematics : RW.kinematics + N_KINEMATICS]
    strain = work[RW.strain : RW.strain + 3]
    steady = work[RW.steady : RW.steady + 3]
    formation_kinematics(pos, vel, theta, prm[P.e], prm[P.mu : P.mu + 3], kin)
    tether_strains(pos, lengths, strain)
    mean_ss = steady_strains(prm[P.c], lengths, kin[K.spin], kin[K.beta1], kin[K.tidal], steady)
    work[RW.mean_steady_strain] = mean_ss
    ripple = 0.0
    for j in range(3):
        ripple += abs(strain[j] - steady[j]) / (3.0 * mean_ss)
    observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs)
    tasks.observe_extra(wts, pos, vel, theta, prm, work, obs)
    finite = math.isfinite(ripple)
    for k in range(obs.shape[0]):
        if not math.isfinite(obs[k]):
            finite = False
        obs[k] = min(OBS_LIMIT, max(-OBS_LIMIT, obs[k]))
    return ripple, finite


@njit(cache=True, error_model="numpy")
def observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs):
    """Fill the base entries and the previous action (see the env docstring's table)."""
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


@njit(cache=True, error_model="numpy")
def termination(prm, wts, tally, istats, theta, lengths, pos, ok):
    """End code for the row (END_NONE if the episode goes on)."""
    if not ok or tally[T.nonfinite] > 0:
        return END_NONFINITE
    if tally[T.collapse_anomaly] < np.inf:
        return END_COLLAPSE
    if tasks.ends_at_slack(wts) and istats[S.slack_evals] > 0:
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
def observe_row(pos, vel, theta, prm, wts, ctrl, work, obs):
    """Observation of a freshly reset row (no interval statistics yet: min = max = strain);
    returns whether every entry is finite."""
    lengths = work[RW.lengths : RW.lengths + 3]
    rates = work[RW.rates : RW.rates + 3]
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    istats = np.empty(N_STATS)
    tether_strains(pos, lengths, istats[S.min_strain : S.min_strain + 3])
    istats[S.max_strain : S.max_strain + 3] = istats[S.min_strain : S.min_strain + 3]
    return observe_state(pos, vel, theta, prm, wts, ctrl, istats, work, obs)[1]
