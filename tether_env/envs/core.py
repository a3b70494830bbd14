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

from ..physics.frames import KINEMATICS_COL, N_KINEMATICS, formation_kinematics, out_of_plane_angle
from ..physics.kernel import N_STATS, N_WORK, STAT_COL, advance, reset_statistics, reset_stats
from ..physics.layout import Layout
from ..physics.orbit import TWO_PI, time_from_anomaly
from ..physics.reel import offset_increment
from ..physics.reel import unstretched_lengths as reel_lengths
from ..physics.rigid_spin import rigid_steady_strains
from ..physics.steady_strain import steady_strains
from ..physics.topology import inertia_sum, spin_rate_after_inertia_change, tether_strains
from . import tasks
from .rows import (  # noqa: F401  (re-exported: the row layouts' one declaration is rows.py)
    CTRL,
    CTRL_COL,
    END_COLLAPSE,
    END_HORIZON,
    END_LENGTH,
    END_NONE,
    END_NONFINITE,
    END_OUT_OF_PLANE,
    END_REASONS,
    END_SLACK,
    FAMILY_FIELDS,
    FAMILY_RECONFIGURE,
    FAMILY_STATION_KEEP,
    FAMILY_TRANSFER,
    LENGTH_MAX_FACTOR,
    LENGTH_MIN_FACTOR,
    N_CTRL,
    N_OBS_BASE,
    N_PRM,
    N_REWARD,
    N_ROW_WORK,
    N_TALLY,
    OBS_BASE,
    OBS_COL,
    OBS_ETA_RATE_SCALE,
    OBS_LIMIT,
    OBS_SPIN_ERROR_SCALE,
    OBS_SPIN_SCALE,
    OBS_TAU_SCALE,
    PRM,
    PRM_COL,
    REWARD_NAMES,
    ROW_WORK,
    ROW_WORK_COL,
    TALLY,
    TALLY_COL,
)

# Observation entries each manoeuvre appends at the end (read by the compiled observation).
N_FAMILY_FIELDS = tuple(sum(width for _, width in fields) for fields in FAMILY_FIELDS)


def observation_layout(action_dim: int, version: int, family: int = FAMILY_TRANSFER) -> Layout:
    """Named layout of the observation vector for an action of ``action_dim`` numbers, task
    ``version`` and manoeuvre code ``family`` (``config.MANOEUVRES``)."""
    fields = [
        ("prev_action", action_dim),
        *tasks.observation_fields(version),
        *FAMILY_FIELDS[family],
    ]
    suffix = f"F{family}" if family else ""
    return OBS_BASE.extended(f"ObsV{version}A{action_dim}{suffix}", fields)


def obs_size(action_dim: int, version: int, family: int = FAMILY_TRANSFER) -> int:
    """Length of the observation vector (see :func:`observation_layout`)."""
    return observation_layout(action_dim, version, family).size


@njit(cache=True, error_model="numpy", inline="always")
def law_of(prm):
    """The reel law of a row as the kernel's tuple (kind, theta_r0, span, l_i, l_f)."""
    return (
        int(prm[PRM_COL.law_kind]),
        prm[PRM_COL.law_start],
        prm[PRM_COL.law_span],
        prm[PRM_COL.li : PRM_COL.li + 3],
        prm[PRM_COL.lf : PRM_COL.lf + 3],
    )


