"""Compiled reward terms and observation fields shared by several task versions.

Each function is the one definition of its term; the version modules (``v0``, ``v1``, ``v2``)
combine them. ``wts`` is the task's weights row (:data:`tether_env.envs.tasks.weights.WEIGHTS`),
``prm``/``ctrl`` the episode's physics row and control state (:mod:`tether_env.envs.rows`).
"""

from __future__ import annotations

import math

from numba import njit

from ...physics.orbit import anomaly_rate
from ...physics.topology import tether_strain_rates
from ..rows import CTRL_COL, END_HORIZON, PRM_COL, REWARD_COL, ROW_WORK_COL, TALLY_COL
from .weights import WEIGHT_COL

# The breathing-mode phase plane (v1, v2): (eps - eps_ss) / eps_bar and its rate, per tether, both
# x OBS_DEVIATION_SCALE (a damped formation keeps them ~0.3); the rate is divided by the breathing
# frequency BREATHING_FREQUENCY_FACTOR sqrt(C/l) of the equal-mass triangle [Omega], so deviation
# and rate have the same size.
OBS_DEVIATION_SCALE = 10.0
BREATHING_FREQUENCY_FACTOR = 3.0
BREATHING_FIELDS = (("strain_deviation", 3), ("strain_deviation_rate", 3))
N_BREATHING = sum(width for _, width in BREATHING_FIELDS)


@njit(cache=True, error_model="numpy")
def effort(action):
    """mean_k a_k^2 over the action's entries."""
    total = 0.0
    for j in range(action.shape[0]):
        total += action[j] * action[j] / action.shape[0]
    return total


@njit(cache=True, error_model="numpy")
def saturation(prm, ctrl, action):
    """mean_j |a_j - u_j / U|: the part of the action the offset limit cancelled (a rate into the
    limit does nothing, so without this term a parked offset has no gradient back)."""
    wasted = 0.0
    for j in range(3):
        wasted += abs(action[j] - ctrl[CTRL_COL.rate + j] / prm[PRM_COL.action_scale]) / 3.0
    return wasted


@njit(cache=True, error_model="numpy")
def bounded_per_step(wts, prm, ctrl, action, ripple, parts):
    """The bounded per-step terms of v1 and v2: alive, capped ripple, effort and saturation."""
    parts[REWARD_COL.effort] = -wts[WEIGHT_COL.effort] * effort(action)
    parts[REWARD_COL.alive] = wts[WEIGHT_COL.alive]
    parts[REWARD_COL.saturation] = -wts[WEIGHT_COL.saturation] * saturation(prm, ctrl, action)
    parts[REWARD_COL.ripple] = (
        -wts[WEIGHT_COL.ripple]
        * min(ripple, wts[WEIGHT_COL.ripple_cap])
        / wts[WEIGHT_COL.ripple_cap]
    )


@njit(cache=True, error_model="numpy")
def length_potential(wts, prm, ctrl):
    """The length penalty the episode would pay if it ended now: w_final_length mean_j |o_j| /
    s_j + w_tolerance mean_j min(1, |o_j| / (tol l_f,j)). The offset o is the only
    departure from l_f once the law is done; the second term is the success tolerance, smoothed
    into a ramp, so the step that brings a length inside it is paid at once. s_j is the row's
    length scale, |l_f,j - l_i,j| of a transfer, max_j |l_f,j - l_i,j| of a reconfiguration (so
    |o_j| / s_j <= offset_limit_fraction, the bound ``v2.check_weights`` relies on)."""
    linear = 0.0
    outside = 0.0
    for j in range(3):
        off = abs(ctrl[CTRL_COL.offset + j])
        linear += off / abs(prm[PRM_COL.length_scale + j]) / 3.0
        outside += min(1.0, off / (prm[PRM_COL.length_tolerance] * prm[PRM_COL.lf + j])) / 3.0
    return wts[WEIGHT_COL.final_length] * linear + wts[WEIGHT_COL.tolerance] * outside


@njit(cache=True, error_model="numpy")
def outside_tolerance(length_m, target_m, tolerance):
    """The success test of one tether: |l - l_f| > tolerance x l_f (lengths in m, ``tolerance``
    the fraction ``TaskConfig.success_length_tolerance``). The one definition: the reward and
    success of every version use it, and so does the evaluation's failure taxonomy (from Python)."""
    return abs(length_m - target_m) > tolerance * target_m


@njit(cache=True, error_model="numpy")
def final_length_error(prm, lengths):
    """(max |l_j - l_f,j| [m], max |l_j - l_f,j| / the length scale (|l_f,j - l_i,j| of a
    transfer), all within tolerance)."""
    err_m = 0.0
    err_rel = 0.0
    within = True
    for j in range(3):
        e = abs(lengths[j] - prm[PRM_COL.lf + j])
        err_m = max(err_m, e)
        err_rel = max(err_rel, e / abs(prm[PRM_COL.length_scale + j]))
        if outside_tolerance(lengths[j], prm[PRM_COL.lf + j], prm[PRM_COL.length_tolerance]):
            within = False
    return err_m, err_rel, within


@njit(cache=True, error_model="numpy")
def succeeded(prm, tally, lengths, code):
    """The success definition of every version: the horizon reached, no slack substep in the
    whole episode and every final unstretched length within tolerance."""
    if code != END_HORIZON or tally[TALLY_COL.slack_evals] != 0.0:
        return False
    return final_length_error(prm, lengths)[2]


@njit(cache=True, error_model="numpy")
def breathing_phase_plane(pos, vel, theta, prm, work, obs, base, per_time):
    """Fill ``obs[base : base + 6]`` (not yet saturated) with each tether's strain deviation from
    the steady-spin strain and its rate, scaled by the breathing frequency (``BREATHING_FIELDS``).

    ``work`` holds the row's lengths, rates, strains, steady strains and eps_bar of this
    observation. The strain rate is d eps/d theta; ``per_time`` turns it into d eps/dt (times
    theta'), the unit of the breathing frequency (v2). v1 divides the d/d theta rate by the
    per-time frequency, which is off by the factor theta' (1 +- 2e at eccentricity e); it is kept
    so v1 stays frozen.
    """
    lengths = work[ROW_WORK_COL.lengths : ROW_WORK_COL.lengths + 3]
    strain = work[ROW_WORK_COL.strain : ROW_WORK_COL.strain + 3]
    steady = work[ROW_WORK_COL.steady : ROW_WORK_COL.steady + 3]
    strain_rate = work[ROW_WORK_COL.strain_rate : ROW_WORK_COL.strain_rate + 3]
    mean_ss = work[ROW_WORK_COL.mean_steady_strain]
    theta_dot = anomaly_rate(theta, prm[PRM_COL.e])
    tether_strain_rates(
        pos, vel, lengths, work[ROW_WORK_COL.rates : ROW_WORK_COL.rates + 3], theta_dot, strain_rate
    )
    to_time = theta_dot if per_time else 1.0
    for j in range(3):
        omega = BREATHING_FREQUENCY_FACTOR * math.sqrt(prm[PRM_COL.c] / lengths[j])
        deviation = OBS_DEVIATION_SCALE * (strain[j] - steady[j]) / mean_ss
        rate = OBS_DEVIATION_SCALE * strain_rate[j] * to_time / (omega * mean_ss)
        obs[base + j] = deviation
        obs[base + 3 + j] = rate