@njit(cache=True, error_model="numpy", inline="always")
def offset_of(ctrl):
    """The reel-rate offset of a row as the kernel's tuple (o, u, s, theta_k)."""
    return (
        ctrl[CTRL_COL.offset : CTRL_COL.offset + 3],
        ctrl[CTRL_COL.rate : CTRL_COL.rate + 3],
        ctrl[CTRL_COL.slope : CTRL_COL.slope + 3],
        ctrl[CTRL_COL.theta_k],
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
    dth = prm[PRM_COL.dtheta]
    scale = prm[PRM_COL.action_scale]
    lim = prm[PRM_COL.offset_limit]
    slope_mode = prm[PRM_COL.slope_mode] > 0.5
    for j in range(3):
        u = action[j] * scale
        s = action[3 + j] * scale / dth if slope_mode else 0.0
        end = ctrl[CTRL_COL.offset + j] + u * dth + 0.5 * s * dth * dth
        if end > lim:
            u -= (end - lim) / dth
        elif end < -lim:
            u += (-lim - end) / dth
        ctrl[CTRL_COL.rate + j] = u
        ctrl[CTRL_COL.slope + j] = s
    ctrl[CTRL_COL.theta_k] = theta
    n_act = 6 if slope_mode else 3
    for j in range(n_act):
        ctrl[CTRL_COL.prev_action + j] = action[j]


@njit(cache=True, error_model="numpy")
def advance_row(pos, vel, time, theta, prm, ctrl, istats, work, steps):
    """Integrate one row over one control interval; returns (new time, new theta, ok).

    ``work`` (N_ROW_WORK,) and ``steps`` (1,) int64 are the row's scratch.
    """
    e = prm[PRM_COL.e]
    theta_next = theta + prm[PRM_COL.dtheta]
    targets = work[ROW_WORK_COL.target : ROW_WORK_COL.target + 1]
    targets[0] = time_from_anomaly(theta_next, e)
    steps[0] = max(
        1, int(math.ceil((targets[0] - time) * prm[PRM_COL.steps_per_orbit] / TWO_PI - 1e-9))
    )
    out_p = work[ROW_WORK_COL.out_pos : ROW_WORK_COL.out_pos + 9].reshape((1, 3, 3))
    out_v = work[ROW_WORK_COL.out_vel : ROW_WORK_COL.out_vel + 9].reshape((1, 3, 3))
    reset_stats(istats)
    gravity = prm[PRM_COL.gravity_gradient] > 0.5
    formation = (e, prm[PRM_COL.mu : PRM_COL.mu + 3], prm[PRM_COL.c], prm[PRM_COL.damping], gravity)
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
        work[ROW_WORK_COL.kernel : ROW_WORK_COL.kernel + N_WORK],
    )
    # the offset at the end of the interval becomes the new base
    d = theta_next - ctrl[CTRL_COL.theta_k]
    for j in range(3):
        ctrl[CTRL_COL.offset + j] += offset_increment(
            ctrl[CTRL_COL.rate + j], ctrl[CTRL_COL.slope + j], d
        )
    ctrl[CTRL_COL.theta_k] = theta_next
    return targets[0], theta_next, done == 1


@njit(cache=True, error_model="numpy")
def tally_interval(tally, istats):
    """Fold the interval statistics into the episode totals."""
    tally[TALLY_COL.evals] += istats[STAT_COL.evals]
    tally[TALLY_COL.slack_evals] += istats[STAT_COL.slack_evals]
    for j in range(3):
        tally[TALLY_COL.min_strain + j] = min(
            tally[TALLY_COL.min_strain + j], istats[STAT_COL.min_strain + j]
        )
        tally[TALLY_COL.max_strain + j] = max(
            tally[TALLY_COL.max_strain + j], istats[STAT_COL.max_strain + j]
        )
    tally[TALLY_COL.collapse_anomaly] = min(
        tally[TALLY_COL.collapse_anomaly], istats[STAT_COL.collapse_anomaly]
    )
    tally[TALLY_COL.nonfinite] = max(tally[TALLY_COL.nonfinite], istats[STAT_COL.nonfinite])
    tally[TALLY_COL.steps] += 1.0


@njit(cache=True, error_model="numpy")
def reset_tally(tally):
    """Episode totals (``TALLY``) at the start (see :func:`physics.kernel.reset_statistics`)."""
    reset_statistics(tally, TALLY_COL.min_strain, TALLY_COL.max_strain, TALLY_COL.collapse_anomaly)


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
    lengths = work[ROW_WORK_COL.lengths : ROW_WORK_COL.lengths + 3]
    rates = work[ROW_WORK_COL.rates : ROW_WORK_COL.rates + 3]
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    step = int(tally[TALLY_COL.steps]) - 1
    ripple = 0.0
    if ok:
        ripple, ok = observe_state(pos, vel, theta, prm, wts, ctrl, istats, work, obs)
    if not ok:  # no state to observe: a finite, neutral observation, and the episode ends
        obs[:] = 0.0
        ripple = 0.0
        work[ROW_WORK_COL.mean_steady_strain] = 0.0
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

    ``work`` holds the row's current lengths and rates (``ROW_WORK_COL.lengths``,
    ``ROW_WORK_COL.rates``) and the buffers for the kinematics and strains; eps_bar is left in
    ``ROW_WORK_COL.mean_steady_strain``. Entries saturate at +-OBS_LIMIT; a non-finite entry is
    reported, never clamped into range.
    """
    lengths = work[ROW_WORK_COL.lengths : ROW_WORK_COL.lengths + 3]
    rates = work[ROW_WORK_COL.rates : ROW_WORK_COL.rates + 3]
    kin = work[ROW_WORK_COL.kinematics : ROW_WORK_COL.kinematics + N_KINEMATICS]
    strain = work[ROW_WORK_COL.strain : ROW_WORK_COL.strain + 3]
    steady = work[ROW_WORK_COL.steady : ROW_WORK_COL.steady + 3]
    mu = prm[PRM_COL.mu : PRM_COL.mu + 3]
    formation_kinematics(pos, vel, theta, prm[PRM_COL.e], mu, kin)
    tether_strains(pos, lengths, strain)
    if int(prm[PRM_COL.family]) == FAMILY_TRANSFER:  # the equilateral equal-mass form
        mean_ss = steady_strains(
            prm[PRM_COL.c],
            lengths,
            kin[KINEMATICS_COL.spin],
            kin[KINEMATICS_COL.beta1],
            kin[KINEMATICS_COL.tidal],
            steady,
        )
    else:  # any triangle: the rigid spin through the current positions
        mean_ss = rigid_steady_strains(
            prm[PRM_COL.c],
            lengths,
            pos,
            mu,
            kin[KINEMATICS_COL.spin],
            theta,
            kin[KINEMATICS_COL.tidal],
            steady,
        )
    work[ROW_WORK_COL.mean_steady_strain] = mean_ss
    ripple = 0.0
    for j in range(3):
        ripple += abs(strain[j] - steady[j]) / (3.0 * mean_ss)
    observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs)
    family = int(prm[PRM_COL.family])
    tasks.observe_extra(wts, pos, vel, theta, prm, work, obs, N_FAMILY_FIELDS[family])
    if family == FAMILY_RECONFIGURE:
        base = obs.shape[0] - 3
        for j in range(3):
            obs[base + j] = prm[PRM_COL.lf + j] / prm[PRM_COL.li + j] - 1.0
    elif family == FAMILY_STATION_KEEP:
        base = obs.shape[0] - 3
        obs[base] = prm[PRM_COL.e]
        obs[base + 1] = math.cos(theta)
        obs[base + 2] = math.sin(theta)
    finite = math.isfinite(ripple)
    for k in range(obs.shape[0]):
        if not math.isfinite(obs[k]):
            finite = False
        obs[k] = min(OBS_LIMIT, max(-OBS_LIMIT, obs[k]))
    return ripple, finite


@njit(cache=True, error_model="numpy")
def observe(prm, ctrl, istats, theta, lengths, rates, kin, strain, mean_ss, obs):
    """Fill the base entries and the previous action (see the env docstring's table)."""
    span = prm[PRM_COL.law_span]
    for j in range(3):
        dl = prm[PRM_COL.length_scale + j]
        obs[OBS_COL.strain + j] = strain[j] / mean_ss
        obs[OBS_COL.min_strain + j] = istats[STAT_COL.min_strain + j] / mean_ss
        obs[OBS_COL.max_strain + j] = istats[STAT_COL.max_strain + j] / mean_ss
        obs[OBS_COL.remaining_length + j] = (prm[PRM_COL.lf + j] - lengths[j]) / dl
        obs[OBS_COL.reel_rate + j] = rates[j] / prm[PRM_COL.action_scale]
        obs[OBS_COL.offset + j] = ctrl[CTRL_COL.offset + j] / prm[PRM_COL.offset_limit]
    start = prm[PRM_COL.law_start]
    obs[OBS_COL.phase] = min(1.0, max(0.0, (theta - start) / span))
    obs[OBS_COL.remaining_time] = (prm[PRM_COL.theta_end] - theta) / (
        prm[PRM_COL.theta_end] - start
    )
    obs[OBS_COL.sin_2beta] = math.sin(2.0 * kin[KINEMATICS_COL.beta1])
    obs[OBS_COL.cos_2beta] = math.cos(2.0 * kin[KINEMATICS_COL.beta1])
    obs[OBS_COL.spin] = kin[KINEMATICS_COL.beta1_rate] / OBS_SPIN_SCALE
    inertia = inertia_sum(prm[PRM_COL.mu : PRM_COL.mu + 3], lengths)
    expected = spin_rate_after_inertia_change(
        prm[PRM_COL.spin0], prm[PRM_COL.inertia0], inertia
    )  # Eq 63
    obs[OBS_COL.spin_error] = OBS_SPIN_ERROR_SCALE * (
        (1.0 + kin[KINEMATICS_COL.beta1_rate]) / (1.0 + expected) - 1.0
    )
    max_eta = prm[PRM_COL.max_eta]
    for i in range(2):
        obs[OBS_COL.eta + i] = kin[KINEMATICS_COL.eta + i] / max_eta
        obs[OBS_COL.eta_rate + i] = kin[KINEMATICS_COL.eta_rate + i] / OBS_ETA_RATE_SCALE
    obs[OBS_COL.spin0] = prm[PRM_COL.spin0] / OBS_SPIN_SCALE
    obs[OBS_COL.tau] = prm[PRM_COL.tau] / OBS_TAU_SCALE
    n_act = 6 if prm[PRM_COL.slope_mode] > 0.5 else 3
    for j in range(n_act):
        obs[N_OBS_BASE + j] = ctrl[CTRL_COL.prev_action + j]


@njit(cache=True, error_model="numpy")
def termination(prm, wts, tally, istats, theta, lengths, pos, ok):
    """End code for the row (END_NONE if the episode goes on)."""
    if not ok or tally[TALLY_COL.nonfinite] > 0:
        return END_NONFINITE
    if tally[TALLY_COL.collapse_anomaly] < np.inf:
        return END_COLLAPSE
    if tasks.ends_at_slack(wts) and istats[STAT_COL.slack_evals] > 0:
        return END_SLACK
    for i in range(3):
        if abs(out_of_plane_angle(pos[i])) > prm[PRM_COL.max_eta]:
            return END_OUT_OF_PLANE
    for j in range(3):
        short = min(prm[PRM_COL.li + j], prm[PRM_COL.lf + j])
        long = max(prm[PRM_COL.li + j], prm[PRM_COL.lf + j])
        if lengths[j] < LENGTH_MIN_FACTOR * short or lengths[j] > LENGTH_MAX_FACTOR * long:
            return END_LENGTH
    if theta >= prm[PRM_COL.theta_end] - 1e-9:
        return END_HORIZON
    return END_NONE


@njit(cache=True, error_model="numpy")
def observe_row(pos, vel, theta, prm, wts, ctrl, work, obs):
    """Observation of a freshly reset row (no interval statistics yet: min = max = strain);
    returns whether every entry is finite."""
    lengths = work[ROW_WORK_COL.lengths : ROW_WORK_COL.lengths + 3]
    rates = work[ROW_WORK_COL.rates : ROW_WORK_COL.rates + 3]
    unstretched_lengths(prm, ctrl, theta, lengths, rates)
    istats = np.empty(N_STATS)
    tether_strains(pos, lengths, istats[STAT_COL.min_strain : STAT_COL.min_strain + 3])
    istats[STAT_COL.max_strain : STAT_COL.max_strain + 3] = istats[
        STAT_COL.min_strain : STAT_COL.min_strain + 3
    ]
    return observe_state(pos, vel, theta, prm, wts, ctrl, istats, work, obs)[1]
